"""Property-based robustness: generated and mutated case and study files, every command.

Hypothesis draws edits of a bundled case (values from :data:`fuzz_inputs.EXTREMES`,
scalings over 24 decades, deletions, unknown keys) or byte-level damage, writes the
file, runs a command in-process with ``--json`` and checks the invariant of
:func:`fuzz_inputs.check_run`: exit 0, 1 or 2 (never 3); never a traceback; exit 2 one line;
exit 0 with finite, physical numbers.  The number of examples is small so the default
suite stays fast; the large run is ``benchmarks/bench_fuzz.py``.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from fuzz_inputs import (
    CASE_KEYS,
    CASE_NAMES,
    EXTREMES,
    Edit,
    apply,
    base_data,
    check_run,
    damage,
    run_command,
    to_toml,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from centripush.design.input.case import CaseError, case_from_dict
from centripush.design.study import load_study

SETTINGS = settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

values = st.one_of(
    st.sampled_from(EXTREMES),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**20), max_value=10**400),
    st.text(max_size=20),
)
edit = st.one_of(
    st.builds(Edit, st.just("set"), st.sampled_from(CASE_KEYS), values),
    st.builds(
        Edit,
        st.just("scale"),
        st.sampled_from(CASE_KEYS),
        st.floats(-12, 12).map(lambda e: 10.0**e),
    ),
    st.builds(Edit, st.just("delete"), st.sampled_from(CASE_KEYS)),
    st.builds(Edit, st.just("unknown"), st.sampled_from(CASE_KEYS), st.just(1.0)),
)
edits = st.lists(edit, min_size=1, max_size=4)


def _write(tmp: Path, name: str, text: str | bytes) -> Path:
    path = tmp / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    return path


@settings(SETTINGS, max_examples=60)
@given(case=st.sampled_from(CASE_NAMES), changes=edits)
def test_loader_raises_only_case_errors(case: str, changes: list[Edit]) -> None:
    """The loader either builds a case or raises one :class:`CaseError` line."""
    data = apply(base_data(case), changes)
    try:
        case_from_dict(data, "fuzz.toml")
    except CaseError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 700


@SETTINGS
@given(case=st.sampled_from(CASE_NAMES), changes=edits)
def test_limits_keeps_the_invariant(case: str, changes: list[Edit], tmp_path: Path) -> None:
    path = _write(tmp_path, "fuzz.toml", to_toml(apply(base_data(case), changes)))
    run = run_command(["limits", path, "--json"])
    assert check_run("limits", run) is None, (changes, run)


@SETTINGS
@given(case=st.sampled_from(CASE_NAMES), seed=st.integers(0, 2**32 - 1))
def test_damaged_bytes_keep_the_invariant(case: str, seed: int, tmp_path: Path) -> None:
    raw = damage(to_toml(base_data(case)), random.Random(seed))
    path = _write(tmp_path, "fuzz.toml", raw)
    run = run_command(["limits", path, "--json"])
    assert check_run("limits", run) is None, run


@pytest.mark.slow
@settings(SETTINGS, max_examples=15)
@given(
    case=st.sampled_from(CASE_NAMES),
    changes=edits,
    command=st.sampled_from(["periodic", "optimise", "simulate"]),
)
def test_heavier_commands_keep_the_invariant(
    case: str, changes: list[Edit], command: str, tmp_path: Path
) -> None:
    path = _write(tmp_path, "fuzz.toml", to_toml(apply(base_data(case), changes)))
    run = run_command([command, path, "--json"])
    assert check_run(command, run) is None, (changes, run)


@SETTINGS
@given(changes=edits, speeds=st.lists(st.sampled_from(EXTREMES[:20]), min_size=1, max_size=3))
def test_limits_studies_keep_the_invariant(
    changes: list[Edit], speeds: list[object], tmp_path: Path
) -> None:
    """A study of mutated base case and extreme values: exit 0, 1 or 2, one line."""
    base = apply(base_data("paper-platform"), changes)
    study = {
        "compute": "limits",
        "base": base,
        "vary": {"actuator.speed": {"values": speeds}},
    }
    path = _write(tmp_path, "study.toml", to_toml(study))
    try:
        load_study(path)
    except CaseError as exc:
        assert "\n" not in str(exc)
    run = run_command(["study", path, "--out", tmp_path / "out", "--json", "--no-report"])
    assert check_run("study", run) is None, run
