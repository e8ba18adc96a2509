"""The robust worked example verified by hybrid simulation (docs/model.md §10): every
scenario of the optimum, and 20 seeded draws inside the interval run at the ω the
retuning rule gives them, meet every requirement in the simulator."""

from __future__ import annotations

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import replace_dotted
from centripush.problems.robust import scenario_speed
from centripush.problems.verification import verify_design
from centripush.problems.workflow.main_job import design_case


@pytest.mark.slow
def test_every_scenario_and_twenty_draws_verify_in_the_simulator() -> None:
    case = load_case(bundled_case("worked-example-robust"))
    outcome = design_case(case)
    r = outcome.robust
    assert r is not None and r.ok, outcome.compliance.message
    assert outcome.to_dict()["verified_ok"] is True
    for s in r.scenarios:
        assert s.verification is not None and s.verification.ok, (s.values, s.verification)
    assert r.yield_ is not None and r.yield_.value > 0.95
    rng = np.random.default_rng(20)
    failed = []
    for mu in rng.uniform(0.36, 0.44, 20):
        values = {"platform.friction": float(mu)}
        w = scenario_speed(case, r, values)
        draw = replace_dotted(case, dict(values))
        v = verify_design(draw, {**r.design, "speed": w}, movable=False)
        if not v.ok:
            failed.append((mu, w, [c for c in v.checks if not c.ok]))
    assert not failed
