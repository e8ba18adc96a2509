"""Identification under model mismatch (docs/model.md §11, docs/identification.md):
a fixed case key that is wrong by 5–10 % must never give ``ok`` with numbers that
cannot be built on.

Each trace is made by :func:`synthetic_trace` (the hybrid simulation at known
parameters, white noise of known std) and identified from a case whose fixed key is
wrong.  The promise tested: the status is ``model_mismatch`` or ``not_identifiable``,
or the fit is good — a residual within 25 % of the true noise and a contact time
within two periods of the truth.  The traces are chosen where a fit free to place the
contact anywhere falls into a neighbouring minimum (a contact before the trace starts,
with a spring far too soft), or where the fitted keys cannot reshape what the wrong one
changes (the ripple).
"""

from __future__ import annotations

import numpy as np

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, replace_dotted
from centripush.problems.identification import (
    MISMATCH_RATIO,
    IdentificationResult,
    IdentificationStatus,
    identify,
    synthetic_trace,
)

EXAMPLE = load_case(bundled_case("identify-example"))
CONTACT = 0.3  # s, first contact of every trace below


def _truth(**more: float) -> Case:
    values = {"platform.friction": 0.41, "manipulator.stiffness": 250.0, **more}
    return replace_dotted(EXAMPLE, values)


def _wrong(truth: Case, key: str, factor: float) -> Case:
    """The case identify is given: the truth's fixed keys, ``key`` scaled by ``factor``,
    the fitted keys (μ, k) at the example's start values."""
    table, _, name = key.partition(".")
    value = float(getattr(getattr(truth, table), name))
    start = {"platform.friction": 0.40, "manipulator.stiffness": 271.3}
    return replace_dotted(truth, {key: factor * value, **start})


def _trace(truth: Case, noise: float, rate: float) -> object:
    return synthetic_trace(
        truth,
        duration=2.0,
        rate=rate,
        contact_time=CONTACT,
        sensor_offset=0.0,
        noise_std=noise,
        seed=1,
    )


def _promise(result: IdentificationResult, noise: float, period: float) -> None:
    """ok only with a good fit; otherwise a word that says the numbers are not to be used."""
    if result.status == IdentificationStatus.OK:
        assert result.residual_rms is not None and result.contact_time is not None
        assert result.residual_rms <= MISMATCH_RATIO * noise, result
        assert abs(result.contact_time - CONTACT) <= 2.0 * period, result
    else:
        assert result.status in (
            IdentificationStatus.MODEL_MISMATCH,
            IdentificationStatus.NOT_IDENTIFIABLE,
        ), result.message


def test_wrong_platform_mass_never_gives_a_bad_ok() -> None:
    # ω = 900 rad/s, M 10 % light: a contact before the trace starts with a soft spring is a
    # neighbouring minimum; μ can absorb the mass in the mean force, so a good fit (contact
    # at the push, residual at the noise) is a right answer too.
    truth = _truth(**{"actuator.speed": 900.0})
    trace = _trace(truth, 0.002, 2000.0)
    result = identify(_wrong(truth, "platform.mass", 0.9), trace)
    _promise(result, 0.002, truth.period)


def test_wrong_eccentric_mass_never_gives_a_bad_ok() -> None:
    # m_e 10 % heavy at 900 rad/s: the same neighbouring minimum, tens of periods early
    truth = _truth(**{"actuator.speed": 900.0})
    trace = _trace(truth, 0.002, 2000.0)
    result = identify(_wrong(truth, "actuator.eccentric_mass", 1.1), trace)
    _promise(result, 0.002, truth.period)


def test_wrong_damping_is_a_model_mismatch_that_names_the_ripple_and_the_damping() -> None:
    # b = 0.5 N s/m (b ω about 2 k) fixed 10 % low, 0.1 mN of noise at 5 kHz: μ and k
    # cannot reshape the ripple, the residual stays well above the noise; the score test
    # names the damping as the likeliest cause
    truth = _truth(**{"manipulator.damping": 0.5})
    trace = _trace(truth, 1e-4, 5000.0)
    result = identify(_wrong(truth, "manipulator.damping", 0.9), trace)
    _promise(result, 1e-4, truth.period)
    assert result.status == IdentificationStatus.MODEL_MISMATCH
    assert not result.ok
    assert "ripple" in result.message
    assert result.causes[0] == "manipulator.damping"
    assert "manipulator.damping (Δχ²" in result.message
    # the estimates stay in the result (and the JSON), the word says not to build on them
    d = result.to_dict()
    assert d["status"] == "model_mismatch"
    assert d["estimates"]["platform.friction"] is not None
    assert result.noise_reference is not None
    assert abs(result.noise_reference / 1e-4 - 1.0) < 0.15
    assert "np.float64" not in result.message


def test_the_right_model_passes_the_gate() -> None:
    # the same trace with the true damping: ok, residual at the noise, t_c at the push
    truth = _truth(**{"manipulator.damping": 0.5})
    trace = _trace(truth, 1e-4, 5000.0)
    result = identify(replace_dotted(truth, {"platform.friction": 0.40}), trace)
    assert result.status == IdentificationStatus.OK, result.message
    _promise(result, 1e-4, truth.period)
    assert result.onset is not None
    assert result.onset.low <= CONTACT <= result.onset.high
    assert np.isclose(result.onset.noise, 1e-4, rtol=0.15)
