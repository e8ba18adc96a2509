"""A design: choose k, b and the motor speed for a required mean force and build-up time.

Run: ``python examples/design_optimise.py``.  Uses only ``import centripush``.  The worked
example asks for 50 mN within 5 % that builds up with tau <= 0.2 s; the compliance
problem (IPOPT over the periodic model) picks the design of least ripple.  This example
asks for the periodic prediction only (``verify=False``).  ``verify=True`` (the default of
``design_case``, and what ``centripush optimise`` and the report do) also checks the design
by hybrid simulation, sizes the aluminium base and recalibrates the τ bound against the
simulated τ, re-optimising once or twice (a few seconds more): that is why the report's
verified k differs a little from the k printed here, which meets τ on the periodic
prediction alone.
"""

from __future__ import annotations

import centripush as cp


def main() -> None:
    case = cp.load_case(cp.bundled_case("worked-example"))
    print("requirements:", case.requirements)

    outcome = cp.design_case(case, verify=False, joint_design=False)
    print(outcome)  # DesignOutcome[worked-example](predicted: k = ... N/m, ...)
    assert outcome.ok, outcome.message

    design = outcome.to_dict()["design"]  # the JSON of `centripush optimise --json`
    print(
        f"k = {design['stiffness']:.4g} N/m, b = {design['damping']:.4g} N s/m, "
        f"omega = {design['speed']:.5g} rad/s"
    )
    for c in outcome.compliance.constraints:
        if c.active:
            print(f"active: {c.name} (multiplier {c.multiplier:.3g})")


if __name__ == "__main__":
    main()
