"""Exact propagation of a linear mode: matrix exponentials and Taylor terms.

In every hybrid mode the augmented state obeys z' = Ã z with a constant 8×8 matrix
(:mod:`.modes`), so a segment is z(t0 + τ) = exp(Ã τ) z(t0) with no truncation error.
Here exp is computed by balancing (LAPACK gebal), then scaling and squaring of a
degree-23 Taylor polynomial; :class:`Propagator` sums the series for any τ from one set
of vectors (B^j / j!) v, so the event search can evaluate the exact state cheaply.
numpy only (small matrix products): scipy.linalg.expm calls multi-threaded BLAS whose
thread start-up dominates for 8×8 matrices.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lapack

__all__ = [
    "Propagator",
    "balance",
    "exp_from_terms",
    "expm",
    "matrix_powers",
    "norm1",
    "series_length",
    "series_terms",
]

_TAYLOR_TERMS = 24
_POWERS = np.arange(_TAYLOR_TERMS, dtype=float)


def balance(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, d) with B = D⁻¹ A D, D = diag(d): LAPACK gebal balancing, no permutation."""
    # LAPACK directly: scipy.linalg.matrix_balance costs ten times more in its wrapper
    bal, _, _, scale, info = lapack.dgebal(a, scale=1, permute=0)
    if info != 0:  # pragma: no cover - gebal fails only on invalid input
        raise ValueError(f"matrix balancing failed (LAPACK dgebal info = {info})")
    return bal, scale


def expm(a: np.ndarray) -> np.ndarray:
    """exp(A) by balancing, scaling and squaring of a degree-23 Taylor polynomial."""
    bal, d = balance(a)
    norm = norm1(bal)
    return exp_from_terms(series_terms(bal, norm), norm, 1.0) * d[:, None] / d[None, :]


def norm1(a: np.ndarray) -> float:
    """The 1-norm (largest column sum of |a|) that sets the Taylor scaling."""
    return float(np.max(np.sum(np.abs(a), axis=0)))


def matrix_powers(m: np.ndarray, count: int) -> np.ndarray:
    """m^1 .. m^count, stacked (count, n, n), by doubling: the powers j in (h, 2h] are
    the known ones times m^h, one batched product per doubling."""
    out = np.empty((count, *m.shape))
    out[0] = m
    have = 1
    while have < count:
        take = min(have, count - have)
        np.matmul(out[:take], out[have - 1], out=out[have : have + take])
        have += take
    return out


def series_terms(bal: np.ndarray, norm: float) -> np.ndarray:
    """The Taylor matrices B^j / j!, j = 0..23, of a balanced mode matrix B, stacked.

    ``norm`` is ‖B‖₁.  Powers of C = B / s, s = max(‖B‖₁, 1) (no power overflows), by
    doubling (:func:`matrix_powers`: 5 batched products instead of 23 one by one); then
    B^j / j! = C^j · s^j / j! with the factors as a running product (rounding as the
    one-by-one recurrence: the terms agree with it to 2e-15).
    """
    s = max(norm, 1.0)
    powers = np.empty((_TAYLOR_TERMS, *bal.shape))
    powers[0] = np.eye(len(bal))
    powers[1:] = matrix_powers(bal / s, _TAYLOR_TERMS - 1)
    factors = np.cumprod(np.concatenate(([1.0], s / _POWERS[1:])))  # s^j / j!
    powers *= factors[:, None, None]
    return powers


def series_length(x: float) -> int:
    """Terms j = 0..K−1 of Σ x^j / j! after which the tail is below 1e-18 (x <= 0.5).

    With ‖B‖₁τ <= x, the dropped terms of any (B^j / j!) v τ^j sum to less than
    1e-18 ‖v‖₁: far below the rounding of the kept ones (K = 17 at x = 0.5).
    """
    term, k = 1.0, 1
    while term >= 1e-18 and k < _TAYLOR_TERMS:
        term *= x / k
        k += 1
    return k


def exp_from_terms(terms: np.ndarray, norm: float, tau: float) -> np.ndarray:
    """exp(B τ) from the Taylor matrices of B (scaling and squaring when ‖B‖τ > 0.5)."""
    sq = max(0, math.ceil(math.log2(norm * tau / 0.5))) if norm * tau > 0.5 else 0
    out = (((tau / 2.0**sq) ** _POWERS) @ terms.reshape(len(terms), -1)).reshape(terms.shape[1:])
    for _ in range(sq):
        out = out @ out
    return out


class Propagator:
    """z(τ) = exp(Aτ) z for one start state, any τ in [0, τ_max], by a Taylor series.

    The series Σ τ^j (B^j / j!) v in balanced coordinates (v = D⁻¹ z) is summed for
    every τ from one set of vectors (B^j / j!) v, computed by one batched product with
    the mode's cached ``terms``; when ‖B‖τ_max > 0.5 the interval is split into equal
    sub-steps.
    """

    def __init__(
        self, terms: np.ndarray, norm: float, scale: np.ndarray, z: np.ndarray, tau_max: float
    ):
        self.terms, self.norm, self.scale = terms, norm, scale
        self.nsub = max(1, math.ceil(norm * tau_max / 0.5))
        self.v0 = z / scale
        self.w = terms @ self.v0 if self.nsub == 1 else None

    def coefficients(self) -> np.ndarray:
        """(24, NZ): the Taylor coefficients of z(τ) in the original coordinates,
        z(τ) = Σ τ^j c_j (one series interval only, ``w`` not None)."""
        assert self.w is not None
        return self.w * self.scale

    def __call__(self, tau: float) -> np.ndarray:
        if self.w is not None:
            return (tau**_POWERS @ self.w) * self.scale
        v = self.v0
        n = max(1, math.ceil(self.norm * tau / 0.5))
        coef = (tau / n) ** _POWERS
        for _ in range(n):
            v = coef @ (self.terms @ v)
        return v * self.scale
