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
    start of period ``k``.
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

    None when numba is not installed or ``SEA_IMPEDANCE_JIT`` is ``0``.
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

    ``coefficients`` are ``a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h``;
    ``phi`` is the hand position on the half-substep grid from the first
    period. Returns the ``(len(cmd), 2)`` array of ``phi_A`` and ``omega`` at
    the start of each period; ``state`` is advanced past the last.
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
