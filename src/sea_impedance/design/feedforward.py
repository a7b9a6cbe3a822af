"""A convex correction of the specification design's feedforward, at fixed feedback.

The specification design (:mod:`~sea_impedance.design.spec`) chooses its seven
numbers by a local optimizer, and its feedforward ``C_ff`` inverts the
*nominal* SEA: on the other models it leaves an error that another
feedforward would reduce (``analysis.motion_bound`` measures by how much).
With the feedback ``C_fb`` fixed, every figure the judge
(:class:`~sea_impedance.loop.ModelGrid`) reads is affine or convex in the
feedforward: with ``K_tau = C_ff + C_fb (R - 1)``, ``K_e = C_ff + C_fb R``,
the loop's ``S = 1 / (1 + G C_fb)`` does not move, and on every model, at
every point, in the continuous and the sampled-data loop::

    e       = S (T - G2 - G K_tau T)          (affine in C_ff)
    omega_d = K_tau T + C_fb e                 (affine in C_ff)
    Z       = (e - T) / s                      (the rendered impedance, affine)

So the feedforward ``C_ff (1 + sum_j c_j phi_j(s))``, with ``phi_j`` the
Laguerre functions ``sqrt(2 p) (s - p)^(j-1) / (s + p)^j`` (stable, strictly
proper: the correction leaves the controller's high-frequency gain to ``C_ff``)
and real ``c``, is chosen by one second-order cone program: the worst model's
error on the motion (its RMS over the lines, or the tone's) minimized subject
to the design's own constraints at the same margins (passivity with its buffer
over the band on every model and both loops, the velocity limits for the
motion's peak bound, the gain bound above the gain band, the band error), all
on the judge's grid. ``c = 0`` (the design as it is) is feasible, so the
correction never does worse on the design models; the verification on other
models judges it like any design.

References
----------
Yu and Zou (2017), eq. (2)-(7). B. Wahlberg, "System identification using
Laguerre models", IEEE TAC 36(5), 1991 (the basis). S. Boyd and L.
Vandenberghe, *Convex Optimization*, 2004, Section 4.4 (second-order cone
programs).
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import cvxpy as cp
import numpy as np

from ..lti.rational import Rational, Series

if TYPE_CHECKING:
    from ..loop.response import ModelGrid

__all__ = ["laguerre", "feedforward_correction", "BASIS"]

#: Laguerre functions of the correction.
BASIS = 4


def laguerre(pole: float, n: int) -> list[Rational]:
    """The first ``n`` Laguerre functions ``sqrt(2 p) (s - p)^(j-1) / (s + p)^j``.

    Parameters
    ----------
    pole : float
        ``p``, rad/s, positive.
    n : int
        How many.

    Returns
    -------
    list of Rational
        ``phi_1 .. phi_n``, orthonormal on the imaginary axis.

    Examples
    --------
    >>> phi = laguerre(2.0, 2)
    >>> phi[0].num, phi[0].den
    (array([2.]), array([1., 2.]))
    >>> import numpy as np
    >>> round(float(abs(phi[1](np.array([2j]))[0])), 6)   # |phi_j(j w)| = sqrt(2 p) / |j w + p|
    0.707107
    """
    out, num, den = [], np.array([math.sqrt(2.0 * pole)]), np.array([1.0, pole])
    for _ in range(n):
        out.append(Rational(num, den))
        num, den = np.convolve(num, [1.0, -pole]), np.convolve(den, [1.0, pole])
    return out


def feedforward_correction(grid: ModelGrid, blocks: tuple[Rational, Rational | Series, Rational],
                           prewarp_hz: float | None, *, need_deg: np.ndarray,
                           gain: float, velocity_caps: np.ndarray,
                           band_error_Nm: float | None) -> tuple[Rational, float, float] | None:
    """The best ``1 + sum c_j phi_j`` multiplying ``C_ff``, by one cone program (module docstring).

    Parameters
    ----------
    grid : ModelGrid
        The design models, the motion, the bands, the rate and delay.
    blocks : tuple of Rational
        The design's ``C_fb``, ``C_ff`` and ``R``.
    prewarp_hz : float or None
        The Tustin pre-warp the controller is discretized with, Hz.
    need_deg : numpy.ndarray
        The passivity margin asked at each band frequency, degrees (the
        specification's and the design buffer).
    gain : float
        The gain bound of either channel above the gain band, (rad/s)/N·m.
    velocity_caps : numpy.ndarray
        Per model, the largest velocity command for the motion, rad/s.
    band_error_Nm : float or None
        The nominal model's largest error over the tracking band, N·m; None:
        not bounded.

    Returns
    -------
    (Rational, float, float) or None
        The factor ``1 + sum c_j phi_j``, the worst error on the design models
        before and after (the objective's unit, N·m); None when the program
        finds nothing better (by 0.5 %) or the solver fails.

    Examples
    --------
    See :func:`~sea_impedance.design_for_spec`, which applies it to every design.
    """
    spec = grid.spec
    Cfb, Cff, R = blocks
    lines = grid.lines
    if lines.components is not None:
        return None    # a sampled motion's peak is not a cone constraint of few terms
    broadband = spec.broadband
    top = float(np.max(grid.f[grid.i_lines]))
    phi = laguerre(2.0 * math.pi * max(top, 0.5), BASIS)
    points = [(grid.s, grid.g1, grid.tau_d), (grid.sampled_points(prewarp_hz) if spec.rate_hz
                                             else grid.s, grid.g1_sampled, grid.tau_d_sampled)]
    c = cp.Variable(BASIS)
    t = cp.Variable()
    cons: list[cp.Constraint] = []
    before = 0.0
    idx = grid.i_lines if broadband else np.array([grid.i_hand])
    weight = (lines.amplitudes_rad / math.sqrt(2.0)) if broadband else np.array(
        [spec.amplitude_rad])
    vel_weight = lines.amplitudes_rad if broadband else np.array([spec.amplitude_rad])
    band, s_band = grid.band, grid.s[grid.band]
    scale = 0.0      # one unit of error for both loops (the first loop's largest line)
    for loop, (pts, G, T) in enumerate(points):
        cfb, cff, r = Cfb(pts), Cff(pts), R(pts)
        Phi = np.array([f(pts) for f in phi])                 # (basis, points)
        k_tau0 = cff + cfb * (r - 1.0)
        S = 1.0 / (1.0 + G * cfb)
        e0 = S * (T - grid.g2 - G * k_tau0 * T)               # (models, points)
        E = -(S * G * T * cff)[:, None, :] * Phi[None, :, :]  # (models, basis, points)
        w0 = k_tau0 * T + cfb * e0
        W = (T * cff)[None, None, :] * Phi[None, :, :] + cfb[None, None, :] * E
        if loop == 0:
            scale = max(float(np.max(np.abs(e0[:, idx]) * weight)), 1e-300)
        for i in range(e0.shape[0]):
            # the objective: the worst model's error on the motion
            M = np.concatenate([(E[i][:, idx] * weight).real, (E[i][:, idx] * weight).imag],
                               axis=1).T / scale
            m0 = np.concatenate([(e0[i, idx] * weight).real, (e0[i, idx] * weight).imag]) / scale
            cons.append(cp.norm(M @ c + m0, 2) <= t)
            before = max(before, float(np.linalg.norm(m0)) * scale)
            # the velocity command for the motion: sum_k a_k |omega_d,k| <= cap
            vr, vi = (W[i][:, idx] * vel_weight).real.T, (W[i][:, idx] * vel_weight).imag.T
            v0 = w0[i, idx] * vel_weight
            mags = cp.norm(cp.vstack([vr @ c + v0.real, vi @ c + v0.imag]), 2, axis=0)
            cons.append(cp.sum(mags) <= velocity_caps[i])
            # passivity with the margin asked, every band frequency:
            # Z = (e - T) / s, |arg Z| <= 90 - m  <=>  Re(Z exp(+-j m)) >= 0
            zq = E[i][:, band] / s_band                          # (basis, band)
            z0 = (e0[i, band] - T[band]) / s_band
            zs = max(float(np.max(np.abs(z0))), 1e-300)
            for sign in (1.0, -1.0):
                rot = np.exp(1j * sign * np.radians(need_deg))
                cons.append(((zq * rot).real.T / zs) @ c >= -(z0 * rot).real / zs)
        if band_error_Nm is not None:
            track = grid.track
            er = (E[0][:, track] * spec.amplitude_rad)
            e0t = e0[0, track] * spec.amplitude_rad
            cons.append(cp.norm(cp.vstack([er.real.T @ c + e0t.real, er.imag.T @ c + e0t.imag]),
                                2, axis=0) <= band_error_Nm)
        if loop == 0:
            # the gain of either channel above the gain band (the continuous controller)
            high = grid.high
            dk = (cff[high] * Phi[:, high])                       # (basis, high)
            for k0 in (k_tau0[high], (cff + cfb * r)[high]):
                gr, gi = dk.real.T / gain, dk.imag.T / gain
                cons.append(cp.norm(cp.vstack([gr @ c + k0.real / gain, gi @ c + k0.imag / gain]),
                                    2, axis=0) <= 1.0)
    problem = cp.Problem(cp.Minimize(t), cons)
    try:
        with warnings.catch_warnings():
            # an inaccurate solution is judged below like any: only a better one is kept
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver="CLARABEL")
    except cp.SolverError:
        return None
    if problem.status not in ("optimal", "optimal_inaccurate") or c.value is None:
        return None
    coef = np.asarray(c.value, dtype=float)
    factor = Rational([1.0], [1.0])
    for cj, f in zip(coef, phi, strict=True):
        factor = factor + Rational(cj * f.num, f.den)
    after = _worst(grid, (Cfb, Series(Cff, factor), R), prewarp_hz, idx, weight)
    if not after < 0.995 * before:
        return None
    return factor, before, after


def _worst(grid: ModelGrid, blocks: tuple[Rational, Rational | Series, Rational],
           prewarp_hz: float | None, idx: np.ndarray, weight: np.ndarray) -> float:
    """The worst model's error on the motion of both loops for the blocks (the objective)."""
    Cfb, Cff, R = blocks
    out = 0.0
    spec = grid.spec
    for pts, G, T in ((grid.s, grid.g1, grid.tau_d),
                      (grid.sampled_points(prewarp_hz) if spec.rate_hz else grid.s,
                       grid.g1_sampled, grid.tau_d_sampled)):
        cfb, cff, r = Cfb(pts), Cff(pts), R(pts)
        k_tau = cff + cfb * (r - 1.0)
        e = (T - grid.g2 - G * k_tau * T) / (1.0 + G * cfb)
        out = max(out, float(np.max(np.linalg.norm(e[:, idx] * weight, axis=1))))
    return out
