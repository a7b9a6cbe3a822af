"""Rational functions ``num(s) / den(s)`` evaluated at frequency points and realized.

The arithmetic of controller blocks built from poles and zeros (products, sums,
the flat low-pass), evaluated on a grid without a state space, and realized
once at the end with a balanced state space.
"""

from __future__ import annotations

import math

import control
import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike

from ..errors import InvalidParameterError

__all__ = ["Rational", "Series", "flat_lowpass", "rational_of"]


def _poly_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The sum of two coefficient arrays, highest power first (``np.polyadd`` without its
    polynomial objects: the blocks are rebuilt thousands of times in a design)."""
    if a.size < b.size:
        a, b = b, a
    out = a.copy()
    out[a.size - b.size:] += b
    return out


class Rational:
    """A rational function ``num(s) / den(s)``, coefficients highest power first.

    ``r1 * r2`` and ``r1 + r2`` are the product and the sum (not reduced: common
    factors stay); ``r(s)`` evaluates at the points ``s`` (e.g. ``1j * omega``,
    rad/s) without a state space.

    Parameters
    ----------
    num, den : array_like
        Numerator and denominator coefficients, highest power of ``s`` first
        (a scalar is a constant); stored as 1-D float arrays.

    Attributes
    ----------
    num, den : numpy.ndarray
        The coefficients, highest power first.

    See Also
    --------
    rational_of : The :class:`Rational` of a SISO ``control.TransferFunction``.

    Examples
    --------
    >>> r = Rational([1.0], [1.0, 1.0])          # 1 / (s + 1)
    >>> complex(r(1j))
    (0.5-0.5j)
    >>> (r * r).den, (r + r).num
    (array([1., 2., 1.]), array([2., 2.]))
    """

    def __init__(self, num: ArrayLike, den: ArrayLike) -> None:
        self.num = np.atleast_1d(np.asarray(num, dtype=float))
        self.den = np.atleast_1d(np.asarray(den, dtype=float))

    def __mul__(self, other: Rational) -> Rational:
        return Rational(np.convolve(self.num, other.num), np.convolve(self.den, other.den))

    def __add__(self, other: Rational) -> Rational:
        return Rational(_poly_add(np.convolve(self.num, other.den),
                                  np.convolve(other.num, self.den)),
                        np.convolve(self.den, other.den))

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return _horner(self.num, s) / _horner(self.den, s)

    def statespace(self, scale: float) -> tuple[np.ndarray, ...]:
        """A state-space realization ``(A, B, C, D)``, scaled for numerical conditioning.

        ``H(s) = Hn(s / scale)``: ``Hn`` is realized by
        ``scipy.signal.tf2ss`` (controllable canonical form), its ``A``
        balanced by a diagonal similarity (``scipy.linalg.matrix_balance``,
        not a Gramian-balanced realization), then ``A`` and ``B`` are scaled
        by ``scale``. Numerator coefficients below ``1e-13`` times the largest
        (after normalization) are taken as exact cancellations and zeroed.

        Parameters
        ----------
        scale : float
            Frequency, rad/s, that normalizes ``s`` (a typical corner of the
            function, e.g. its fastest pole); must be positive.

        Returns
        -------
        A, B, C, D : numpy.ndarray
            Shapes ``(n, n)``, ``(n, 1)``, ``(1, n)``, ``(1, 1)`` with ``n``
            the degree of the denominator (leading zeros trimmed); a constant
            gives ``n = 1`` with ``A = B = C = 0`` (``tf2ss``'s realization).

        Raises
        ------
        InvalidParameterError
            If the function is improper (numerator degree above the
            denominator's): it has no state-space realization.

        Examples
        --------
        >>> A, B, C, D = Rational([1.0, 0.0], [1.0, 10.0]).statespace(10.0)
        >>> A, B, C, D
        (array([[-10.]]), array([[10.]]), array([[-1.]]), array([[1.]]))
        """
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
        A, B, C, D = _controllable_form(nn / lead, dn / lead)
        if A.size:
            _, (sc, _perm) = la.matrix_balance(A, permute=False, separate=True)
            A = (A * sc) / sc[:, None]
            B, C = B / sc[:, None], C * sc
        return scale * A, scale * B, C, D


def _horner(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``numpy.polyval(p, s)`` in place: the same operations in the same order (so the same
    values), without its allocations (the specification design evaluates thousands)."""
    s = np.asarray(s)
    y = np.full(s.shape, p[0], dtype=np.result_type(s, p))
    for c in p[1:]:
        y *= s
        y += c
    return y


def _controllable_form(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, ...]:
    """``scipy.signal.tf2ss``'s realization of ``num / den`` (monic ``den``, ``num`` of the
    same length), built directly: this runs in the specification design's inner loop."""
    k = den.size
    if k == 1:
        return np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.array([[num[0]]])
    A = np.eye(k - 1, k - 1, -1)
    A[0] = -den[1:]
    B = np.zeros((k - 1, 1))
    B[0, 0] = 1.0
    C = (num[1:] - num[0] * den[1:]).reshape(1, k - 1)
    return A, B, C, np.array([[num[0]]])


class Series:
    """Two rational functions in series, ``first(s) second(s)``, kept apart.

    Evaluated as the product of the two values and realized as two state
    spaces in series, so that neither the product's coefficients (whose
    degree adds up, and whose conditioning multiplies) nor a realization of
    them is formed.

    Parameters
    ----------
    first, second : Rational or Series
        The factors; ``first`` acts first on the input.

    Examples
    --------
    >>> import numpy as np
    >>> h = Series(Rational([1.0], [1.0, 1.0]), Rational([2.0], [1.0, 3.0]))
    >>> product = Rational([1.0], [1.0, 1.0]) * Rational([2.0], [1.0, 3.0])
    >>> bool(np.isclose(h(np.array([1j]))[0], product(np.array([1j]))[0], rtol=1e-15))
    True
    >>> [m.shape for m in h.statespace(1.0)]
    [(2, 2), (2, 1), (1, 2), (1, 1)]
    """

    def __init__(self, first: Rational | Series, second: Rational | Series) -> None:
        self.first, self.second = first, second

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return self.first(s) * self.second(s)

    def statespace(self, scale: float) -> tuple[np.ndarray, ...]:
        """A state-space realization ``(A, B, C, D)``: each factor's (:meth:`Rational.statespace`) in series.

        Parameters
        ----------
        scale : float
            Frequency, rad/s, that normalizes ``s`` in each factor's realization.

        Returns
        -------
        A, B, C, D : numpy.ndarray
            The series connection, ``first``'s states first.
        """
        A1, B1, C1, D1 = self.first.statespace(scale)
        A2, B2, C2, D2 = self.second.statespace(scale)
        n1, n2 = A1.shape[0], A2.shape[0]
        A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
        B = np.vstack([B1, B2 @ D1])
        C = np.hstack([D2 @ C1, C2])
        return A, B, C, D2 @ D1


def flat_lowpass(w: float, n: int) -> Rational:
    """A low-pass of relative degree 2 that is unity to order ``s^(n-2)``.

    ``N(s/w) / (1 + s/w)^n`` with ``N`` the binomial series of the
    denominator cut at degree ``n - 2``, so that the function is
    ``1 + O(s^(n-1))`` at low frequency and rolls off as ``s^-2`` above ``w``.

    Parameters
    ----------
    w : float
        Corner frequency of the ``n`` real poles, rad/s (positive).
    n : int
        Number of poles, at least 2 (``n = 2`` is ``1 / (1 + s/w)^2``).

    Returns
    -------
    Rational
        Numerator of degree ``n - 2``, denominator of degree ``n``.

    Examples
    --------
    >>> f = flat_lowpass(100.0, 3)         # (1 + 3 s/w) / (1 + s/w)^3
    >>> f.num, f.den.size
    (array([0.03, 1.  ]), 4)
    >>> float(f(0.0)), round(abs(complex(f(100j))), 4)
    (1.0, 1.118)
    """
    num = [math.comb(n, k) / w**k for k in range(n - 1)][::-1]
    den = np.array([1.0])
    for _ in range(n):
        den = np.convolve(den, [1.0 / w, 1.0])
    return Rational(num, den)


def rational_of(tf: control.TransferFunction) -> Rational:
    """The SISO transfer function ``tf`` as a :class:`Rational`.

    Parameters
    ----------
    tf : control.TransferFunction
        A SISO transfer function (of a MIMO one, only the channel ``(0, 0)``
        is read, without a check).

    Returns
    -------
    Rational
        The same numerator and denominator coefficients.

    Examples
    --------
    >>> import control
    >>> r = rational_of(control.tf([2.0], [1.0, 3.0]))
    >>> r.num, r.den
    (array([2.]), array([1., 3.]))
    """
    return Rational(np.asarray(tf.num[0][0], dtype=float), np.asarray(tf.den[0][0], dtype=float))
