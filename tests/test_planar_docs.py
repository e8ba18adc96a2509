"""The planar cases' reference (docs/case-file.md, docs/json.md) against the code."""

from __future__ import annotations

import tomllib
from dataclasses import replace

from centripush.design import docs
from centripush.design.cli.planar import planar_limits_json
from centripush.design.input.json_keys import PLANAR_COMMAND_KEYS
from centripush.design.input.planar_case import (
    REFERENCE,
    bundled_planar_case,
    load_any_case,
    planar_schema,
)
from centripush.models.parameters import Scenario
from centripush.models.planar import PlanarCase, simulate_planar


def _dotted(data: dict[str, object], prefix: str = "") -> list[str]:
    keys = []
    for k, v in data.items():
        keys.append(prefix + k)
        if isinstance(v, dict):
            keys += _dotted(v, prefix + k + ".")
    return keys


def _bundled() -> PlanarCase:
    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    return case


def test_reference_documents_every_key_the_parser_accepts() -> None:
    assert set(REFERENCE) == set(planar_schema())
    for table, keys in planar_schema().items():
        assert set(REFERENCE[table]) == set(keys), table
    text = docs.case_file_md().split("## Planar cases", 1)[1]
    for table, keys in planar_schema().items():
        for key in keys:
            assert f"| `{key}` |" in text and REFERENCE[table][key][2] in text


def test_bundled_case_uses_only_documented_keys() -> None:
    data = tomllib.loads(bundled_planar_case("paper-robot-planar").read_text())
    schema = planar_schema()
    for key in data["platform"]:
        assert key == "supports" or key in schema["platform"]
    for motor in data["actuator"]["motor"]:
        assert set(motor) <= set(schema["actuator.motor"])
    assert set(data["manipulator"]) <= set(schema["manipulator"])


def test_json_reference_has_the_keys_planar_simulate_prints() -> None:
    case = _bundled()
    run = simulate_planar(replace(case, scenario=Scenario(duration=0.3)))
    data = run.to_dict()
    assert data["steady"] is not None
    documented = [k for k, _, _ in PLANAR_COMMAND_KEYS["simulate"]]
    assert _dotted(data) == documented


def test_json_reference_has_the_keys_planar_limits_prints() -> None:
    data = planar_limits_json(_bundled())
    documented = [k for k, _, _ in PLANAR_COMMAND_KEYS["limits"]]
    assert _dotted(data) == documented
