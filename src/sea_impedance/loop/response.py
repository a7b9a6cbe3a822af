"""The judge's figures of a controller over a set of models on one frequency grid.

:class:`ModelGrid` holds what does not depend on the controller: the
frequencies of a specification (its hand tone, tracking band, passivity band
and gain band), the design models' ``G1`` and ``G2`` there, and the desired
torque. :meth:`ModelGrid.figures` closes the loop (:func:`.figures.close_loop`)
twice for a controller's responses:

* in continuous time, at ``s = j omega``;
* as the sampled-data loop runs at the specification's rate, exactly at the
  sample instants: the SEA sampled with a zero-order hold on the velocity
  command (``G1`` at ``z = exp(j omega T)``), the hand moving continuously
  (its torque ``G2(j omega)``, which a steady sinusoid gives at the samples),
  the Tustin controller (its response at the pre-warped point ``s_w``, which
  is the discrete controller's at ``z``), the desired-torque filter
  discretized the same way, and one sample of computation delay ``z^-1``.

It is the same loop :func:`~sea_impedance.loop.sampled.sampled_frequency_response`
evaluates by state space; the tests hold the two to 1e-9. The specification
design's objective and the baseline tuner's both read these figures, so that
a baseline is tuned on the problem every controller is judged on.

References
----------
Yu and Zou (2017), eq. (2)-(7). K. J. Astrom and B. Wittenmark,
*Computer-Controlled Systems*, 3rd ed., Sections 2.3 (zero-order-hold
sampling) and 8.2 (Tustin's approximation with pre-warping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..lti import freqresp
from ..lti.discretize import bilinear, default_prewarp_hz, fastest_pole, tustin_points, warped_period
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import G1, G2
from ..model.reference import desired_torque_filter
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from .figures import (
    LoopFigures,
    close_loop,
    passivity_margin_deg,
    rendered_impedance_of,
)
from .physical import controller_response
from .sampled import _sampled_sea, _sea_matrices

if TYPE_CHECKING:
    import control

__all__ = ["DESIGN_SAMPLES", "GridFigures", "ModelGrid"]

#: Random interior models added to the nominal and the vertices of the uncertainty box in
#: a design (passivity is not decided at the vertices alone); verification draws others.
DESIGN_SAMPLES = 8

#: A controller's ``(K_tau, K_e, feedback)`` at the grid's points (``feedback`` may be None).
Responses = tuple[np.ndarray, np.ndarray, "np.ndarray | None"]


@dataclass(frozen=True)
class GridFigures:
    """A controller's figures on a :class:`ModelGrid`, per model (first: the nominal).

    Where both loops are evaluated (a rate is given) each figure is the worse
    of the continuous loop's and the sampled-data loop's, but the peak
    sensitivity, which is the sampled loop's (the one that runs).

    Attributes
    ----------
    error_Nm : numpy.ndarray
        ``|e|`` at the hand tone times its amplitude, Nm, per model.
    peak_sensitivity : numpy.ndarray
        ``max |S|`` over the grid, per model.
    margin_deg : numpy.ndarray
        Passivity margin at each frequency of the passivity band, degrees,
        shape ``(models, band frequencies)``.
    velocity_rad_s : numpy.ndarray
        ``|omega_d|`` at the hand tone times its amplitude, rad/s, per model.
    gain : float
        The controller's largest gain above the gain band, (rad/s)/Nm.
    band_error_Nm : float
        The nominal model's largest ``|e|`` over the tracking band times the
        amplitude, Nm.
    motion_error_Nm : numpy.ndarray
        The RMS error on the specification's motion (its lines: ``sqrt(sum (a_k
        |e_k|)^2 / 2)``), Nm, per model; for the tone ``error_Nm / sqrt 2``.
    motion_velocity_rad_s : numpy.ndarray
        The motion's peak velocity command, bounded by ``sum a_k |omega_d,k|`` (the
        peak for any phases), rad/s, per model.
    motion_torque_Nm : float
        The RMS desired torque on the motion, nominal model, Nm.
    broadband : bool
        The specification asks for a broadband motion (``motion_band_hz``): the
        objective and the velocity constraint are the motion's, not the tone's.

    Examples
    --------
    A PI cascade on the paper's platform, judged on the default specification's
    grid (1 kHz with one sample of delay, the nominal model only):

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> grid = ModelGrid([p], target, si.Weights.for_actuator(p, target), si.ImpedanceSpec())
    >>> fig = grid.controller_figures(cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> round(float(fig.error_Nm[0]), 4), round(float(fig.peak_sensitivity[0]), 3)
    (0.0113, 1.279)
    >>> fig.margin_deg.shape, round(float(fig.margin_deg.min()), 2)   # not passive
    ((1, 224), -3.86)
    """

    error_Nm: np.ndarray
    peak_sensitivity: np.ndarray
    margin_deg: np.ndarray
    velocity_rad_s: np.ndarray
    gain: float
    band_error_Nm: float
    motion_error_Nm: np.ndarray
    motion_velocity_rad_s: np.ndarray
    motion_torque_Nm: float
    broadband: bool

    @property
    def objective_error_Nm(self) -> np.ndarray:
        """What a design minimizes, per model: the motion's RMS error when broadband, else
        the tone's peak error."""
        return self.motion_error_Nm if self.broadband else self.error_Nm

    @property
    def objective_velocity_rad_s(self) -> np.ndarray:
        """The velocity a design holds within the limits, per model: the motion's peak
        bound when broadband, else the tone's."""
        return self.motion_velocity_rad_s if self.broadband else self.velocity_rad_s


class ModelGrid:
    """The frequency grid of a specification and the models' responses on it.

    Parameters
    ----------
    models : sequence of SEAParameters
        The actuators, the nominal first.
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    weights : Weights
        ``W_phi`` shapes the desired torque, as in every loop of the package; the
        other weights are not used.
    spec : ImpedanceSpec
        The hand tone (frequency in Hz, amplitude in rad) or motion, the tracking,
        passivity and gain bands (Hz), the loop rate (Hz) and computation delay.

    Attributes
    ----------
    models : list of SEAParameters
        The actuators, the nominal first.
    f : numpy.ndarray
        Frequencies, Hz: 400 log-spaced from 0.03 Hz to 0.45 of the rate (2 kHz
        without one), the hand tone, the motion's lines and 59 points across the
        passivity band.
    s : numpy.ndarray
        ``2 pi j f``.
    i_hand : int
        Index of the hand tone in ``f``.
    band, track, high : numpy.ndarray of bool
        The passivity band, the tracking band and the frequencies above the
        gain band.
    g1, g2 : numpy.ndarray
        ``G1`` and ``G2`` at ``s``, shape ``(models, frequencies)``.
    g1_sampled : numpy.ndarray
        ``G1`` sampled with a zero-order hold, at ``z``, with the computation
        delay's ``z^-1`` (``g1`` without a rate).
    tau_d, tau_d_sampled : numpy.ndarray
        The desired torque per unit hand position, continuous and as the
        discrete filter computes it.
    velocity_limits : numpy.ndarray
        The actuators' velocity limits, rad/s, per model.

    See Also
    --------
    ModelGrid.for_design : the grid over a design's models.

    References
    ----------
    Yu and Zou (2017), Eq. (1)-(7).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> grid = ModelGrid([p], target, si.Weights.for_actuator(p, target), si.ImpedanceSpec())
    >>> grid.g1.shape, float(grid.f[grid.i_hand])
    ((1, 461), 2.0)
    """

    def __init__(self, models: Sequence[SEAParameters], target: ImpedanceTarget,
                 weights: Weights, spec: ImpedanceSpec) -> None:
        self.models, self.target, self.weights, self.spec = list(models), target, weights, spec
        rate = spec.rate_hz
        top = 0.45 * rate if rate else 2000.0
        self.lines = spec.motion_spectrum()
        line_f, self.line_amplitudes = self.lines.frequencies_hz, self.lines.amplitudes_rad
        lo, hi = spec.checked_passivity_band_hz
        # The band's edges are grid points: the judge (robust_analysis) reads the margin
        # from the lower edge up, and a margin asked for must hold there too.
        f = np.unique(np.concatenate([
            np.logspace(-1.5, math.log10(top), 400), [spec.frequency_hz], line_f,
            np.linspace(lo, hi, 60)]))
        self.f = f[f > 0]
        self.s = 2j * np.pi * self.f
        self.i_hand = int(np.argmin(np.abs(self.f - spec.frequency_hz)))
        self.i_lines = np.array([int(np.argmin(np.abs(self.f - x))) for x in line_f])
        self.band = (self.f >= lo) & (self.f <= hi)
        self.track = self.f <= spec.tracking_band_hz
        self.high = self.f >= spec.gain_band_hz
        self.g1 = np.array([G1(p)(self.s) for p in self.models])
        self.g2 = np.array([G2(p)(self.s) for p in self.models])
        ref = desired_torque_filter(target, weights.W_phi)
        self.tau_d = freqresp(ref, self.s)[:, 0, 0]
        # The SEA from the velocity command to tau_L per model, stacked: continuous, and
        # sampled with a zero-order hold (its Phi, Gamma).
        sea = [_sea_matrices(p) for p in self.models]
        self.sea_A = np.array([m[0] for m in sea])
        self.sea_B = np.array([m[1] for m in sea])
        self.sea_C = np.array([m[3] for m in sea])
        if rate:
            dt = 1.0 / rate
            z = np.exp(self.s * dt)
            held = [_sampled_sea(p, dt, 1.0)[:2] for p in self.models]
            self.sea_Phi = np.array([m[0] for m in held])
            self.sea_Gamma = np.array([m[1] for m in held])
            hold = np.array([freqresp((Phi, Gv, Ct, np.zeros((1, 1))), z)[:, 0, 0]
                             for (Phi, Gv), Ct in zip(held, self.sea_C, strict=True)])
            self.g1_sampled = hold / z if spec.computation_delay else hold
            # The filter is discretized by the plain bilinear map (loop/sampled.py).
            self.tau_d_sampled = freqresp(ref, tustin_points(self.f, rate))[:, 0, 0]
        else:
            self.g1_sampled, self.tau_d_sampled = self.g1, self.tau_d
        self.velocity_limits = np.array([p.velocity_limit for p in self.models])

    @classmethod
    def for_design(cls, params: SEAParameters, target: ImpedanceTarget, weights: Weights,
                   spec: ImpedanceSpec) -> ModelGrid:
        """The grid over a design's models, which the specification design and the tuner use.

        The models are the nominal actuator, the ``2^k`` vertices of the
        specification's uncertainty box and :data:`DESIGN_SAMPLES` random interior
        models (seeded by ``spec.seed``); without uncertainty, the nominal alone.

        Parameters
        ----------
        params : SEAParameters
            The nominal actuator.
        target : ImpedanceTarget
            The desired impedance.
        weights : Weights
            ``W_phi`` shapes the desired torque.
        spec : ImpedanceSpec
            The specification: its grid, rate, delay and uncertainty box.

        Returns
        -------
        ModelGrid
            The grid, the nominal model first.

        Examples
        --------
        >>> import sea_impedance as si
        >>> p = si.PAPER_PLATFORM
        >>> target = si.ImpedanceTarget.stiffness(0.6, p)
        >>> spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1))
        >>> grid = ModelGrid.for_design(p, target, si.Weights.for_actuator(p, target), spec)
        >>> len(grid.models)   # nominal, 2^5 vertices, 8 interior
        41
        """
        models = [params, *spec.uncertainty.vertices(params),
                  *spec.uncertainty.samples(params, DESIGN_SAMPLES, seed=spec.seed + 7919)]
        return cls(models, target, weights, spec)

    def sampled_points(self, prewarp_hz: float | None) -> np.ndarray:
        """Where a continuous controller responds as its Tustin discretization does on the grid.

        Parameters
        ----------
        prewarp_hz : float or None
            The Tustin pre-warp frequency, Hz; None for the plain bilinear map.

        Returns
        -------
        numpy.ndarray
            The points ``s`` (rad/s, complex, one per frequency of ``f``) where the
            continuous controller's response is the discrete one's at
            ``z = exp(2 pi j f T)``; ``s`` itself without a rate.
        """
        rate = self.spec.rate_hz
        return tustin_points(self.f, rate, prewarp_hz) if rate else self.s

    def loops(self, continuous: Responses, sampled: Responses) -> tuple[LoopFigures, ...]:
        """The loop closed for a controller's responses, sampled-data and continuous.

        Parameters
        ----------
        continuous : tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray or None)
            The controller's ``(K_tau, K_e, feedback)`` at ``s``, (rad/s)/(N·m),
            one entry per frequency; ``feedback`` is ``K_e - K_tau``, or None to
            subtract (see :func:`~sea_impedance.loop.close_loop`).
        sampled : tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray or None)
            The same at :meth:`sampled_points` (the discrete controller's response).

        Returns
        -------
        tuple of LoopFigures
            The sampled-data loop first (at the sample instants), then the
            continuous one when a rate is given; each per unit hand position,
            shape ``(models, frequencies)``.
        """
        out = [close_loop(self.g1_sampled, self.g2, sampled[0], sampled[1],
                          self.tau_d_sampled, feedback=sampled[2])]
        if self.spec.rate_hz:
            out.append(close_loop(self.g1, self.g2, continuous[0], continuous[1],
                                  self.tau_d, feedback=continuous[2]))
        return tuple(out)

    def figures(self, continuous: Responses, sampled: Responses,
                margin_needed: np.ndarray | float = 0.0) -> GridFigures:
        """The figures of :meth:`loops`, the worse loop's each.

        Parameters
        ----------
        continuous, sampled : tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray or None)
            The controller's ``(K_tau, K_e, feedback)`` at ``s`` and at
            :meth:`sampled_points`, as :meth:`loops` takes them.
        margin_needed : numpy.ndarray or float, optional
            Degrees (a scalar or one per passivity-band frequency) subtracted from
            the passivity margins before the worse loop is taken; default 0.

        Returns
        -------
        GridFigures
            Per model; the peak sensitivity is the sampled loop's.
        """
        A, i = self.spec.amplitude_rad, self.i_hand
        band, s_band = self.band, self.s[self.band]
        loops = self.loops(continuous, sampled)
        error = np.max([np.abs(lp.e[:, i]) for lp in loops], axis=0) * A
        velocity = np.max([np.abs(lp.omega_d[:, i]) for lp in loops], axis=0) * A
        margin = np.min([passivity_margin_deg(rendered_impedance_of(lp.tau_L[:, band], s_band))
                         - margin_needed for lp in loops], axis=0)
        band_error = max(float(np.max(np.abs(lp.e[0, self.track]))) for lp in loops) * A
        gain = float(np.max(np.abs(np.vstack([continuous[0], continuous[1]]))[:, self.high]))
        lines, il = self.lines, self.i_lines
        motion_error = np.max([lines.rms(lp.e[:, il]) for lp in loops], axis=0)
        motion_velocity = np.max([lines.peak(lp.omega_d[:, il]) for lp in loops], axis=0)
        torque = float(lines.rms(self.tau_d[il]))
        return GridFigures(error_Nm=error, peak_sensitivity=np.max(np.abs(loops[0].S), axis=1),
                           margin_deg=margin, velocity_rad_s=velocity, gain=gain,
                           band_error_Nm=band_error, motion_error_Nm=motion_error,
                           motion_velocity_rad_s=motion_velocity, motion_torque_Nm=torque,
                           broadband=self.spec.broadband)

    def prewarp_hz(self, K: control.StateSpace) -> float | None:
        """The Tustin pre-warp, Hz, :func:`~sea_impedance.lti.discretize.discretize` uses at the rate.

        Parameters
        ----------
        K : control.StateSpace
            A continuous controller ``[tau_L, e] -> omega_d``.

        Returns
        -------
        float or None
            Its fastest pole's frequency, Hz; None without a rate, for a static
            controller, or when the pole lies above a quarter of the rate.
        """
        rate = self.spec.rate_hz
        if not rate or not np.asarray(K.A).size:
            return None
        return default_prewarp_hz(fastest_pole(K) / (2.0 * math.pi), rate)

    def controller_responses(self, K: control.StateSpace) -> tuple[Responses, Responses]:
        """A continuous controller's responses on the grid, continuous and as discretized.

        Parameters
        ----------
        K : control.StateSpace
            A continuous controller ``[tau_L, e] -> omega_d``.

        Returns
        -------
        continuous, sampled : tuple of (numpy.ndarray, numpy.ndarray, None)
            ``(K_tau, K_e, None)``, (rad/s)/(N·m), one entry per frequency: at
            ``s``, and at :meth:`sampled_points` for the Tustin discretization
            :func:`~sea_impedance.lti.discretize.discretize` makes at the specification's rate
            (:meth:`prewarp_hz`); the continuous ones twice without a rate.
        """
        Kc = controller_response(K, self.s)
        Kw = controller_response(K, self.sampled_points(self.prewarp_hz(K))) \
            if self.spec.rate_hz else Kc
        return (Kc[:, 0], Kc[:, 1], None), (Kw[:, 0], Kw[:, 1], None)

    def controller_poles(self, K: control.StateSpace) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`poles` of a continuous controller, discretized as :meth:`controller_responses` says.

        Parameters
        ----------
        K : control.StateSpace
            A continuous controller ``[tau_L, e] -> omega_d``; its feedback part
            ``K_tau - K_e`` closes the loop.

        Returns
        -------
        real, radius : numpy.ndarray
            Per model: the largest real part of the continuous loop's poles
            (rad/s) and the largest magnitude of the sampled-data loop's.
        """
        A, B, C, D = (np.asarray(m, dtype=float) for m in (K.A, K.B, K.C, K.D))
        n = A.shape[0] if A.size else 0
        B, C, D = B.reshape(n, 2), C.reshape(1, n), D.reshape(1, 2)
        feedback = (A.reshape(n, n), B[:, :1] - B[:, 1:], C, D[:, :1] - D[:, 1:])
        return self.poles(feedback, self.prewarp_hz(K))

    def controller_figures(self, K: control.StateSpace, margin_needed: np.ndarray | float = 0.0
                           ) -> GridFigures:
        """:meth:`figures` of a continuous controller (:meth:`controller_responses`).

        Parameters
        ----------
        K : control.StateSpace
            A continuous controller ``[tau_L, e] -> omega_d``.
        margin_needed : numpy.ndarray or float, optional
            Degrees subtracted from the passivity margins (see :meth:`figures`);
            default 0.

        Returns
        -------
        GridFigures
            Per model.
        """
        return self.figures(*self.controller_responses(K), margin_needed)

    def poles(self, feedback: tuple[np.ndarray, ...], prewarp_hz: float | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """Per model, the loop's slowest decay: continuous and sampled.

        The loop's other poles are the desired-torque filter's and the
        controller's own, which do not move.

        Parameters
        ----------
        feedback : tuple of numpy.ndarray
            The controller's part that closes the loop, ``(A, B, C, D)`` from
            ``tau_L`` (N·m) to ``omega_d`` (rad/s) with the desired torque at 0
            (for ``omega_d = K_tau tau_L + K_e e``: ``K_tau - K_e``).
        prewarp_hz : float or None, optional
            The Tustin pre-warp of its discretization, Hz; default None (the
            plain bilinear map).

        Returns
        -------
        real, radius : numpy.ndarray
            Per model: the largest real part of the continuous loop's poles
            (rad/s) and the largest magnitude of the sampled-data loop's (the
            Tustin discretization, the zero-order-hold SEA and the computation
            delay; ``exp`` of the first, i.e. at one second, without a rate).
            The loop is stable when the first is negative and the second below 1.
        """
        Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in feedback)
        nk = Ak.shape[0] if Ak.size else 0
        Ak, Bk, Ck = Ak.reshape(nk, nk), Bk.reshape(nk, 1), Ck.reshape(1, nk)
        A, B, C = self.sea_A, self.sea_B, self.sea_C
        m = A.shape[0]
        M = np.zeros((m, 3 + nk, 3 + nk))
        M[:, :3, :3] = A + float(Dk[0, 0]) * (B @ C)
        M[:, :3, 3:] = B @ Ck
        M[:, 3:, :3] = Bk @ C
        M[:, 3:, 3:] = Ak
        real = np.max(np.linalg.eigvals(M).real, axis=1)
        rate = self.spec.rate_hz
        if not rate:
            return real, np.exp(real)
        dt = 1.0 / rate
        if nk:
            Ad, Bd, Cd, Dd = bilinear(Ak, Bk, Ck, Dk, warped_period(dt, prewarp_hz))
        else:
            Ad, Bd, Cd, Dd = Ak, Bk, Ck, Dk
        Phi, Gam = self.sea_Phi, self.sea_Gamma
        d = 1 if self.spec.computation_delay else 0
        N = 3 + nk + d
        F = np.zeros((m, N, N))
        Fx = Phi if d else Phi + float(Dd[0, 0]) * (Gam @ C)
        F[:, :3, :3] = Fx
        F[:, 3:3 + nk, :3] = Bd @ C
        F[:, 3:3 + nk, 3:3 + nk] = Ad
        if d:
            F[:, :3, N - 1:] = Gam
            F[:, N - 1:, :3] = float(Dd[0, 0]) * C
            F[:, N - 1:, 3:3 + nk] = Cd
        else:
            F[:, :3, 3:3 + nk] = Gam @ Cd
        radius = np.max(np.abs(np.linalg.eigvals(F)), axis=1)
        return real, radius
