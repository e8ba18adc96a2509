"""Identification of case parameters from measured force traces (docs/model.md §11).

Data: a force trace y_i at times t_i (i = 1..N) from a sensor on a static object that
the platform pushes (a wall or force sensor), possibly starting before first contact;
or several traces, each at its own motor speed, fitted jointly.  Unknowns: the fitted
case keys p (default μ and k), per trace the first-contact time t_c, a constant sensor
offset c and the white-noise standard deviation σ.

The modules, one concept each:

- :mod:`.keys`: the keys that can be fitted, their ranges and display kinds;
- :mod:`.forward`: the forward model of a trace (the hybrid simulation of the push) and
  synthetic traces;
- :mod:`.problem`: the least-squares problem (variables, residuals, Jacobians) and
  :func:`trace_sensitivity`, the columns of its Fisher information;
- :mod:`.stages`: the contact-time scans, the bounded fit, the joint reweighting;
- :mod:`.uncertainty`: the thresholds of identifiability, Fisher and profile-likelihood
  intervals;
- :mod:`.verdict`: goodness of fit against the trace's own noise, and plausibility;
- :mod:`.result`: :class:`IdentificationResult` and :class:`IdentificationStatus`;
- :mod:`.estimate`: :func:`identify`, the estimator that runs the steps above.

Public API: :func:`identify` → :class:`IdentificationResult` (``to_dict()``, ``plot()``),
:func:`trace_force` (the forward model), :func:`trace_sensitivity` (the model force of
one trace at one speed and its sensitivities: the columns of the Fisher information),
:class:`ForceTrace`, :func:`noise_level`, :data:`FIT_KEYS`, :data:`DEFAULT_FIT`,
:class:`IdentificationStatus`.
"""

from __future__ import annotations

from centripush.problems.force_trace import MIN_SAMPLES, ForceTrace, TraceCheckError, noise_level
from centripush.problems.identification.estimate import identify
from centripush.problems.identification.forward import (
    ForwardModelError,
    TraceForce,
    synthetic_trace,
    trace_force,
)
from centripush.problems.identification.keys import (
    DEFAULT_FIT,
    FIT_KEYS,
    case_value,
    check_keys,
    display_kind,
)
from centripush.problems.identification.problem import TraceSensitivity, trace_sensitivity
from centripush.problems.identification.result import IdentificationResult, IdentificationStatus
from centripush.problems.identification.uncertainty import (
    IDENTIFIABLE_RELATIVE_ERROR,
    INTERVAL_Z,
    NULL_LOADING,
    PROFILE_CORRELATION,
    SINGULAR_RATIO,
    fisher_covariance,
)
from centripush.problems.identification.verdict import MISMATCH_RATIO

__all__ = [
    "DEFAULT_FIT",
    "FIT_KEYS",
    "IDENTIFIABLE_RELATIVE_ERROR",
    "INTERVAL_Z",
    "MIN_SAMPLES",
    "MISMATCH_RATIO",
    "NULL_LOADING",
    "PROFILE_CORRELATION",
    "SINGULAR_RATIO",
    "ForceTrace",
    "ForwardModelError",
    "IdentificationResult",
    "IdentificationStatus",
    "TraceCheckError",
    "TraceForce",
    "TraceSensitivity",
    "case_value",
    "check_keys",
    "display_kind",
    "fisher_covariance",
    "identify",
    "noise_level",
    "synthetic_trace",
    "trace_force",
    "trace_sensitivity",
]
