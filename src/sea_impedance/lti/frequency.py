"""The frequency response ``G(lam) = C (lam I - A)^-1 B + D``, batched over the points.

One primitive for continuous and discrete systems alike: the caller chooses the
points (``lam = j omega`` for a continuous system, ``lam = exp(j omega dt)`` for a
sampled one). Each point costs one LU solve of the state dimension; the points
are solved as one batch, in chunks that bound the memory.
"""

from __future__ import annotations

from typing import TypeAlias

import control
import numpy as np
from numpy.typing import ArrayLike

from ..errors import DimensionError, InvalidParameterError

__all__ = ["db", "freqresp", "phase_deg", "poles", "siso_response", "state_matrices"]

Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
#: What the functions here accept as a system: a python-control system or ``(A, B, C, D)``.
System: TypeAlias = control.StateSpace | control.TransferFunction | tuple[ArrayLike, ...]

_CHUNK = 4096          # points per batched solve: 4096 x 30 x 30 complex is 59 MB


def poles(sys: System) -> np.ndarray:
    """The poles of a system: the eigenvalues of its ``A`` (none for a static gain).

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or tuple
        The system, or its matrices ``(A, B, C, D)`` (see :func:`state_matrices`).

    Returns
    -------
    numpy.ndarray
        The eigenvalues of ``A``, shape ``(n,)``, in ``numpy.linalg.eigvals``
        order: rad/s (s-plane) for a continuous system, z-plane points for a
        discrete one; empty for a static gain.

    Raises
    ------
    InvalidParameterError
        If ``sys`` is neither a python-control system nor a tuple.
    DimensionError
        If the matrices do not fit together.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> poles((np.array([[-2.0]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))))
    array([-2.])
    >>> np.sort(poles(control.tf([1.0], [1.0, 3.0, 2.0])))
    array([-2., -1.])
    """
    A = state_matrices(sys)[0]
    return np.linalg.eigvals(A) if A.size else np.array([])


def state_matrices(sys: System) -> Matrices:
    """``(A, B, C, D)`` of a system as 2-D float arrays of consistent shapes.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or tuple
        A system (a transfer function is realized by ``control.ss``), or its
        four matrices ``(A, B, C, D)`` as array_like; with an empty ``A`` the
        tuple is a static gain ``D``, whatever ``B`` and ``C`` hold.

    Returns
    -------
    A, B, C, D : numpy.ndarray
        Float arrays of shapes ``(n, n)``, ``(n, m)``, ``(p, n)`` and
        ``(p, m)`` (``n = 0`` for a static gain).

    Raises
    ------
    InvalidParameterError
        If ``sys`` is neither a python-control system nor a tuple.
    DimensionError
        If a tuple does not have four items, or the four matrices do not fit
        together.

    Examples
    --------
    >>> import control
    >>> A, B, C, D = state_matrices(control.tf([1.0], [1.0, 1.0]))
    >>> A, B, C, D
    (array([[-1.]]), array([[1.]]), array([[1.]]), array([[0.]]))
    >>> [M.shape for M in state_matrices(control.ss([], [], [], [[2.0, 3.0]]))]
    [(0, 0), (0, 2), (1, 0), (1, 2)]
    """
    if isinstance(sys, tuple):
        if len(sys) != 4:
            raise DimensionError(
                f"a system given as matrices is the tuple (A, B, C, D), got {len(sys)} items.")
        A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in sys)
        if A.size == 0:
            p, m = D.shape
            A = np.zeros((0, 0))
            B, C = np.zeros((0, m)), np.zeros((p, 0))
    elif isinstance(sys, (control.StateSpace, control.TransferFunction)):
        ss = control.ss(sys) if isinstance(sys, control.TransferFunction) else sys
        n, m, p = ss.nstates, ss.ninputs, ss.noutputs
        A = np.asarray(ss.A, dtype=float).reshape(n, n)
        B = np.asarray(ss.B, dtype=float).reshape(n, m)
        C = np.asarray(ss.C, dtype=float).reshape(p, n)
        D = np.asarray(ss.D, dtype=float).reshape(p, m)
    else:
        raise InvalidParameterError(
            f"expected a control.StateSpace, a TransferFunction or a tuple (A, B, C, D), got "
            f"{type(sys).__name__}.")
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0],
                                                                                B.shape[1]):
        raise DimensionError(
            f"the matrices do not fit together: A {A.shape}, B {B.shape}, C {C.shape}, "
            f"D {D.shape} (A is n x n, B n x m, C p x n, D p x m).")
    return A, B, C, D


