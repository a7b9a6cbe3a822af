"""Design from a specification: a robust two-degree-of-freedom impedance controller.

The controller measures ``tau_L`` and ``e = tau_d - tau_L`` (so it knows the
desired torque ``tau_d = e + tau_L``) and commands the motor velocity

    omega_d = C_ff tau_d + C_fb (R tau_d - tau_L).

* ``C_ff`` inverts the nominal SEA (paper eq. 2-3): the velocity that makes
  ``tau_L = R tau_d`` when the hand moves as ``tau_d`` says,
  ``C_ff = F G1^-1 (1 + (s B(s) + G2) / P_d)`` with ``F`` a phase-compensated
  low-pass ``F = N(s/w_f) / (1 + s/w_f)^n`` whose numerator (degree ``n - 2``,
  so that ``C_ff`` stays proper) is the truncated binomial series of the
  denominator: ``F = 1 + O(s^(n-1))``, flat and nearly phase-free in the
  band. For the same gain above the band (``F ~ C(n, 2) (w_f / s)^2``) a
  higher order buys a much smaller in-band error: with ``n = 5`` the error
  at ``w = 0.2 w_f`` is ``5 (0.2)^4 = 0.8 %`` against ``3 (0.2)^2 = 12 %`` for
  ``n = 3``.
* ``R = F (1 + s B(s) / P_d)`` is the torque the loop tracks: the target plus
  a small band-pass damping ``B(s) = beta s w_f / ((s + w_b)(s + w_f))``, a
  positive-real term that keeps the rendered impedance passive against the
  phase lag of the sampling delay and of the parameter errors (Colgate and
  Hogan 1988).
* ``C_fb = k (1 + w_i/s) (1 + s/z)/(1 + s/p) / (1 + s/w_lp)^2`` closes the
  loop ``L = C_fb G1`` (stability depends on it alone): a PI with a lead at
  the crossover and a second-order roll-off.

Its seven numbers (and the order of ``F``, 3 or 5) are chosen by minimizing
the worst tracking error on the hand motion over the design models (the
nominal actuator, the vertices of the uncertainty box and a few random
interior models) subject to the specification's peak sensitivity,
band-passivity margin, controller-gain bound, velocity caps and band error,
each evaluated by the judge's grid (:class:`~sea_impedance.loop.ModelGrid`,
which the baseline tuner reads too) twice: in continuous time, and as the
sampled-data loop runs, exactly (the SEA sampled with a zero-order hold, the
Tustin controller, the discrete desired-torque filter and the computation
delay). SLSQP runs briefly from every start and order, and the two best
candidates are polished. With the feedback so fixed, the feedforward is then
corrected by one convex program (``C_ff`` times ``1 + sum c_j phi_j``, Laguerre
functions, :mod:`~sea_impedance.design.feedforward`): every figure of the judge
is affine or convex in it, so the worst error on the design models is
minimized under the same constraints, and the corrected design is verified
first (the uncorrected one if it fails). The passivity constraint carries a safety buffer
that grows as ``f^2`` to the top of the band, for the models the
verification draws and the design did not see. The controller is reduced to
a minimal realization (or to
``spec.max_order`` states, :mod:`~sea_impedance.lti.reduction`) and verified by
:func:`~sea_impedance.analysis.robust.robust_analysis` on models the design did not
use and in the sampled-data loop at the loop rate with its computation
delay; a failed check tightens the design margin it concerns and the design
is repeated.

References
----------
Yu and Zou (2017), eq. (1)-(3) (SEA), (5)-(7) (desired impedance), Section
4.1-4.2 (hand motion, interaction band). J. E. Colgate and N. Hogan, Int. J.
Control 48(1), 1988 (passivity). A. Karimi and C. Kammer, "A data-driven
approach to robust control of multivariable systems by convex optimization",
Automatica 85, 2017 (design on the models' frequency responses).
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Callable
from typing import Any

import control
import numpy as np
from scipy.optimize import minimize

from ..analysis.metrics import design_metrics
from ..analysis.motion_bound import motion_error_bound
from ..analysis.robust import RobustReport, robust_analysis
from ..errors import InfeasibleSpecificationError, InvalidParameterError
from ..loop import ModelGrid, controller_response
from ..lti.discretize import NYQUIST_MARGIN, default_prewarp_hz, fastest_pole
from ..lti.rational import Rational, Series, flat_lowpass, rational_of
from ..lti.reduction import ReducedController, reduce_controller
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import G1, G2
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from .feedforward import feedforward_correction
from .provenance import SpecDesignInfo
from .value import ImpedanceDesign, make_design

__all__ = ["design_for_spec", "SpecDesignInfo"]

_NAMES = ("crossover_hz", "pi_ratio", "lead_ratio", "rolloff_ratio", "feedforward_hz",
          "damping", "damping_corner_hz")
# Bounds of the seven numbers (log of the positive ones), and the starts.
_BOUNDS = ((math.log(2.0), math.log(60.0)), (math.log(0.7), math.log(50.0)),
           (0.0, math.log(80.0)), (math.log(1.5), math.log(40.0)),
           (math.log(2.0), math.log(300.0)), (0.0, 60.0), (math.log(0.01), math.log(50.0)))
_STARTS = ((20.0, 2.0, 1.5, 2.0, 12.0, 13.0, 3.3), (17.0, 1.5, 1.0, 1.5, 9.0, 20.0, 3.4),
           (24.0, 3.7, 1.0, 1.5, 15.0, 13.0, 3.35), (15.0, 6.0, 8.0, 6.0, 25.0, 5.0, 5.0),
           (10.0, 4.0, 6.0, 8.0, 15.0, 3.0, 3.0))
#: Orders of the feedforward low-pass F tried (see the module docstring): a higher order is
#: flatter in the band but needs a lower corner for the same gain above it.
FEEDFORWARD_ORDERS = (3, 5)
#: SLSQP iterations of the screening run from every start and order, and of the polish of
#: the best screened candidates.
_SCREEN_ITER, _POLISH_ITER, _POLISHED = 25, 300, 2
#: Bounds of the log worst error, and SLSQP's finite-difference step (an absolute sqrt(eps)).
_T_BOUNDS = (-30.0, 5.0)
_FD_STEP = float(np.sqrt(np.finfo(float).eps))


class _Problem:
    """The structure, the design models' responses on a grid, and the constraint values."""

    def __init__(self, params: SEAParameters, target: ImpedanceTarget, spec: ImpedanceSpec,
                 grid: ModelGrid):
        self.params, self.target, self.spec = params, target, spec
        self.order = FEEDFORWARD_ORDERS[-1]
        self.closest = np.zeros(0)     # the least infeasible numbers when optimize finds none
        # The blocks' two parts (C_fb; C_ff and R) and their responses on the grid, each kept
        # with its key (see blocks).
        self._parts: dict[str, tuple[object, Any]] = {}
        self._responses: dict[tuple[str, bool], tuple[object, tuple[np.ndarray, ...]]] = {}
        # The last stability margins (keyed by the feedback's numbers and pre-warp) and the
        # last constraint values (keyed by the order, the numbers and the margins): SLSQP asks
        # for the constraints at a point and then for their Jacobian there, and half of the
        # Jacobian's steps leave the feedback unchanged (see constraint_jacobian).
        self._stability: tuple[tuple[bytes, float | None], np.ndarray] | None = None
        self._constraints: tuple[tuple[object, ...], np.ndarray] | None = None
        # The convex correction of C_ff (feedforward.py) applied by the blocks, if any.
        self.correction: Rational | None = None
        # The judge's grid and responses (loop/response.py), which the tuner reads too.
        self.grid = grid
        self.s = grid.s
        hi = spec.passivity_band_hz[1]
        # The design's safety buffer on the passivity margin grows as f^2 up to the band's top:
        # at low frequency every model renders the target almost exactly (|S| ~ f^2), and a
        # flat buffer there would buy phase lead with damping the whole band pays for.
        self.buffer_shape = np.minimum(1.0, (grid.f[grid.band] / hi) ** 2)
        self.G1n, self.G2n = rational_of(G1(params)), rational_of(G2(params))
        self.Pd = Rational(self._pd_coefficients(target), [1.0])
        w0 = 2 * math.pi * spec.frequency_hz
        self.damping_unit = abs(np.polyval(self.Pd.num, 1j * w0)) / w0 * 1e-2
        self.velocity_cap = spec.velocity_cap(params)
        # Discretizable at the loop rate: poles below rate / (2 NYQUIST_MARGIN) (discretize.py).
        # The loop-rate rule's fastest controller pole (rate / (2 NYQUIST_MARGIN)), Hz; the
        # design keeps its structure's poles below margins["pole"] of it.
        self.rate_pole_hz = spec.rate_hz / (2 * NYQUIST_MARGIN) if spec.rate_hz else 1e4
        self.velocity_limits = grid.velocity_limits

    @staticmethod
    def _pd_coefficients(target: ImpedanceTarget) -> list[float]:
        """P_d = M_d s^2 + B_d s + K_d, with a leak below 0.005 Hz when K_d = 0 (so that
        the hand motion is recoverable from tau_d) and a little damping for an undamped
        mass-spring target (whose 1/P_d has imaginary poles)."""
        M, B, K = target.M_d, target.B_d, target.K_d
        w_leak = 2 * math.pi * 0.005
        if K == 0.0:
            K = B * w_leak + M * w_leak**2
        if B == 0.0 and M > 0.0:
            B = 2 * 0.05 * math.sqrt(M * K)
        return [M, B, K] if M else ([B, K] if B else [K])

    def blocks(self, x: np.ndarray) -> tuple[Rational, Rational | Series, Rational]:
        """C_fb, C_ff, R for the numbers x (logs of the positive ones).

        ``C_fb`` is made of the first four numbers alone, ``C_ff`` and ``R`` of the
        last three (and the order and the correction), and each part's last value is
        kept: one evaluation of :meth:`constraints` asks for the same ``x`` twice
        (:meth:`responses` and :meth:`stability`), and each step of the Jacobian
        moves one part only (see :meth:`constraint_jacobian`)."""
        return (self._part("fb", x)[1], *self._part("ff", x)[1])

    def _part(self, part: str, x: np.ndarray) -> tuple[object, Any]:
        """``(key, value)`` of one part of the blocks at ``x``, kept while its key holds."""
        x = np.asarray(x, dtype=float)
        # the correction itself, not its id: the key keeps it alive, so that a new one
        # never matches an old one's cached blocks
        key = (x[:4].tobytes() if part == "fb"
               else (self.order, x[4:].tobytes(), self.correction))
        kept = self._parts.get(part)
        if kept is None or kept[0] != key:
            kept = (key, self._feedback(x) if part == "fb" else self._feedforward(x))
            self._parts[part] = kept
        return kept

    def _response(self, part: str, x: np.ndarray, where: object,
                  points: Callable[[], np.ndarray]) -> tuple[np.ndarray, ...]:
        """One part's blocks evaluated at the grid's points (``where`` names them), kept
        while the part and the points are unchanged."""
        key, value = self._part(part, x)
        slot = (part, where is None)
        kept = self._responses.get(slot)
        if kept is None or kept[0] != (key, where):
            s = points()
            kept = ((key, where), (value(s),) if part == "fb"
                    else tuple(blk(s) for blk in value))
            self._responses[slot] = kept
        return kept[1]

    def _build_blocks(self, x: np.ndarray) -> tuple[Rational, Rational | Series, Rational]:
        return (self._feedback(x), *self._feedforward(x))

    def _feedback(self, x: np.ndarray) -> Rational:
        """C_fb of the first four numbers."""
        fc, ai, r, b, _ = np.exp(x[:5])     # as the feedforward's (the same rounding)
        wc = 2 * math.pi * fc
        wi, z, p, wlp = wc / ai, wc / math.sqrt(r), wc * math.sqrt(r), b * wc
        shape = (Rational([1.0, wi], [1.0, 0.0]) * Rational([1.0 / z, 1.0], [1.0 / p, 1.0])
                 * Rational([1.0], np.convolve([1.0 / wlp, 1.0], [1.0 / wlp, 1.0])))
        gain = 1.0 / abs(shape(np.array([1j * wc]))[0] * self.G1n(np.array([1j * wc]))[0])
        return Rational(gain * shape.num, shape.den)

    def _feedforward(self, x: np.ndarray) -> tuple[Rational | Series, Rational]:
        """C_ff and R of the last three numbers (the order and the correction)."""
        fff = np.exp(x[:5])[4]
        beta, wb = x[5] * self.damping_unit, 2 * math.pi * math.exp(x[6])
        wf = 2 * math.pi * fff
        F = flat_lowpass(wf, self.order)
        sB = Rational([beta * wf, 0.0, 0.0], np.convolve([1.0, wb], [1.0, wf]))
        inv_pd = Rational([1.0], self.Pd.num)
        one = Rational([1.0], [1.0])
        R = F * (one + sB * inv_pd)
        inv_g1 = Rational(self.G1n.den, self.G1n.num)
        Cff = inv_g1 * F * (one + (sB + self.G2n) * inv_pd)
        if self.correction is not None:
            return Series(Cff, self.correction), R
        return Cff, R

    def corrected(self, x: np.ndarray, margins: dict[str, float]
                  ) -> tuple[Rational, float, float] | None:
        """The convex correction of ``C_ff`` at the numbers ``x`` and the design's margins
        (:func:`~sea_impedance.design.feedforward.feedforward_correction`), or None."""
        rate = self.spec.rate_hz
        band_limit = self.spec.max_band_error_Nm
        caps = margins["velocity"] * self.velocity_limits
        caps[0] = min(caps[0], margins["velocity"] * self.velocity_cap)
        return feedforward_correction(
            self.grid, self._build_blocks(x),
            default_prewarp_hz(self.fastest_pole_hz(x), rate) if rate else None,
            need_deg=self.spec.passivity_margin_deg
            + margins["passivity_buffer_deg"] * self.buffer_shape,
            gain=margins["gain"], velocity_caps=caps,
            band_error_Nm=None if band_limit is None else margins["band_error"] * band_limit)

    def responses(self, x: np.ndarray, buffer_deg: float = 0.0) -> tuple[np.ndarray, float, float]:
        """Per model (error, peak ``|S|``, passivity margin less the spec's margin and the design
        buffer, velocity); the controller's gain above the control band; the nominal worst
        error over the tracking band: the judge's figures (:class:`~sea_impedance.loop.ModelGrid`),
        continuous and in the sampled-data loop."""
        grid = self.grid
        rate = self.spec.rate_hz
        prewarp = default_prewarp_hz(self.fastest_pole_hz(x), rate) if rate else None
        loops = []
        for where, points in ((None, lambda: grid.s),
                              (("z", prewarp), lambda: grid.sampled_points(prewarp))):
            (Cfb,) = self._response("fb", x, where, points)
            Cff, R = self._response("ff", x, where, points)
            loops.append((Cff + Cfb * (R - 1.0), Cff + Cfb * R, Cfb))
        need = self.spec.passivity_margin_deg + buffer_deg * self.buffer_shape
        fig = grid.figures(loops[0], loops[1], need)
        rows = np.column_stack([fig.objective_error_Nm, fig.peak_sensitivity,
                                np.min(fig.margin_deg, axis=1), fig.objective_velocity_rad_s])
        return rows, fig.gain, fig.band_error_Nm

    def fastest_pole_hz(self, x: np.ndarray) -> float:
        """The fastest pole of the controller structure, Hz."""
        fc, _ai, r, b, fff = np.exp(x[:5])
        return float(max(fc * math.sqrt(r), b * fc, fff, math.exp(x[6])))

    def stability(self, x: np.ndarray) -> np.ndarray:
        """Per model, the slowest decay of the loop ``C_fb G1`` relative to the crossover:
        ``-max Re(pole) / w_c`` of the continuous loop, or of the sampled-data loop (its
        poles ``z`` as ``log(z) / T``) when that is smaller; positive when both are stable
        (:meth:`~sea_impedance.loop.ModelGrid.poles`)."""
        rate = self.spec.rate_hz
        prewarp = default_prewarp_hz(self.fastest_pole_hz(x), rate) if rate else None
        # C_fb is made of the first four numbers alone; its discretization reads the pre-warp.
        key = (np.asarray(x[:4], dtype=float).tobytes(), prewarp)
        if self._stability is not None and self._stability[0] == key:
            return self._stability[1]
        Cfb = self.blocks(x)[0]
        wc = 2 * math.pi * math.exp(x[0])
        Ac, Bc, Cc, Dc = Cfb.statespace(wc)
        real, radius = self.grid.poles((Ac, -Bc, Cc, -Dc), prewarp)
        margin = -real / wc
        if rate:
            margin = np.minimum(margin, -np.log(radius) * rate / wc)
        self._stability = (key, np.asarray(margin))
        return self._stability[1]

    def constraints(self, y: np.ndarray, margins: dict[str, float]) -> np.ndarray:
        """Every design constraint at ``y = (numbers, log worst error)``, non-negative when met."""
        key = (self.order, np.asarray(y, dtype=float).tobytes(), tuple(sorted(margins.items())))
        if self._constraints is not None and self._constraints[0] == key:
            return self._constraints[1]
        values = self._constraint_values(y, margins)
        self._constraints = (key, values)
        return values

    def constraint_jacobian(self, y: np.ndarray, margins: dict[str, float]) -> np.ndarray:
        """The Jacobian of :meth:`constraints` by forward differences.

        The steps are SLSQP's own (an absolute ``sqrt(eps)``, backwards at an upper
        bound), but the value at ``y`` is the one SLSQP has just asked for, the
        column of the log worst error ``t`` is exact (the constraints are affine in
        it), and a step in a number of ``C_ff`` or ``R`` reuses the loop's
        stability margins (:meth:`stability`), which only ``C_fb`` moves.
        """
        y = np.asarray(y, dtype=float)
        c0 = self.constraints(y, margins)
        J = np.zeros((c0.size, y.size))
        upper = np.array([hi for _, hi in (*_BOUNDS, _T_BOUNDS)])
        for i in range(y.size - 1):
            h = _FD_STEP if y[i] + _FD_STEP <= upper[i] else -_FD_STEP
            y1 = y.copy()
            y1[i] += h
            J[:, i] = (self.constraints(y1, margins) - c0) / (y1[i] - y[i])
        n_stab = len(self.grid.models)
        n_err = n_stab + 1
        J[n_err:n_err + n_stab, -1] = 1.0      # t - log(error) per model
        return J

    def _constraint_values(self, y: np.ndarray, margins: dict[str, float]) -> np.ndarray:
        x, t = y[:-1], y[-1]
        rows, gain, band_error = self.responses(x, margins["passivity_buffer_deg"])
        band_limit = self.spec.max_band_error_Nm
        return np.concatenate([
            self.stability(x) - 1e-3,
            [math.log(margins["pole"] * self.rate_pole_hz / self.fastest_pole_hz(x))],
            t - np.log(rows[:, 0]),
            5.0 * (margins["sensitivity"] - rows[:, 1]),
            rows[:, 2],
            [math.log(margins["gain"] / gain)],
            [1.0 - rows[0, 3] / (margins["velocity"] * self.velocity_cap)],
            1.0 - rows[:, 3] / (margins["velocity"] * self.velocity_limits),
            [] if band_limit is None else
            [1.0 - band_error / (margins["band_error"] * band_limit)],
        ])

    def _slsqp(self, y0: np.ndarray, margins: dict[str, float], maxiter: int) -> np.ndarray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(lambda y: y[-1], y0, method="SLSQP",
                           constraints=[{"type": "ineq",
                                         "fun": lambda y: self.constraints(y, margins),
                                         "jac": lambda y: self.constraint_jacobian(y, margins)}],
                           bounds=[*_BOUNDS, _T_BOUNDS],
                           options={"maxiter": maxiter, "ftol": 1e-7})
        return np.asarray(res.x)

    def _merit(self, y: np.ndarray, margins: dict[str, float]) -> float:
        """The objective plus a penalty on the worst constraint violation."""
        if not np.all(np.isfinite(y)):
            return math.inf
        return float(y[-1] + 100.0 * max(0.0, -np.min(self.constraints(y, margins))))

    def optimize(self, margins: dict[str, float]) -> tuple[np.ndarray, float] | None:
        """The best feasible numbers (and log worst error) over the starts and orders, or None;
        ``self.order`` is left at the winner's feedforward order."""
        self.correction = None     # the numbers are chosen for the structure as it is
        screened = []
        for order in FEEDFORWARD_ORDERS:
            self.order = order
            for start in _STARTS:
                x0 = np.array([math.log(v) for v in start[:5]] + [start[5], math.log(start[6])])
                rows, _, _ = self.responses(x0)
                y0 = np.concatenate([x0, [math.log(float(rows[:, 0].max()))]])
                y = self._slsqp(y0, margins, _SCREEN_ITER)
                screened.append((self._merit(y, margins), order, y))
        screened.sort(key=lambda c: c[0])
        best: tuple[np.ndarray, float, int] | None = None
        # The passivity buffer is a margin for the models the design does not see; when no
        # numbers hold it, numbers that meet every constraint without it go to the
        # verification, which judges them on those models.
        bare = {**margins, "passivity_buffer_deg": 0.0}
        fallback: tuple[np.ndarray, float, int] | None = None
        for _, order, y0 in screened[:_POLISHED]:
            self.order = order
            y = self._slsqp(y0, margins, _POLISH_ITER)
            if not np.all(np.isfinite(y)):
                continue
            if (np.min(self.constraints(y, margins)) >= -1e-6
                    and (best is None or y[-1] < best[1])):
                best = (y[:-1], float(y[-1]), order)
            elif (np.min(self.constraints(y, bare)) >= -1e-6
                    and (fallback is None or y[-1] < fallback[1])):
                fallback = (y[:-1], float(y[-1]), order)
        best = best if best is not None else fallback
        if best is None:
            self.order = screened[0][1]
            self.closest = screened[0][2]
            return None
        self.order = best[2]
        return best[0], best[1]

    def binding(self, y: np.ndarray, margins: dict[str, float]) -> tuple[str, float, float]:
        """The most violated design constraint at ``y`` (the smallest of
        :meth:`constraints`' groups, as the optimizer sees them): (what, value, bound)."""
        x = y[:-1]
        rows, gain, band_error = self.responses(x, margins["passivity_buffer_deg"])
        spec = self.spec
        stable = float(np.min(self.stability(x)))
        v0, ratio = float(rows[0, 3]), float(np.max(rows[:, 3] / self.velocity_limits))
        checks = [
            ("closed-loop stability on a design model (a stability margin)", stable, 1e-3,
             stable - 1e-3),
            ("fastest controller pole (Hz)", self.fastest_pole_hz(x),
             margins["pole"] * self.rate_pole_hz,
             math.log(margins["pole"] * self.rate_pole_hz / self.fastest_pole_hz(x))),
            ("peak sensitivity |S| on a design model", float(rows[:, 1].max()),
             spec.max_sensitivity, 5.0 * (margins["sensitivity"] - float(rows[:, 1].max()))),
            ("passivity margin over the passivity band on a design model (deg)",
             float(rows[:, 2].min()) + spec.passivity_margin_deg, spec.passivity_margin_deg,
             float(rows[:, 2].min())),
            ("controller gain above the gain band ((rad/s)/Nm)", gain,
             spec.max_controller_gain, math.log(margins["gain"] / gain)),
            ("nominal velocity command (rad/s)", v0, self.velocity_cap,
             1.0 - v0 / (margins["velocity"] * self.velocity_cap)),
            ("velocity command on a design model, as a fraction of its velocity limit", ratio,
             1.0, 1.0 - ratio / margins["velocity"]),
        ]
        if spec.max_band_error_Nm is not None:
            checks.append(("nominal band error (Nm)", band_error, spec.max_band_error_Nm,
                           1.0 - band_error / (margins["band_error"] * spec.max_band_error_Nm)))
        what, value, bound, _ = min(checks, key=lambda c: c[3])
        return what, value, bound

    def controller(self, x: np.ndarray) -> control.StateSpace:
        """The controller ``[tau_L, e] -> omega_d`` realized from the three blocks."""
        Cfb, Cff, R = self.blocks(x)
        scale = 2 * math.pi * math.exp(x[0])
        Af, Bf, Cf, Df = Cff.statespace(scale)
        Ar, Br, Cr, Dr = R.statespace(scale)
        Ab, Bb, Cb, Db = Cfb.statespace(scale)
        nf, nr, nb = Af.shape[0], Ar.shape[0], Ab.shape[0]
        n = nf + nr + nb
        # inputs y = [tau_L, e]; tau_d = tau_L + e; u_fb = R tau_d - tau_L
        td = np.array([[1.0, 1.0]])
        A = np.zeros((n, n))
        B = np.zeros((n, 2))
        A[:nf, :nf] = Af
        B[:nf] = Bf @ td
        A[nf:nf + nr, nf:nf + nr] = Ar
        B[nf:nf + nr] = Br @ td
        ufb_x = np.hstack([np.zeros((1, nf)), Cr, np.zeros((1, nb))])
        ufb_y = Dr @ td - np.array([[1.0, 0.0]])
        A[nf + nr:, nf + nr:] = Ab
        A[nf + nr:] += Bb @ ufb_x
        B[nf + nr:] = Bb @ ufb_y
        C = np.hstack([Cf, np.zeros((1, nr)), Cb]) + Db @ ufb_x
        D = Df @ td + Db @ ufb_y
        K = control.ss(A, B, C, D, inputs=["tau_L", "e"], outputs=["omega_d"], name="K")
        # The realization must give the rational blocks' response (a check of the algebra).
        w = self.s[:: max(1, self.s.size // 40)]
        Kt, Ke = (Cff(w) + Cfb(w) * (R(w) - 1.0)), (Cff(w) + Cfb(w) * R(w))
        got = np.array([np.asarray(K(x_)).reshape(2) for x_ in w])
        want = np.column_stack([Kt, Ke])
        if not np.allclose(got, want, rtol=1e-6, atol=1e-9 * np.abs(want).max()):
            raise InvalidParameterError("internal: the controller realization does not match "
                                        "its transfer functions; report this design.")
        return K


def _failures(report: RobustReport, spec: ImpedanceSpec, params: SEAParameters,
              gain: float, band_error: float) -> list[tuple[str, str, float, float]]:
    """The specification's checks that fail: (design margin to tighten, what, value, bound)."""
    out: list[tuple[str, str, float, float]] = []
    if not report.all_stable:
        out.append(("sensitivity", "stability on every model", 0.0, 1.0))
    margin, _ = report.worst("passivity_margin_deg")
    if margin < spec.passivity_margin_deg - 1e-6:
        out.append(("passivity_buffer_deg", "passivity margin on every model (deg)", margin,
                    spec.passivity_margin_deg))
    sens, _ = report.worst("peak_sensitivity")
    if sens > spec.max_sensitivity:
        out.append(("sensitivity", "peak sensitivity |S| on every model", sens,
                    spec.max_sensitivity))
    # the velocity the motion asks: the tone's peak, or the broadband motion's peak bound
    velocity = "motion_velocity_rad_s" if spec.broadband \
        else "peak_velocity_rad_s"
    vel = report.nominal.worst(velocity)
    if vel > spec.velocity_cap(params) * (1 + 1e-6):
        out.append(("velocity", "nominal peak velocity (rad/s)", vel, spec.velocity_cap(params)))
    worst_vel = max(m.worst(velocity) / m.params.velocity_limit for m in report.models)
    if worst_vel > 1 + 1e-6:
        out.append(("velocity", "peak velocity / limit on every model", worst_vel, 1.0))
    if gain > spec.max_controller_gain * (1 + 1e-6):
        out.append(("gain", f"controller gain above {spec.gain_band_hz:g} Hz ((rad/s)/Nm)",
                    gain, spec.max_controller_gain))
    if spec.max_band_error_Nm is not None and band_error > spec.max_band_error_Nm:
        out.append(("band_error", f"nominal worst error over 0-{spec.tracking_band_hz:g} Hz "
                    "(Nm)", band_error, spec.max_band_error_Nm))
    return out


#: How a failed verification tightens the design margin it names.
_TIGHTEN = {"sensitivity": lambda v: v * 0.95, "passivity_buffer_deg": lambda v: v + 0.25,
            "velocity": lambda v: v * 0.99, "gain": lambda v: v * 0.9,
            "band_error": lambda v: v * 0.97}


def _order_note(r: ReducedController) -> str:
    n = r.controller.nstates
    if n == r.minimal_order:
        return f"controller order {n} (minimal realization of {r.original_order} states)"
    return (f"controller order {n}: balanced truncation of its {r.minimal_order}-state minimal "
            f"realization (H-infinity change <= {r.error_bound:.3g}), verified as reduced")


def _controller_gain(K: control.StateSpace, spec: ImpedanceSpec) -> float:
    """Largest gain of K (either input) from gain_band_hz up to the Nyquist frequency (or 10x)."""
    top = spec.rate_hz / 2 if spec.rate_hz else 10 * spec.gain_band_hz
    f = np.logspace(math.log10(spec.gain_band_hz), math.log10(top), 400)
    return float(np.max(np.abs(controller_response(K, 2j * np.pi * f))))


def design_for_spec(params: SEAParameters, target: ImpedanceTarget,
                    spec: ImpedanceSpec | None = None, *, weights: Weights | None = None,
                    attempts: int = 4,
                    progress: Callable[[str], None] | None = None) -> ImpedanceDesign:
    """The controller that minimizes the tracking error subject to a specification.

    Parameters
    ----------
    params : SEAParameters
        The nominal actuator.
    target : ImpedanceTarget
        The desired impedance P_d = M_d s^2 + B_d s + K_d.
    spec : ImpedanceSpec, optional
        Default :class:`ImpedanceSpec` (the paper's hand motion, passive
        0.1-5 Hz, ``|S|`` <= 2, gain <= 1e4 (rad/s)/Nm above 20 Hz, 1 kHz with one
        sample of delay, the nominal actuator only).
    weights : Weights, optional
        ``W_phi`` shapes the desired torque (as in every design); the others
        only report the paper's norms of the result. Default
        :meth:`Weights.for_actuator` for this actuator and target.
    attempts : int
        Design rounds: each failed verification tightens the design margins.
    progress : callable, optional
        Called with a line of text at each stage.

    Returns
    -------
    ImpedanceDesign
        Verified on the nominal actuator, the vertices and
        ``spec.verification_samples`` random models (not used by the design),
        in continuous time and in the sampled-data loop; its ``metrics`` carry
        the robust figures (:attr:`DesignMetrics.robust`).

    Raises
    ------
    InvalidParameterError
        If ``params``, ``target`` or ``spec`` is of the wrong type, or the target
        is zero (transparency: use :func:`~sea_impedance.design_impedance_controller`).
    InfeasibleSpecificationError
        When no design of the structure passes the checks: the message names
        the binding constraint and the best value reached.

    References
    ----------
    Yu and Zou (2017), Eq. (1)-(3) and (6), Section 4.1-4.2; Colgate and Hogan
    (1988); Karimi and Kammer (2017).

    Examples
    --------
    The default specification on the paper's platform (about 20 s of CPU; a
    ``spec`` with ``uncertainty=si.ParameterUncertainty.uniform(0.1)`` designs
    on the vertices of a 10 % box too):

    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> d = si.design_for_spec(p, si.ImpedanceTarget.stiffness(0.3, p))
    >>> d.kind, d.metrics.robust["all_passive"], d.spec_info.attempts
    ('spec', True, 1)
    """
    t0 = time.perf_counter()
    say = progress or (lambda _m: None)
    spec = spec if spec is not None else ImpedanceSpec.for_actuator(params)
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    if not isinstance(spec, ImpedanceSpec):
        raise InvalidParameterError(f"spec must be an ImpedanceSpec, got {type(spec).__name__}.")
    if target.K_d == target.B_d == target.M_d == 0.0:
        raise InvalidParameterError(
            "the target is zero (transparency); design_for_spec needs a stiffness, damping or "
            "inertia to render. Use design_impedance_controller for a transparent SEA.")
    weights = weights if weights is not None else Weights.for_actuator(params, target)
    problem = _Problem(params, target, spec, ModelGrid.for_design(params, target, weights, spec))
    models = problem.grid.models
    margins = {"sensitivity": spec.max_sensitivity * 0.97,
               "passivity_buffer_deg": 0.1, "velocity": 0.995, "band_error": 0.97,
               "gain": spec.max_controller_gain * 0.97, "pole": 0.98}
    last: list[tuple[str, str, float, float]] = []
    reduced: ReducedController | None = None
    where = ""
    for attempt in range(1, attempts + 1):
        say(f"design round {attempt}: choosing the structure's numbers on {len(models)} models")
        found = problem.optimize(margins)
        if found is None:
            what, value, bound = problem.binding(problem.closest, margins)
            last = [("", what, value, bound)]
            where = (f" No numbers of the design's structure meet every constraint on the "
                     f"{len(models)} design models (round {attempt}); this one is the furthest "
                     "from its bound.")
            break
        x, _ = found
        problem.correction = None
        correction = problem.corrected(x, margins)
        corrections: list[tuple[Rational | None, str]] = [(None, "")]
        if correction is not None:
            found_factor, before, after = correction
            say(f"  the feedforward corrected at fixed feedback: worst error on the design "
                f"models {before:.4g} -> {after:.4g}")
            corrections.insert(0, (found_factor, f"the feedforward corrected at fixed feedback by a "
                                           f"convex program: worst error on the design models "
                                           f"{before:.4g} -> {after:.4g}"))
        rate_failed = False
        for factor, correction_note in corrections:
            # the corrected feedforward first; the design as optimized if it fails a check
            problem.correction = factor
            try:
                realized = problem.controller(x)
            except InvalidParameterError:
                if factor is None:
                    raise
                say("  the corrected feedforward has no accurate realization: kept as optimized")
                continue
            reduced = reduce_controller(realized, spec.max_order)
            K = reduced.controller
            fastest = fastest_pole(K) / (2 * math.pi)
            if spec.rate_hz and fastest > problem.rate_pole_hz:
                # The realized controller (its blocks' product, reduced) has a pole faster than
                # its structure's (repeated poles at the limit split apart): the loop-rate rule
                # is a constraint of the design, so the next round keeps the structure further
                # below it.
                last = [("pole", f"fastest pole of the realized controller at {spec.rate_hz:g} "
                         f"Hz (Hz; the rule rate >= 2 x {NYQUIST_MARGIN:g} x pole)", fastest,
                         problem.rate_pole_hz)]
                rate_failed = True
                continue
            rate_failed = False
            design = make_design(params, target, weights, K, kind="spec", solver_name="SLSQP",
                                 solver_status="converged",
                                 notes=("designed from a specification (design_for_spec): "
                                        "feedforward inversion with a loop-shaped feedback",
                                        _order_note(reduced))
                                 + ((correction_note,) if correction_note else ()))
            design = dataclasses.replace(design, metrics=design_metrics(
                design, amplitude_rad=spec.amplitude_rad, frequency_hz=spec.frequency_hz,
                band_hz=spec.tracking_band_hz, passivity_band_hz=spec.passivity_band_hz))
            say(f"design round {attempt}: verifying on independent models")
            report = robust_analysis(design, spec=spec, seed=spec.seed + 1000 + attempt)
            gain = _controller_gain(K, spec)
            last = _failures(report, spec, params, gain, design.metrics.worst_band_error_Nm)
            if not last:
                numbers = dict(zip(_NAMES, [*np.exp(x[:5]), x[5], math.exp(x[6])],
                                   strict=True))
                numbers["feedforward_order"] = float(problem.order)
                say(f"design round {attempt}: the best feedforward for its feedback (a bound)")
                info = SpecDesignInfo(parameters=numbers,
                                      design_models=len(models), attempts=attempt,
                                      robust=report, time_s=time.perf_counter() - t0,
                                      feedforward_bound=motion_error_bound(K, problem.grid))
                return _with_robust(design, report, info, spec)
            if factor is not None:
                say("  the corrected feedforward failed: " + "; ".join(
                    f"{w} {v:.4g} (bound {b:.4g})" for _, w, v, b in last))
        if rate_failed:
            say(f"  the realized controller's fastest pole {fastest:.4g} Hz is above the "
                f"loop-rate rule's {problem.rate_pole_hz:.4g} Hz: the structure's poles go "
                "lower")
            margins["pole"] *= min(0.9, 0.97 * problem.rate_pole_hz / fastest)
            continue
        say("  failed: " + "; ".join(f"{w} {v:.4g} (bound {b:.4g})" for _, w, v, b in last))
        for key in {key for key, *_ in last}:
            margins[key] = _TIGHTEN[key](margins[key])
    _, what, value, bound = last[0]
    truncated = (f" The controller was truncated to max_order={spec.max_order} states (its "
                 f"minimal order is {reduced.minimal_order}): a higher order may pass."
                 if spec.max_order is not None and reduced is not None
                 and reduced.minimal_order > spec.max_order else "")
    raise InfeasibleSpecificationError(
        f"no controller of the specification design meets every check after {attempt} "
        f"round(s); the binding constraint is the {what}: best reached {value:.4g}, asked "
        f"{bound:.4g}.{where} Relax that part of the ImpedanceSpec (or the uncertainty)."
        f"{truncated}",
        quantity=what, best_achievable=None if math.isnan(value) else value)


def _with_robust(design: ImpedanceDesign, report: RobustReport, info: SpecDesignInfo,
                 spec: ImpedanceSpec) -> ImpedanceDesign:
    metrics = dataclasses.replace(design.metrics, robust=report.to_dict())
    p = info.parameters
    note = (f"specification design: crossover {p['crossover_hz']:.3g} Hz, feedforward "
            f"{p['feedforward_hz']:.3g} Hz, verified on {len(report.models)} models "
            f"({info.design_models} used in the design) in {info.time_s:.1f} s")
    bound = info.feedforward_bound
    if bound is not None:
        note += (f"; on its design models, its worst RMS error on the motion is "
                 f"{bound.ratio:.3g} x the best any feedforward reaches with its feedback "
                 f"({bound.bound_Nm:.4g} Nm)")
    provenance = dataclasses.replace(design.provenance, spec_info=info, time_s=info.time_s)
    return dataclasses.replace(design, metrics=metrics, notes=design.notes + (note,),
                               spec=spec, provenance=provenance)
