"""``docs/``: the generated references are current, and they list what the code prints."""

from __future__ import annotations

from pathlib import Path

from centripush.design import docs
from centripush.design.input.case import SCHEMA
from centripush.design.input.json_keys import COMMAND_KEYS
from centripush.models.hybrid import simulate, simulation_json
from centripush.models.limits import limits
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import periodic_json, periodic_orbit


def _dotted(data: dict[str, object], prefix: str = "") -> list[str]:
    keys = []
    for k, v in data.items():
        keys.append(prefix + k)
        if isinstance(v, dict):
            keys += _dotted(v, prefix + k + ".")
    return keys


#: the repository of these tests (docs/ is beside tests/, installed copy or not)
ROOT = Path(__file__).resolve().parents[1]


def test_generated_docs_are_current() -> None:
    # fails when the schema, the study keys or the JSON tables change without `make docs`
    assert docs.check(ROOT) == []
    assert docs.main(["--check", "--root", str(ROOT)]) == 0


def test_check_reports_a_stale_or_missing_file(tmp_path: Path) -> None:
    docs.write(tmp_path)
    (tmp_path / "docs" / "json.md").write_text("stale\n")
    problems = docs.check(tmp_path)
    assert "docs/json.md: differs from the code" in problems
    assert "docs/model.md: missing" in problems


def test_case_file_reference_lists_every_schema_key() -> None:
    text = docs.case_file_md()
    for table, schema in SCHEMA.items():
        section = text.split(f"## `[{table}]`", 1)[1].split("\n## ", 1)[0]
        for key, spec in schema.items():
            assert f"| `{key}` |" in section
            assert spec.doc and spec.doc in section.replace("\\|", "|")


def test_json_reference_has_the_keys_the_commands_print(paper_platform: Case) -> None:
    documented = {c: [k for k, _, _ in keys] for c, keys in COMMAND_KEYS.items()}
    assert _dotted(limits(paper_platform).to_dict()) == documented["limits"]
    res = periodic_orbit(paper_platform, derivatives=False)
    assert _dotted(periodic_json(res, 1.0)) == documented["periodic"]
    # a short stiff run: long enough for the 20-period steady window
    short = replace_dotted(paper_platform, {"scenario.duration": 0.3})
    run = simulation_json(simulate(short, record=False))
    assert run["steady"] is not None
    assert _dotted(run) == documented["simulate"]
