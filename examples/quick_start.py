"""Quick start: the operating window, the periodic push and a short simulation of a case.

Run: ``python examples/quick_start.py [OUT_DIR]`` (default: a temporary folder).  Uses only
``import centripush``; writes ``force.png``, ``orbit.png`` and ``window.png`` to OUT_DIR.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import centripush as cp


def main(out: Path) -> None:
    # a bundled case: the paper's platform with the soft needle of Fig. 10 on a fixed object
    case = cp.load_case(cp.bundled_case("paper-platform"))

    # the operating window at the case speed: closed forms and the motion onset
    window = cp.limits(case)
    print(window)  # OperatingLimits(ok: motion onset = ... rad/s, ...)
    assert window.ok, window.message
    window.plot().savefig(out / "window.png")

    # the exact periodic orbit on the static object: mean force, ripple, tau
    orbit = cp.periodic_orbit(case)
    print(orbit)
    assert orbit.ok, orbit.message
    orbit.plot(case).savefig(out / "orbit.png")

    # a short hybrid simulation: 0.3 s is far shorter than tau, so the run is not steady
    # and its tau is not reported (status "not_steady", the reason in the message)
    run = cp.simulate(case, 0.3)
    print(run)
    data = run.to_dict()  # the JSON of `centripush simulate --json`
    print("status:", data["status"], "| steady reached:", data["steady_reached"])
    assert data["time_constant"] is None and not data["steady_reached"]
    run.plot().savefig(out / "force.png")
    print("figures in", out)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
