"""A small parametric study: the periodic push of the paper platform at four speeds.

Run: ``python examples/small_study.py [OUT_DIR]`` (default: a temporary folder).  Uses
only ``import centripush``: it writes a study file, runs it in this process and reads the
summary; OUT_DIR receives ``results.csv`` (one row per point) and ``points.jsonl``.
"""

from __future__ import annotations

import csv
import sys
import tempfile
from pathlib import Path

import centripush as cp

STUDY = """
name = "speed-sweep"
base = {base}
compute = "periodic"
[vary]
"actuator.speed" = {{ from = 900.0, to = 1050.0, count = 4 }}
"""


def main(out: Path) -> None:
    path = out / "speed-sweep.toml"
    path.write_text(STUDY.format(base=f'"{cp.bundled_case("paper-platform").as_posix()}"'))
    study = cp.load_study(path)

    summary = cp.run_study(study, out / "speed-sweep", workers=1)
    print(summary)  # RunSummary(ok: points = 4, ...)
    assert summary.ok, summary.message

    with open(summary.results, newline="") as fh:
        for row in csv.DictReader(fh):
            print(
                f"omega = {float(row['actuator.speed']):7.1f} rad/s: "
                f"mean force {1e3 * float(row['mean_force']):6.2f} mN, "
                f"ripple {1e3 * float(row['ripple']):6.3f} mN"
            )


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
