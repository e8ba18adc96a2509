"""One formula, two backends: the array module for floats, numpy arrays or CasADi symbols.

A model formula is written once against a namespace ``xp`` (``sin``, ``cos``, ``sqrt``,
``exp``, ``fabs``, ...) and evaluated on numbers and numpy arrays (``xp`` = numpy) or on
CasADi ``SX``/``MX``/``DM`` expressions (``xp`` = casadi), so that the same source gives
the numeric check and the differentiable expression of an optimisation problem.
CasADi is not imported here: no CasADi matrix exists before a caller imported casadi, so
the numeric commands start without it.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

__all__ = ["array_module", "constant_grid", "is_symbolic", "vmax", "vmin"]


def is_symbolic(*args: Any) -> bool:
    """Is any argument a CasADi matrix (``SX``, ``MX`` or ``DM``)?"""
    ca = sys.modules.get("casadi")  # not imported: no argument can be one
    return ca is not None and any(isinstance(a, (ca.SX, ca.MX, ca.DM)) for a in args)


def array_module(*args: Any) -> Any:
    """``casadi`` if any argument is a CasADi matrix, else ``numpy``."""
    return sys.modules["casadi"] if is_symbolic(*args) else np


def vmax(values: list[Any]) -> Any:
    """Largest entry of a list of numbers, arrays or CasADi columns."""
    xp = array_module(*values)
    if xp is np:
        return max(float(np.max(v)) for v in values)
    return xp.mmax(xp.vertcat(*values))


def vmin(values: list[Any]) -> Any:
    """Smallest entry of a list of numbers, arrays or CasADi columns."""
    return -vmax([-v for v in values])


def constant_grid(xp: Any, values: np.ndarray) -> Any:
    """A constant grid for backend ``xp``: the numpy array itself, or a CasADi column."""
    return values if xp is np else xp.DM(values)