def freqresp(sys: System, points: ArrayLike) -> np.ndarray:
    """``C (lam I - A)^-1 B + D`` at every point ``lam``, shape ``(points, outputs, inputs)``.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or tuple
        The system, or its matrices ``(A, B, C, D)`` (see :func:`state_matrices`).
    points : array_like of complex
        Where to evaluate: ``1j * omega`` (``omega`` in rad/s) for a
        continuous system, ``exp(1j * omega * dt)`` (``dt`` in s) for a
        discrete one. Flattened. The system's own ``dt`` is not read: the
        points decide.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(points), p, m)``: output unit per input unit.

    Raises
    ------
    InvalidParameterError
        If ``sys`` is neither a python-control system nor a tuple.
    DimensionError
        If the matrices do not fit together.

    See Also
    --------
    siso_response : One channel, solving for one input column only.

    Examples
    --------
    >>> import control, numpy as np
    >>> g = freqresp(control.tf([1.0], [1.0, 1.0]), np.array([1j]))
    >>> bool(np.isclose(g[0, 0, 0], 0.5 - 0.5j))
    True
    """
    A, B, C, D = state_matrices(sys)
    lam = np.asarray(points, dtype=complex).reshape(-1)
    out = np.empty((lam.size, *D.shape), dtype=complex)
    out[...] = D
    n = A.shape[0]
    if n == 0 or lam.size == 0 or D.size == 0:
        return out
    eye = np.eye(n)
    for lo in range(0, lam.size, _CHUNK):
        chunk = lam[lo:lo + _CHUNK]
        X = np.linalg.solve(chunk[:, None, None] * eye - A,
                            np.broadcast_to(B.astype(complex), (chunk.size, *B.shape)))
        out[lo:lo + chunk.size] += C @ X
    return out


def siso_response(sys: System, points: ArrayLike, *, output: int = 0,
                  input: int = 0) -> np.ndarray:
    """One channel of :func:`freqresp`, shape ``(len(points),)``.

    Only the ``input`` column is solved for, so a channel of a wide system costs
    no more than a single-input one.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or tuple
        The system, or its matrices ``(A, B, C, D)`` (see :func:`state_matrices`).
    points : array_like of complex
        Where to evaluate, as in :func:`freqresp`.
    output, input : int
        The channel: 0-based output row and input column (default 0, 0).

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(points),)``: output unit per input unit.

    Raises
    ------
    DimensionError
        If the channel ``(output, input)`` does not exist, or the matrices do
        not fit together.
    InvalidParameterError
        If ``sys`` is neither a python-control system nor a tuple.

    Examples
    --------
    The second input of ``x' = -x + u1 + 2 u2``, ``y = x``, at 0 and 1 rad/s:

    >>> import control
    >>> G = control.ss(-1.0, [[1.0, 2.0]], 1.0, [[0.0, 0.0]])
    >>> siso_response(G, [0j, 1j], input=1)
    array([2.+0.j, 1.-1.j])
    """
    A, B, C, D = state_matrices(sys)
    p, m = D.shape
    if not (0 <= output < p and 0 <= input < m):
        raise DimensionError(
            f"the system has {p} output(s) and {m} input(s); channel ({output}, {input}) "
            "does not exist.")
    return freqresp((A, B[:, input:input + 1], C[output:output + 1],
                     D[output:output + 1, input:input + 1]), points)[:, 0, 0]


def db(Z: ArrayLike) -> np.ndarray:
    """Magnitude of a complex response in dB (-inf at zero).

    Parameters
    ----------
    Z : array_like
        Complex (or real) response, any shape.

    Returns
    -------
    numpy.ndarray
        ``20 log10 |Z|``, dB, the shape of ``Z``; ``-inf`` where ``Z`` is 0
        (without a warning).

    Examples
    --------
    >>> db([1.0, 10.0, 1j, 0.0])
    array([  0.,  20.,   0., -inf])
    """
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(Z))


def phase_deg(Z: ArrayLike) -> np.ndarray:
    """Phase of a complex response, degrees in [-180, 180] (``numpy.angle``).

    Parameters
    ----------
    Z : array_like
        Complex (or real) response, any shape.

    Returns
    -------
    numpy.ndarray
        The phase, degrees, the shape of ``Z``; not unwrapped. A negative
        real number gives 180, or -180 when its imaginary part is ``-0.0``.

    Examples
    --------
    >>> phase_deg([1j, -1.0, 1.0 - 1.0j])
    array([ 90., 180., -45.])
    """
    return np.degrees(np.angle(Z))  # type: ignore[arg-type]  # numpy's stub: complex array_like
