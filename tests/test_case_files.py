"""Case files: every bundled case loads; every broken one is one clear line, exit 2.

Each broken file is run through the command line (``centripush limits``): the exit
status is 2, stderr is exactly one line ``centripush: error: FILE: KEY: REASON`` naming
the key, and there is no traceback.  A few of them also go through a real subprocess.
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from centripush.design.cli import main
from centripush.design.input.case import SCHEMA, bundled_case, load_case

CASES_DIR = Path(bundled_case("paper-platform")).parent
BUNDLED = sorted(p.stem for p in CASES_DIR.glob("*.toml"))


def _base() -> dict[str, Any]:
    """A valid case (the paper platform) as a dict, to break one thing at a time."""
    return {
        "platform": {"mass": 0.1, "friction": 0.4},
        "actuator": {
            "motors": 2,
            "eccentric_mass": 0.21e-3,
            "eccentricity": 1.77e-3,
            "speed": 900.0,
        },
        "manipulator": {"stiffness": 100.0, "damping": 0.1, "natural_length": 15e-3},
        "object": {"mass": 1e-3, "friction": 0.4, "fixed": True},
    }


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def dump_toml(data: dict[str, Any]) -> str:
    """A minimal TOML writer: top-level scalars, tables and one level of sub-tables."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]

    def table(name: str, body: dict[str, Any]) -> None:
        lines.append(f"\n[{name}]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in body.items() if not isinstance(v, dict))
        for k, v in body.items():
            if isinstance(v, dict):
                table(f"{name}.{k}", v)

    for k, v in data.items():
        if isinstance(v, dict):
            table(k, v)
    return "\n".join(lines) + "\n"


def _set(data: dict[str, Any], dotted: str, value: Any) -> dict[str, Any]:
    *tables, key = dotted.split(".")
    node = data
    for t in tables:
        node = node.setdefault(t, {})
    node[key] = value
    return data


def _drop(data: dict[str, Any], dotted: str) -> dict[str, Any]:
    *tables, key = dotted.split(".")
    node = data
    for t in tables:
        node = node[t]
    del node[key]
    return data


GEOMETRY = {"support_front": 0.02, "support_rear": -0.02, "motor_height": 0.01, "com_height": 0.01}
BASE = {"material": "Al 6061-T6", "length": 15e-3, "width": 8e-3, "thickness": 100e-6}

# (id, how to break the valid case, the key the message must name)
BROKEN: list[tuple[str, Any, str]] = [
    ("unknown key", lambda d: _set(d, "platform.colour", 1.0), "platform.colour"),
    ("unknown key (typo)", lambda d: _set(d, "actuator.sped", 900.0), "actuator.sped"),
    ("unknown table", lambda d: _set(d, "motor.speed", 1.0), "motor"),
    ("table is a value", lambda d: {**d, "scenario": 3.0}, "scenario"),
    ("unknown key in sub-table", lambda d: _set(d, "platform.geometry", {**GEOMETRY, "x": 1.0}),
     "platform.geometry.x"),
    ("missing required key", lambda d: _drop(d, "actuator.speed"), "actuator.speed"),
    ("missing required key (object)", lambda d: _drop(d, "object.friction"), "object.friction"),
    ("missing required table", lambda d: _drop(d, "object"), "object"),
    ("missing sub-table key", lambda d: _set(d, "platform.geometry",
     {k: v for k, v in GEOMETRY.items() if k != "com_height"}), "platform.geometry.com_height"),
    ("float for int", lambda d: _set(d, "actuator.motors", 2.5), "actuator.motors"),
    ("string for number", lambda d: _set(d, "platform.mass", "0.1"), "platform.mass"),
    ("bool for number", lambda d: _set(d, "manipulator.damping", True), "manipulator.damping"),
    ("number for bool", lambda d: _set(d, "object.fixed", 1), "object.fixed"),
    ("number for string", lambda d: _set(d, "manipulator.damping_model", 1.0),
     "manipulator.damping_model"),
    ("array for number", lambda d: _set(d, "object.mass", [1e-3]), "object.mass"),
    ("NaN", lambda d: _set(d, "manipulator.stiffness", math.nan), "manipulator.stiffness"),
    ("infinity", lambda d: _set(d, "actuator.speed", math.inf), "actuator.speed"),
    ("-infinity in bounds", lambda d: _set(d, "bounds.damping", [-math.inf, 1.0]),
     "bounds.damping"),
    ("zero mass", lambda d: _set(d, "platform.mass", 0.0), "platform.mass"),
    ("negative object mass", lambda d: _set(d, "object.mass", -1e-3), "object.mass"),
    ("zero eccentric mass", lambda d: _set(d, "actuator.eccentric_mass", 0.0),
     "actuator.eccentric_mass"),
    ("negative eccentricity", lambda d: _set(d, "actuator.eccentricity", -1e-3),
     "actuator.eccentricity"),
    ("zero speed", lambda d: _set(d, "actuator.speed", 0.0), "actuator.speed"),
    ("zero motors", lambda d: _set(d, "actuator.motors", 0), "actuator.motors"),
    ("zero stiffness", lambda d: _set(d, "manipulator.stiffness", 0.0), "manipulator.stiffness"),
    ("negative friction", lambda d: _set(d, "platform.friction", -0.1), "platform.friction"),
    ("negative object friction", lambda d: _set(d, "object.friction", -0.4), "object.friction"),
    ("static below kinetic friction", lambda d: _set(d, "platform.friction_static", 0.3),
     "platform.friction_static"),
    ("negative damping", lambda d: _set(d, "manipulator.damping", -0.1), "manipulator.damping"),
    ("negative gap", lambda d: _set(d, "scenario.gap", -1e-6), "scenario.gap"),
    ("bounds low > high", lambda d: _set(d, "bounds.stiffness", [500.0, 100.0]),
     "bounds.stiffness"),
    ("interval of one element", lambda d: _set(d, "bounds.speed", [700.0]), "bounds.speed"),
    ("interval of three elements", lambda d: _set(d, "bounds.damping", [0.0, 0.5, 1.0]),
     "bounds.damping"),
    ("interval as a number", lambda d: _set(d, "bounds.stiffness", 100.0), "bounds.stiffness"),
    ("non-positive stiffness bound", lambda d: _set(d, "bounds.stiffness", [0.0, 500.0]),
     "bounds.stiffness"),
    ("bad enum (damping model)", lambda d: _set(d, "manipulator.damping_model", "coulomb"),
     "manipulator.damping_model"),
    ("bad enum (detachment)", lambda d: _set(d, "requirements.detachment", "sometimes"),
     "requirements.detachment"),
    ("bad enum (objective)", lambda d: _set(d, "requirements.objective", "peak"),
     "requirements.objective"),
    ("bad enum (material)", lambda d: _set(d, "base", {**BASE, "material": "unobtainium"}),
     "base.material"),
    ("loss factor model without η", lambda d: _set(d, "manipulator.damping_model", "loss_factor"),
     "manipulator.loss_factor"),
    ("case value outside its bound", lambda d: _set(d, "bounds.stiffness", [200.0, 500.0]),
     "bounds.stiffness"),
    ("case speed outside its bound", lambda d: _set(d, "bounds.speed", [950.0, 1000.0]),
     "bounds.speed"),
    ("requirement contradicts bound",
     lambda d: _set(_set(d, "bounds.speed", [900.0, 1100.0]), "requirements.liftoff_margin", 0.7),
     "bounds.speed"),
    ("geometric detachment needs l0",
     lambda d: _set(_drop(d, "manipulator.natural_length"), "requirements.detachment",
                    "geometric"), "manipulator.natural_length"),
    ("lift-off margin above 1", lambda d: _set(d, "requirements.liftoff_margin", 1.5),
     "requirements.liftoff_margin"),
    ("rear support ahead of the CoM",
     lambda d: _set(d, "platform.geometry", {**GEOMETRY, "support_rear": 0.01}),
     "platform.geometry.support_rear"),
    ("zero base thickness", lambda d: _set(d, "base", {**BASE, "thickness": 0.0}),
     "base.thickness"),
    ("name not a string", lambda d: {**d, "name": 3.0}, "name"),
]  # fmt: skip


def _error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err
    return lines[0]


def test_at_least_fifteen_kinds() -> None:
    assert len(BROKEN) >= 15
    assert len({name for name, *_ in BROKEN}) == len(BROKEN)


def test_the_unbroken_case_is_valid(tmp_path: Path) -> None:
    path = tmp_path / "ok.toml"
    path.write_text(dump_toml(_base()))
    case = load_case(path)
    assert case.actuator.speed == 900.0
    assert case.name == "ok"


@pytest.mark.parametrize(("name", "mutate", "key"), BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_case_names_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, mutate: Any, key: str
) -> None:
    path = tmp_path / "broken.toml"
    path.write_text(dump_toml(mutate(copy.deepcopy(_base()))))
    line = _error_line(capsys, ["limits", str(path)])
    assert line.startswith(f"centripush: error: {path}: {key}: "), line
    assert len(line) > len(f"centripush: error: {path}: {key}: ") + 5  # a reason follows


def test_toml_syntax_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "syntax.toml"
    path.write_text(dump_toml(_base()) + "\n[object\nmass = \n")
    line = _error_line(capsys, ["limits", str(path)])
    assert line.startswith(f"centripush: error: {path}: (syntax): not valid TOML"), line
    assert "line" in line  # tomllib says where


def test_duplicate_key_is_a_syntax_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    path = tmp_path / "dup.toml"
    path.write_text(dump_toml(_base()).replace("[platform]\n", "[platform]\nmass = 0.2\n"))
    line = _error_line(capsys, ["limits", str(path)])
    assert line.startswith(f"centripush: error: {path}: (syntax): "), line


def test_nonexistent_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "nowhere.toml"
    line = _error_line(capsys, ["limits", str(path)])
    assert line.startswith(f"centripush: error: {path}: (file): cannot read"), line


def test_a_folder_is_not_a_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line = _error_line(capsys, ["limits", str(tmp_path)])
    assert line.startswith(f"centripush: error: {tmp_path}: (file): "), line


def test_report_command_rejects_broken_case_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "broken.toml"
    path.write_text(dump_toml(_set(_base(), "platform.mass", -1.0)))
    line = _error_line(capsys, ["report", str(path), "--out", str(tmp_path / "out")])
    assert line.startswith(f"centripush: error: {path}: platform.mass: "), line
    assert not (tmp_path / "out").exists()  # nothing written for a bad case


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda d: _set(d, "actuator.speed", "fast"), "actuator.speed"),
        (lambda d: _set(d, "bounds.stiffness", [500.0, 100.0]), "bounds.stiffness"),
        (lambda d: _drop(d, "platform"), "platform"),
    ],
)
def test_broken_case_in_a_real_process(tmp_path: Path, mutate: Any, key: str) -> None:
    path = tmp_path / "broken.toml"
    path.write_text(dump_toml(mutate(_base())))
    proc = subprocess.run(
        [sys.executable, "-m", "centripush.design.cli", "limits", str(path), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"centripush: error: {path}: {key}: ")


@pytest.mark.parametrize("stem", BUNDLED)
def test_every_bundled_case_loads(stem: str) -> None:
    case = load_case(bundled_case(stem))
    assert case.name == stem  # the name in the file agrees with the file's stem


def test_bundled_cases_exist(case_paths: dict[str, Path]) -> None:
    # docs/model.md §6: the platform, the stiff pin, the needles of Fig. 8-10, TRO 2008
    assert sorted(case_paths) == BUNDLED
    for stem in ("paper-platform", "stiff-pin-table1", "needle-fig9", "needle-fig10",
                 "tro2008-soft", "worked-example"):  # fmt: skip
        assert stem in case_paths


def test_schema_tables_are_all_reachable(tmp_path: Path) -> None:
    # every table of the schema can be written in a file and loads (no dead schema)
    data = _base()
    data["platform"]["geometry"] = dict(GEOMETRY)
    data["base"] = dict(BASE)
    data["scenario"] = {"gap": 0.0}
    data["requirements"] = {"mean_force": 0.05}
    data["bounds"] = {"stiffness": [20.0, 500.0]}
    text = dump_toml(data)
    for table in SCHEMA:
        assert f"[{table}]" in text
    path = tmp_path / "full.toml"
    path.write_text(text)
    case = load_case(path)
    assert case.platform.geometry is not None and case.base is not None
    assert case.base.thickness == 100e-6
    assert case.bounds.stiffness == (20.0, 500.0)
    assert case.requirements.mean_force == 0.05


def test_the_toml_writer_round_trips_and_refuses_non_finite_numbers() -> None:
    import tomllib

    from centripush.design.input.toml_text import toml_key, toml_tables, toml_value

    data: dict[str, Any] = {"name": 'a "b"', "n": 2, "flag": True,
                            "platform": {"mass": 0.1, "supports": {"a": [0.1, -0.02]}}}  # fmt: skip
    uncertain = {"platform.friction": {"from": 0.36, "to": 0.44}}
    out: list[str] = []
    toml_tables(data, "", out)
    out.append("[uncertainty]")
    out += [f"{toml_key(k)} = {toml_value(v)}" for k, v in uncertain.items()]
    assert tomllib.loads("\n".join(out)) == {**data, "uncertainty": uncertain}
    with pytest.raises(ValueError, match="finite"):
        toml_value(float("inf"))
