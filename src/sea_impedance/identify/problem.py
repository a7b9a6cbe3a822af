"""The least-squares problems of :func:`~sea_impedance.identify.identify`.

:class:`Problem` is the output-error fit of the linear model, with the Coulomb
friction superposed on linear responses and the channel offsets solved in
closed form; :class:`FrictionProblem` the final fit, with the friction in the
loop (:func:`.model.simulate_friction`). Both search the logarithms of the
unknowns (``b_f`` on a linear scale) and give the Newey-West covariance of
their estimates.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from .model import DYNAMIC, Inputs, friction_response, friction_shape, motor_velocity, simulate_friction
from .rig_log import RigLog

__all__ = ["FRICTION_EVALUATIONS", "FRICTION_ITERATIONS", "OMEGA_C_RANGE", "FrictionProblem",
           "Problem"]

#: The smoothing velocity of the friction is searched within exp(range) of a data scale
#: (the 1 % quantile of the linear model's ``|omega_A|``); evaluations of the final fit, per
#: parameter.
OMEGA_C_RANGE = (-6.0, 4.0)
FRICTION_EVALUATIONS = 12
#: Passes of the friction direction through the motor's response to the friction.
FRICTION_ITERATIONS = 3


class Problem:
    """Weighted output-error residuals over ``x``: the logarithms of the unknowns.

    ``x[i]`` is ``log(value / ref)`` for each unknown but ``b_f``, whose
    ``x[i]`` is ``value / ref["b_f"]`` (it may be 0). Each channel's residual
    is weighted by the inverse of its standard deviation (of the data at
    first, of the residual after :meth:`reweight`), so the cost is
    dimensionless.

    Parameters
    ----------
    log : RigLog
        The part of the log to fit.
    known : dict of str to float
        The known fields (units of ``SEAParameters``); its dynamic ones are
        held fixed.
    unknown : list of str
        The dynamic fields to estimate, in the order of ``x``.
    channels : tuple of str
        The logged outputs fitted: ``"tau_L"`` first, then any of ``"phi_A"``,
        ``"omega_A"``.
    ref : dict of str to float
        Reference value of each unknown, in its unit: ``x = 0`` (``x = 1`` for
        ``b_f``); ``ref["b_f"]``, when there, must be positive.
    friction : bool
        Add a Coulomb friction torque ``-tau_c sign(omega_A)``, solved for
        with the offsets by linear least squares.

    Attributes
    ----------
    oversample : int
        Sub-steps per sample at which the friction's direction is resolved:
        1 while searching; ``identify`` sets :data:`.model.FRICTION_OVERSAMPLE`
        for the final fit.
    omega : numpy.ndarray or None
        The motor velocity, rad/s, the friction acts on, frozen by
        :meth:`freeze` (None: simulated at each evaluation).
    scale : dict of str to float
        Each channel's weight, 1 / (its unit).

    See Also
    --------
    FrictionProblem : The final fit, with the friction in the loop.

    References
    ----------
    L. Ljung, *System Identification: Theory for the User*, 2nd ed., 1999,
    sec. 7.3 (output error).

    Examples
    --------
    Six seconds of the paper's actuator with 0.01 Nm of Coulomb friction,
    link clamped, fitted from a reference 30 to 60 % off:

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.identify import RigLog, excitation
    >>> from sea_impedance.identify.model import simulate_friction
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> tau_L = simulate_friction(p, e.omega_d, None, 1 / e.rate_hz, 1, tau_c=0.01,
    ...                           omega_c=0.01)["tau_L"]
    >>> tau_L += 1e-5 * np.random.default_rng(0).standard_normal(tau_L.size)
    >>> log = RigLog.from_arrays(e.t, e.omega_d, tau_L)
    >>> known = {n: getattr(p, n) for n in ("K_pv", "K_iv", "r", "K_g", "velocity_limit")}
    >>> ref = {"J_A": 1e-3, "b_f": 0.01, "K_s": 0.03}
    >>> problem = Problem(log, known, ["J_A", "b_f", "K_s"], ("tau_L",), ref, friction=True)
    >>> x0 = problem.start(np.zeros(3))
    >>> problem.values(x0)
    {'J_A': 0.001, 'b_f': 0.01, 'K_s': 0.03}
    >>> x = problem.solve(x0, 1).x
    >>> {n: f"{v:.3g}" for n, v in problem.values(x).items()}
    {'J_A': '0.00069', 'b_f': '0.00626', 'K_s': '0.0484'}
    >>> f"{problem.responses(x, 1)[1][-1]:.3g}"   # tau_c, Nm, by superposition
    '0.00743'
    """

    def __init__(self, log: RigLog, known: dict[str, float], unknown: list[str],
                 channels: tuple[str, ...], ref: dict[str, float], friction: bool) -> None:
        self.log, self.known, self.unknown, self.channels = log, known, unknown, channels
        self.friction = friction
        # The motor velocity the friction acts on, frozen at a point (``freeze``): it would
        # otherwise be simulated anew at each evaluation, on the fine grid.
        self.omega: np.ndarray | None = None
        self.inputs: dict[int, Inputs] = {}
        # The friction is resolved at the samples while searching, and on the finer grid
        # of the model for the final fit.
        self.oversample = 1
        self.ref = np.array([ref[n] for n in unknown])
        # b_f may be 0: it is searched on a linear scale, the others on a logarithmic one.
        self.linear = np.array([n == "b_f" for n in unknown])
        self.scale_b = float(ref["b_f"]) if "b_f" in ref else 1.0
        self.y = {c: getattr(log, c) for c in channels}
        self.scale = {c: 1.0 / max(float(np.std(self.y[c])), 1e-300) for c in channels}
        self.fixed = {n: v for n, v in known.items() if n in DYNAMIC}

    def start(self, log_offsets: np.ndarray) -> np.ndarray:
        """The ``x`` of the reference times ``exp(log_offsets)``.

        Parameters
        ----------
        log_offsets : numpy.ndarray
            Natural logarithm of each unknown over its reference, in
            ``unknown`` order (zeros: the reference).

        Returns
        -------
        numpy.ndarray
            ``x``: ``log_offsets``, with ``exp(log_offsets)`` in place for
            ``b_f``.
        """
        return np.where(self.linear, np.exp(log_offsets), log_offsets)

    def values(self, x: np.ndarray) -> dict[str, float]:
        """The unknowns' values at ``x``.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables, in ``unknown`` order.

        Returns
        -------
        dict of str to float
            Each unknown in its unit: ``ref * exp(x)``, ``ref["b_f"] * x`` for
            ``b_f``.
        """
        v = np.where(self.linear, self.scale_b * x, self.ref * np.exp(np.where(self.linear, 0, x)))
        return {n: float(value) for n, value in zip(self.unknown, v, strict=True)}

    def params(self, x: np.ndarray) -> dict[str, float]:
        """The dynamic fields at ``x``: the known ones and :meth:`values`.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables.

        Returns
        -------
        dict of str to float
            ``J_A``, ``b_f``, ``K_s``, ``K_pv``, ``K_iv`` in their units.
        """
        return {**self.fixed, **self.values(x)}

    def responses(self, x: np.ndarray, delay: int) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The model's channels for ``x`` and the linear terms' least-squares coefficients.

        The linear terms are a constant offset per channel and, with
        ``friction``, one Coulomb torque ``tau_c`` acting as
        ``-tau_c sign(omega_A)`` on the motor (variable projection: they are
        solved for at every ``x``).

        Parameters
        ----------
        x : numpy.ndarray
            The search variables.
        delay : int
            Command delay, samples (the transformed inputs are kept per delay).

        Returns
        -------
        channels : dict of str to numpy.ndarray
            Each fitted channel at the samples, with its offset and friction.
        beta : numpy.ndarray
            The offset of each channel (its unit), then ``tau_c`` (Nm) with
            ``friction``; NaN where the model is unstable at ``x``.
        """
        p = self.params(x)
        log = self.log
        if delay not in self.inputs:
            self.inputs[delay] = Inputs(log.dt, log.omega_d, log.phi_L, delay)
        sim = self.inputs[delay].response(p, self.channels)
        n, nc = log.t.size, len(self.channels)
        columns = np.zeros((nc * n, nc + (1 if self.friction else 0)))
        for i in range(nc):
            columns[i * n:(i + 1) * n, i] = 1.0
        if self.friction:
            omega = self.omega if self.omega is not None else motor_velocity(
                p, log.omega_d, log.phi_L, log.dt, delay, oversample=self.oversample)
            fr = friction_response(p, friction_shape(omega, 0.0), log.dt,
                                   self.channels, oversample=self.oversample)
            columns[:, nc] = np.concatenate([fr[c] for c in self.channels])
        w = np.concatenate([np.full(n, self.scale[c]) for c in self.channels])
        target = np.concatenate([self.y[c] - sim[c] for c in self.channels])
        if not (np.all(np.isfinite(columns)) and np.all(np.isfinite(target))):
            # A trial point where the model is unstable (b_f + K_pv < 0 on the way).
            return sim, np.full(columns.shape[1], np.nan)
        beta = np.linalg.lstsq(columns * w[:, None], target * w, rcond=None)[0]
        fitted = columns @ beta
        return {c: sim[c] + fitted[i * n:(i + 1) * n]
                for i, c in enumerate(self.channels)}, beta

    def residuals(self, x: np.ndarray, delay: int) -> np.ndarray:
        """The weighted residuals ``scale * (y - model)``, channel after channel.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables.
        delay : int
            Command delay, samples.

        Returns
        -------
        numpy.ndarray
            Dimensionless, ``len(channels) * n`` values; all ``1e6`` where the
            model is not finite or ``x`` is out of the search range (a
            logarithm beyond 30, any value beyond ``1e6``).
        """
        k = len(self.unknown)
        if np.any(np.abs(np.where(self.linear, 0.0, x[:k])) > 30) or np.any(np.abs(x) > 1e6):
            return np.full(len(self.channels) * self.log.t.size, 1e6)
        with np.errstate(all="ignore"):
            sim, _ = self.responses(x, delay)
            out = np.concatenate([self.scale[c] * (self.y[c] - sim[c]) for c in self.channels])
        return out if np.all(np.isfinite(out)) else np.full(out.size, 1e6)

    def cost(self, x: np.ndarray, delay: int) -> float:
        """The sum of the squared :meth:`residuals` at ``x``.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables.
        delay : int
            Command delay, samples.

        Returns
        -------
        float
            Dimensionless.
        """
        return float(np.sum(self.residuals(x, delay) ** 2))

    def freeze(self, x: np.ndarray | None, delay: int) -> None:
        """Fix the motor velocity the friction acts on to the model's at ``x`` (None: free).

        It includes the friction of the last estimate of ``tau_c``
        (:func:`.model.motor_velocity`), passed through ``FRICTION_ITERATIONS``
        times. Without ``friction`` nothing is frozen.

        Parameters
        ----------
        x : numpy.ndarray or None
            The search variables to freeze at; None unfreezes.
        delay : int
            Command delay, samples.
        """
        self.omega = None
        if x is None or not self.friction:
            return
        p = self.params(x)
        log = self.log
        tau_c = 0.0
        for _ in range(FRICTION_ITERATIONS):
            self.omega = motor_velocity(p, log.omega_d, log.phi_L, log.dt, delay, tau_c=tau_c,
                                        oversample=self.oversample)
            with np.errstate(all="ignore"):
                tau_c = float(np.nan_to_num(self.responses(x, delay)[1][-1]))

    def solve(self, x0: np.ndarray, delay: int) -> OptimizeResult:
        """Least squares from ``x0``, the motor velocity re-frozen after each pass.

        Levenberg-Marquardt (``scipy.optimize.least_squares``, ``method="lm"``)
        at a fixed ``delay``; with ``friction`` two passes, each from the
        motor velocity frozen at the last one's solution, which stays frozen.

        Parameters
        ----------
        x0 : numpy.ndarray
            The starting search variables.
        delay : int
            Command delay, samples.

        Returns
        -------
        scipy.optimize.OptimizeResult
            The last pass's result: ``x`` the solution, ``cost`` half the sum
            of the squared residuals.
        """
        x = x0
        for _ in range(2 if self.friction else 1):
            self.freeze(x, delay)
            sol = least_squares(self.residuals, x, args=(delay,), method="lm", x_scale=1.0,
                                diff_step=1e-6, max_nfev=400 * (len(x0) + 1))
            x = sol.x
        self.freeze(x, delay)
        return sol

    def reweight(self, x: np.ndarray, delay: int) -> None:
        """Weight each channel by the inverse standard deviation of its residual at ``x``.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables (an estimate).
        delay : int
            Command delay, samples.
        """
        r = self.residuals(x, delay)
        n = self.log.t.size
        for i, c in enumerate(self.channels):
            s = float(np.std(r[i * n:(i + 1) * n])) / self.scale[c]
            self.scale[c] = 1.0 / max(s, 1e-300)

    def covariance(self, x: np.ndarray, delay: int) -> np.ndarray:
        """Covariance of ``x`` (the logarithms): Newey-West sandwich, at least the classical.

        Each variance is the larger of the sandwich's and the classical
        ``sigma^2 (J^T J)^-1``'s; the correlations are the sandwich's. The
        Jacobian is by central differences (step ``1e-6``); the Bartlett
        window spans at least a second of samples, at most a quarter of the
        log.

        Parameters
        ----------
        x : numpy.ndarray
            The estimate.
        delay : int
            Command delay, samples.

        Returns
        -------
        numpy.ndarray
            ``(k, k)`` covariance of ``x`` (of the logarithms; of
            ``b_f / ref["b_f"]`` for ``b_f``).

        References
        ----------
        W. K. Newey and K. D. West, "A simple, positive semi-definite,
        heteroskedasticity and autocorrelation consistent covariance matrix",
        Econometrica 55(3), 703-708, 1987.
        """
        n, k = self.log.t.size, x.size
        r0 = self.residuals(x, delay)
        step = 1e-6
        jac = np.empty((r0.size, k))
        for j in range(k):
            dx = np.zeros(k)
            dx[j] = step
            jac[:, j] = (self.residuals(x + dx, delay) - self.residuals(x - dx, delay)) / (2 * step)
        # Score per sample, summed over the channels of that sample.
        g = (jac * r0[:, None]).reshape(len(self.channels), n, k).sum(axis=0)
        hess = jac.T @ jac
        lags = int(math.ceil(4.0 * (n / 100.0) ** (2.0 / 9.0)))
        # The residual of a sampled loop decorrelates over its slowest time constant, often
        # hundreds of samples at 1 kHz: use a bandwidth of at least a second's worth.
        lags = max(lags, int(round(1.0 / self.log.dt)))
        lags = min(lags, n // 4)
        spectrum = np.fft.rfft(g, n=2 * n, axis=0)
        auto = np.fft.irfft(spectrum[:, :, None] * np.conj(spectrum[:, None, :]), axis=0)[:lags + 1]
        S = auto[0].copy()
        for lag in range(1, lags + 1):
            w = 1.0 - lag / (lags + 1.0)
            S += w * (auto[lag] + auto[lag].T)
        inv = np.linalg.pinv(hess)
        sandwich = inv @ S @ inv
        # With a white residual the Newey-West estimate is noisy and on average a little low
        # (it is built from estimated residuals); never report less than the classical one.
        classical = float(np.mean(r0 ** 2)) * inv
        dc, ds = np.diag(classical), np.diag(sandwich)
        ratio = np.divide(dc, ds, out=np.ones_like(dc), where=ds > 0)
        scale = np.sqrt(np.maximum(ratio, 1.0))
        return sandwich * np.outer(scale, scale)


class FrictionProblem(Problem):
    """The final fit: the Coulomb friction in the loop (:func:`.model.simulate_friction`).

    ``z`` is ``x`` followed by the logarithms of ``tau_c / tau_c0`` and of
    ``omega_c / omega_c0`` (the friction torque and its smoothing velocity);
    the channel offsets are solved for in closed form.

    Parameters
    ----------
    base : Problem
        The linear problem whose settings (known fields, unknowns, channels,
        reference, weights) are taken over.
    log : RigLog
        The part of the log to fit (may be shorter than ``base``'s).
    tau_c0 : float
        Starting Coulomb friction torque, Nm (positive).
    omega_c0 : float
        Starting smoothing velocity of the friction, rad/s (positive).

    Examples
    --------
    The log of :class:`Problem`'s example; from its superposition estimate
    (``x``, and ``tau_c`` about 0.0075 Nm), the friction in the loop recovers
    the 0.01 Nm and ``b_f`` (0.0059):

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.identify import RigLog, excitation
    >>> from sea_impedance.identify.model import simulate_friction
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> tau_L = simulate_friction(p, e.omega_d, None, 1 / e.rate_hz, 1, tau_c=0.01,
    ...                           omega_c=0.01)["tau_L"]
    >>> tau_L += 1e-5 * np.random.default_rng(0).standard_normal(tau_L.size)
    >>> log = RigLog.from_arrays(e.t, e.omega_d, tau_L)
    >>> known = {n: getattr(p, n) for n in ("K_pv", "K_iv", "r", "K_g", "velocity_limit")}
    >>> ref = {"J_A": 1e-3, "b_f": 0.01, "K_s": 0.03}
    >>> problem = Problem(log, known, ["J_A", "b_f", "K_s"], ("tau_L",), ref, friction=True)
    >>> x = problem.solve(problem.start(np.zeros(3)), 1).x
    >>> final = FrictionProblem(problem, log, tau_c0=0.0075, omega_c0=0.01)
    >>> z = final.solve(np.append(x, [0.0, 0.0]), 1).x
    >>> {n: f"{v:.3g}" for n, v in final.values(z).items()}
    {'J_A': '0.00069', 'b_f': '0.00589', 'K_s': '0.0484'}
    >>> [f"{v:.3g}" for v in final.friction_of(z)]
    ['0.0101', '0.0134']
    """

    def __init__(self, base: Problem, log: RigLog, tau_c0: float, omega_c0: float) -> None:
        self.__dict__.update(base.__dict__)
        self.log = log
        self.y = {c: getattr(log, c) for c in self.channels}
        self.tau_c0, self.omega_c0 = tau_c0, omega_c0

    def friction_of(self, z: np.ndarray) -> tuple[float, float]:
        """The friction torque and smoothing velocity at ``z``.

        Parameters
        ----------
        z : numpy.ndarray
            The search variables, the two friction ones last.

        Returns
        -------
        tau_c : float
            ``tau_c0 exp(z[-2])``, Nm (``z[-2]`` clipped to [-10, 10]).
        omega_c : float
            ``omega_c0 exp(z[-1])``, rad/s (``z[-1]`` clipped to
            ``OMEGA_C_RANGE``).
        """
        return (self.tau_c0 * math.exp(float(np.clip(z[-2], -10, 10))),
                self.omega_c0 * math.exp(float(np.clip(z[-1], *OMEGA_C_RANGE))))

    def values(self, x: np.ndarray) -> dict[str, float]:
        """The unknowns' values at ``x`` (the friction variables are ignored).

        Parameters
        ----------
        x : numpy.ndarray
            The search variables ``z``.

        Returns
        -------
        dict of str to float
            Each unknown in its unit, as :meth:`Problem.values`.
        """
        return super().values(x[:len(self.unknown)])

    def responses(self, x: np.ndarray, delay: int) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The model's channels with the friction in the loop, and the offsets.

        Parameters
        ----------
        x : numpy.ndarray
            The search variables ``z``.
        delay : int
            Command delay, samples.

        Returns
        -------
        channels : dict of str to numpy.ndarray
            Each fitted channel at the samples, with its offset (the mean of
            the data minus the model).
        beta : numpy.ndarray
            The offset of each channel (its unit), then ``tau_c`` (Nm).
        """
        tau_c, omega_c = self.friction_of(x)
        log = self.log
        sim = simulate_friction(self.params(x), log.omega_d, log.phi_L, log.dt, delay,
                                tau_c=tau_c, omega_c=omega_c, outputs=self.channels)
        offsets = np.array([np.mean(self.y[c] - sim[c]) for c in self.channels])
        return ({c: sim[c] + offsets[i] for i, c in enumerate(self.channels)},
                np.append(offsets, tau_c))

    def solve(self, x0: np.ndarray, delay: int) -> OptimizeResult:
        """Least squares from ``x0``, at most ``FRICTION_EVALUATIONS`` evaluations a variable.

        Parameters
        ----------
        x0 : numpy.ndarray
            The starting search variables ``z``.
        delay : int
            Command delay, samples.

        Returns
        -------
        scipy.optimize.OptimizeResult
            ``x`` the solution (possibly not converged), ``cost`` half the
            sum of the squared residuals.
        """
        return least_squares(self.residuals, x0, args=(delay,), method="lm", x_scale=1.0,
                             diff_step=1e-6, max_nfev=FRICTION_EVALUATIONS * (len(x0) + 1))
