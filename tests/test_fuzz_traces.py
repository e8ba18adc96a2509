"""A sample of the trace fuzz (``benchmarks/bench_fuzz_traces.py`` runs ten thousand):
generated CSV traces through ``identify --json`` keep the rules of
:func:`fuzz_traces.check_identify` — no traceback, no internal error, one error line,
never ``ok`` on a trace without a push."""

from __future__ import annotations

from pathlib import Path

import pytest
from fuzz_inputs import run_command
from fuzz_traces import CASE, FITTED, NO_PUSH_FITTED, check_identify, trace_text


def _run(seed: int, tmp_path: Path) -> tuple[str, str | None]:
    data, edit, push = trace_text(seed)
    path = tmp_path / f"trace{seed}.csv"
    path.write_bytes(data)
    return edit, check_identify(run_command(["identify", CASE, path, "--json"]), push)


def test_a_sample_of_generated_traces_keeps_the_rules(tmp_path: Path) -> None:
    costly = (*FITTED, NO_PUSH_FITTED)
    seeds = [s for s in range(400) if trace_text(s)[1].split(" + ")[0] not in costly][:200]
    broken = [(s, *_run(s, tmp_path)) for s in seeds]
    assert [b for b in broken if b[2] is not None] == []


@pytest.mark.slow
def test_a_push_scaled_to_nothing_is_never_ok(tmp_path: Path) -> None:
    seed = next(s for s in range(10_000) if trace_text(s)[1].startswith(NO_PUSH_FITTED))
    assert _run(seed, tmp_path)[1] is None
