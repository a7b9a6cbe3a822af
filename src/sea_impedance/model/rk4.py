"""The RK4 periods of :class:`~sea_impedance.model.plant.SeaMotion`, one source, two runs.

:func:`integrate` is written in the subset of Python that numba compiles: run
as it is, on lists, it integrates one period in a few tens of microseconds,
which suits a closed loop that decides each command after the last period; run
compiled, on arrays, a whole log's periods take about a hundredth of the time,
which is what the friction fit of :func:`~sea_impedance.identify.identify`
(hundreds of simulations of thousands of periods) spends its time on.

numba is optional (``pip install "sea-impedance[fast]"``): without it, or with
the environment variable ``SEA_IMPEDANCE_JIT=0``, :func:`periods` runs the same
function uncompiled. Both runs do the same floating-point operations in the same
order (no fast-math), so they agree to rounding; the tests hold them to it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, MutableSequence, Sequence

import numpy as np

__all__ = ["integrate", "periods", "compiled"]


def integrate(a_p: float, a_w: float, a_x: float, b_v: float, b_phi: float, fr: float,
              inv_wc: float, vlim: float, h: float, m: int, cmd: Sequence[float],
              phi: Sequence[float], base: int, state: MutableSequence[float],
              out: MutableSequence[float]) -> None:
    """Integrate ``len(cmd)`` sample periods of ``m`` RK4 substeps ``h`` each, in place.

    The motor acceleration is ``a_p phi_A + a_w omega + a_x xi + b_v v + b_phi
    phi_L - fr tanh(omega inv_wc)`` with ``v`` the period's command saturated at
    ``vlim``; ``phi_A' = omega``, ``xi' = v - omega``. The hand position of
    period ``k``, substep ``j`` is read at ``phi[base + 2 (k m + j) + {0, 1, 2}]``
    (the half-substep grid). ``state`` (``phi_A, omega, xi``) is advanced;
    ``out[2 k]`` and ``out[2 k + 1]`` receive ``phi_A`` and ``omega`` at the
    start of period ``k``. Nothing is checked (the function must stay
    compilable by numba).

    Parameters
    ----------
    a_p : float
        Acceleration per motor position, 1/s² (``-K_s / J_A``).
    a_w : float
        Acceleration per motor velocity, 1/s (``-(b_f + K_pv) / J_A``).
    a_x : float
        Acceleration per integral state, 1/s² (``K_iv / J_A``).
    b_v : float
        Acceleration per velocity command, 1/s (``K_pv / J_A``).
    b_phi : float
        Acceleration per hand position, 1/s² (``K_s / J_A``).
    fr : float
        Coulomb friction over the inertia, rad/s² (0: no friction).
    inv_wc : float
        Inverse of the friction's velocity scale, s/rad.
    vlim : float
        Saturation of the command, rad/s (``math.inf``: none).
    h : float
        Substep, s.
    m : int
        Substeps per period.
    cmd : sequence of float
        Velocity command of each period, rad/s.
    phi : sequence of float
        Hand position, rad, on the half-substep grid (step ``h / 2``): at
        least ``base + 2 m len(cmd) + 1`` points.
    base : int
        Index in ``phi`` of the first period's start.
    state : mutable sequence of float
        ``[phi_A, omega, xi]`` (rad, rad/s, rad), advanced in place past the
        last period.
    out : mutable sequence of float
        At least ``2 len(cmd)`` entries, written in place.

    See Also
    --------
    periods : The same over a whole command, compiled when it can be.
    sea_impedance.model.plant.SeaMotion : Where the coefficients come from.

    Examples
    --------
    One 1 ms period of a 1 rad/s command on the paper's platform (the
    coefficients of :class:`~sea_impedance.model.plant.SeaMotion`, rounded),
    from rest:

    >>> from sea_impedance.model.rk4 import integrate
    >>> state, out = [0.0, 0.0, 0.0], [0.0, 0.0]
    >>> integrate(-70.14, -74.78, 1950.0, 66.23, 70.14, 0.0, 100.0, 44.0, 1e-4, 10,
    ...           [1.0], [0.0] * 21, 0, state, out)
    >>> round(state[1], 3)
    0.065
    """
    hh = 0.5 * h
    h6 = h / 6.0
    phiA = state[0]
    omega = state[1]
    xi = state[2]
    i = base
    for k in range(len(cmd)):
        out[2 * k] = phiA
        out[2 * k + 1] = omega
        u = cmd[k]
        v = vlim if u > vlim else (-vlim if u < -vlim else u)
        c = b_v * v
        # The acceleration written out at the four stages (a call per stage costs a third
        # of the uncompiled time); the friction's tanh only where there is friction.
        for _ in range(m):
            p0 = phi[i]
            p1 = phi[i + 1]
            p2 = phi[i + 2]
            i += 2
            a1 = a_p * phiA + a_w * omega + a_x * xi + c + b_phi * p0
            if fr != 0.0:
                a1 -= fr * math.tanh(omega * inv_wc)
            w2 = omega + hh * a1
            x2 = xi + hh * (v - omega)
            q2 = phiA + hh * omega
            a2 = a_p * q2 + a_w * w2 + a_x * x2 + c + b_phi * p1
            if fr != 0.0:
                a2 -= fr * math.tanh(w2 * inv_wc)
            w3 = omega + hh * a2
            x3 = xi + hh * (v - w2)
            q3 = phiA + hh * w2
            a3 = a_p * q3 + a_w * w3 + a_x * x3 + c + b_phi * p1
            if fr != 0.0:
                a3 -= fr * math.tanh(w3 * inv_wc)
            w4 = omega + h * a3
            x4 = xi + h * (v - w3)
            q4 = phiA + h * w3
            a4 = a_p * q4 + a_w * w4 + a_x * x4 + c + b_phi * p2
            if fr != 0.0:
                a4 -= fr * math.tanh(w4 * inv_wc)
            phiA += h6 * (omega + 2.0 * w2 + 2.0 * w3 + w4)
            xi += h6 * (6.0 * v - omega - 2.0 * w2 - 2.0 * w3 - w4)
            omega += h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    state[0] = phiA
    state[1] = omega
    state[2] = xi


_COMPILED: list[Callable[..., None] | None] = []


def compiled() -> Callable[..., None] | None:
    """:func:`integrate` compiled by numba (once per process, cached on disk), or None.

    None when numba is not installed or ``SEA_IMPEDANCE_JIT`` is ``0``. The
    environment variable is read at every call; the numba function is built
    once (compiled at its first call) and kept for the process.

    Returns
    -------
    callable or None
        The numba dispatcher of :func:`integrate`, or None.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from sea_impedance.model.rk4 import compiled
    >>> with mock.patch.dict(os.environ, {"SEA_IMPEDANCE_JIT": "0"}):
    ...     print(compiled())
    None
    """
    if os.environ.get("SEA_IMPEDANCE_JIT", "1").strip() == "0":
        return None
    if not _COMPILED:
        try:
            import numba
        except ImportError:
            _COMPILED.append(None)
        else:
            _COMPILED.append(numba.njit(cache=True)(integrate))
    return _COMPILED[0]


def periods(coefficients: Sequence[float], m: int, cmd: np.ndarray, phi: np.ndarray,
            state: MutableSequence[float]) -> np.ndarray:
    """:func:`integrate` over a whole command, compiled when it can be.

    Compiled by numba when :func:`compiled` gives it (the first call in a
    process compiles, or loads the disk cache), else run as it is; both give
    the same result to rounding.

    Parameters
    ----------
    coefficients : sequence of float
        ``a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h`` of :func:`integrate`
        (e.g. ``SeaMotion.coefficients``).
    m : int
        Substeps per period.
    cmd : numpy.ndarray
        ``(n,)`` velocity command of each period, rad/s.
    phi : numpy.ndarray
        Hand position, rad, on the half-substep grid (step ``h / 2``) from the
        first period's start: at least ``2 m n + 1`` points.
    state : mutable sequence of float
        ``[phi_A, omega, xi]`` (rad, rad/s, rad), advanced in place past the
        last period.

    Returns
    -------
    numpy.ndarray
        ``(n, 2)``: ``phi_A`` (rad) and ``omega`` (rad/s) at the start of each
        period.

    Examples
    --------
    0.1 s of a 1 rad/s command in 1 ms periods, uncompiled here
    (``SEA_IMPEDANCE_JIT=0``) so that the example does not wait for numba:

    >>> import os
    >>> from unittest import mock
    >>> import numpy as np
    >>> from sea_impedance.model.rk4 import periods
    >>> coefficients = (-70.14, -74.78, 1950.0, 66.23, 70.14, 0.0, 100.0, 44.0, 1e-4)
    >>> state = [0.0, 0.0, 0.0]
    >>> with mock.patch.dict(os.environ, {"SEA_IMPEDANCE_JIT": "0"}):
    ...     out = periods(coefficients, 10, np.ones(100), np.zeros(2001), state)
    >>> out.shape, round(state[1], 3)
    ((100, 2), 1.001)
    """
    n = int(np.size(cmd))
    a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h = (float(c) for c in coefficients)
    run = compiled()
    if run is not None:
        st = np.asarray(state, dtype=float).copy()
        out = np.empty(2 * n)
        run(a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h, int(m),
            np.ascontiguousarray(cmd, dtype=float), np.ascontiguousarray(phi, dtype=float), 0,
            st, out)
        state[:] = st.tolist()
        return out.reshape(n, 2)
    lst = list(state)
    flat = [0.0] * (2 * n)
    integrate(a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h, int(m),
              np.asarray(cmd, dtype=float).tolist(), np.asarray(phi, dtype=float).tolist(), 0,
              lst, flat)
    state[:] = lst
    return np.array(flat).reshape(n, 2)
