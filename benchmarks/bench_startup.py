"""Start-up time of the ``centripush`` command against ``import numpy, scipy``.

``python benchmarks/bench_startup.py [--repeat N]`` runs each command in a new interpreter
``N`` times (default 7), alternating with the baseline ``python -c "import numpy, scipy"``
in the same run, and records the best wall time of each and its ratio to the baseline's
best (issue 22: ``centripush limits`` on a bundled case within 3× the baseline).  The best
of N is the start-up a user sees on an idle machine; the median is shown beside it.  The
modules a command imports are counted in one more run with ``-X importtime``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).absolute().parent))

from _results import Section

from centripush.design.input.case import bundled_case

CLI = [sys.executable, "-m", "centripush.design.cli"]
BASELINE = [sys.executable, "-c", "import numpy, scipy"]
TARGET = 3.0  # × the baseline, for `limits`


def _commands() -> dict[str, list[str]]:
    case = str(bundled_case("paper-platform"))
    return {
        "centripush --help": [*CLI, "--help"],
        "centripush limits paper-platform": [*CLI, "limits", case],
        "centripush limits paper-platform --json": [*CLI, "limits", case, "--json"],
        "centripush periodic paper-platform": [*CLI, "periodic", case],
    }


def _wall(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, capture_output=True, check=True)
    return time.perf_counter() - start


def _modules(command: list[str]) -> int:
    done = subprocess.run(
        [command[0], "-X", "importtime", *command[1:]], capture_output=True, text=True
    )
    return sum(1 for line in done.stderr.splitlines() if line.startswith("import time:")) - 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    commands = _commands()
    load_before = os.getloadavg()[0]
    for command in [BASELINE, *commands.values()]:  # warm the caches (bytecode, numba)
        _wall(command)
    times: dict[str, list[float]] = {"baseline": [], **{name: [] for name in commands}}
    for _ in range(args.repeat):
        times["baseline"].append(_wall(BASELINE))
        for name, command in commands.items():
            times[name].append(_wall(command))
    base = min(times["baseline"])
    rows = [["python -c 'import numpy, scipy'", base, statistics.median(times["baseline"]), 1.0]]
    rows[0].append(_modules(BASELINE))
    for name, command in commands.items():
        best = min(times[name])
        rows.append([name, best, statistics.median(times[name]), best / base, _modules(command)])
        print(f"{name:45s} {best:7.3f} s  {best / base:5.2f} × baseline", flush=True)
    print(f"{'baseline':45s} {base:7.3f} s")
    limits = next(r for r in rows if r[0] == "centripush limits paper-platform")
    section = Section("bench_startup", "start-up time of the command against import numpy, scipy")
    section.table(
        ["command", "best s", "median s", "best / baseline", "modules imported"],
        [[r[0], f"{r[1]:.3f}", f"{r[2]:.3f}", f"{r[3]:.2f}", r[4]] for r in rows],
    )
    load_after = os.getloadavg()[0]
    section.note(
        f"{args.repeat} runs each, alternating with the baseline in the same run; "
        f"`centripush limits` is {limits[3]:.2f}× the baseline (target ≤ {TARGET:g}×). "
        f"Load average (1 min) {load_before:.2f} before, {load_after:.2f} after, on "
        f"{os.cpu_count()} CPUs shared with other jobs."
    )
    section.write()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
