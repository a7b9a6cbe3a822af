"""Rational functions ``num(s) / den(s)`` evaluated at frequency points and realized.

The arithmetic of controller blocks built from poles and zeros (products, sums,
the flat low-pass), evaluated on a grid without a state space, and realized
once at the end with a balanced state space.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import control
import numpy as np
import scipy.linalg as la
from scipy.signal import tf2ss

from ..errors import InvalidParameterError

__all__ = ["Rational", "flat_lowpass", "rational_of"]


def _poly_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The sum of two coefficient arrays, highest power first (``np.polyadd`` without its
    polynomial objects: the blocks are rebuilt thousands of times in a design)."""
    if a.size < b.size:
        a, b = b, a
    out = a.copy()
    out[a.size - b.size:] += b
    return out


class Rational:
    """A rational function num(s)/den(s), coefficients highest power first."""

    def __init__(self, num: Any, den: Any):
        self.num = np.atleast_1d(np.asarray(num, dtype=float))
        self.den = np.atleast_1d(np.asarray(den, dtype=float))

    def __mul__(self, other: Rational) -> Rational:
        return Rational(np.convolve(self.num, other.num), np.convolve(self.den, other.den))

    def __add__(self, other: Rational) -> Rational:
        return Rational(_poly_add(np.convolve(self.num, other.den),
                                  np.convolve(other.num, self.den)),
                        np.convolve(self.den, other.den))

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def statespace(self, scale: float) -> tuple[np.ndarray, ...]:
        """A balanced realization (A, B, C, D); ``scale`` (rad/s) normalizes the frequency."""
        den = np.trim_zeros(self.den, "f")
        num = np.concatenate([np.zeros(max(den.size - self.num.size, 0)), self.num])
        if np.any(num[:num.size - den.size] != 0.0):
            raise InvalidParameterError(
                f"the rational function is improper (numerator degree {self.num.size - 1} above "
                f"the denominator's {den.size - 1}); it has no state-space realization.")
        num = num[num.size - den.size:]
        # H(s) = Hn(s / scale): realize Hn, then A = scale An, B = scale Bn.
        k = np.arange(den.size - 1, -1, -1)
        dn = den * scale ** k
        nn = num * scale ** k
        nn[np.abs(nn) < 1e-13 * np.abs(nn).max()] = 0.0    # exact cancellations of degree
        lead = dn[0]
        with warnings.catch_warnings():    # exact cancellations leave tiny leading coefficients
            warnings.simplefilter("ignore")
            A, B, C, D = tf2ss(nn / lead, dn / lead)
        if A.size:
            _, (sc, _perm) = la.matrix_balance(A, permute=False, separate=True)
            A = (A * sc) / sc[:, None]
            B, C = B / sc[:, None], C * sc
        return scale * A, scale * B, C, D


def flat_lowpass(w: float, n: int) -> Rational:
    """``N(s/w) / (1 + s/w)^n`` with ``N`` the binomial series of the denominator cut at
    degree ``n - 2``: unity to order ``s^(n-2)``, relative degree 2."""
    num = [math.comb(n, k) / w**k for k in range(n - 1)][::-1]
    den = np.array([1.0])
    for _ in range(n):
        den = np.convolve(den, [1.0 / w, 1.0])
    return Rational(num, den)


def rational_of(tf: control.TransferFunction) -> Rational:
    """The SISO transfer function ``tf`` as a :class:`Rational`."""
    return Rational(np.asarray(tf.num[0][0], dtype=float), np.asarray(tf.den[0][0], dtype=float))
