"""What a rig log can determine, and the sampled model it is fitted with.

The log's columns decide which parameters are identifiable (paper, eqs. 2-3).
With the link clamped, ``omega_d -> tau_L`` is G1,

    G1(s) = (K_s K_pv s + K_s K_iv) / (J_A s^3 + (b_f + K_pv) s^2 + (K_iv + K_s) s),

which, normalized by ``J_A``, fixes four numbers (``K_s K_pv / J_A``,
``K_s K_iv / J_A``, ``(b_f + K_pv) / J_A``, ``(K_iv + K_s) / J_A``) of the five
unknowns: one parameter must be known. A motor-side position ``phi_A`` (or
velocity ``omega_A``) adds ``K_s`` (``tau_L = K_s (phi_A - phi_L)``); a moving
link adds G2's ``K_s`` and ``K_iv / J_A``. :func:`undetermined` finds, from the
rank of these invariants' Jacobian, whether the asked parameters are determined
and, if not, which ones to fix.

The model fitted to the samples is the one of :func:`~sea_impedance.model.plant.sea_state_space`
(:func:`~sea_impedance.model.plant.sea_matrices`)
sampled exactly as the rig runs it: the command is held over each period (zero-
order hold) and reaches the servo ``delay`` samples after it was logged; the
link position, measured at the samples, is interpolated linearly between them
(first-order hold). Each output channel also gets a constant offset (torque
sensor zero, encoder zero), estimated in closed form.

References
----------
Yu and Zou (2017), Fig. 3, eqs. (1)-(3). L. Ljung, *System Identification:
Theory for the User*, 2nd ed., 1999, sec. 4.5 (sampling) and 7.3 (output error).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.fft import next_fast_len
from scipy.signal import cont2discrete

from ..errors import DimensionError
from ..model.parameters import SEAParameters
from ..model.plant import SeaMotion, sea_matrices

__all__ = ["DYNAMIC", "STATIC", "FRICTION_OVERSAMPLE", "Inputs", "invariants", "undetermined",
           "alternatives", "simulate", "simulate_friction", "motor_velocity", "friction_shape",
           "friction_response"]

#: The parameters that enter the SEA's dynamics (and so a log).
DYNAMIC = ("J_A", "b_f", "K_s", "K_pv", "K_iv")
#: The parameters no log of these signals can determine: they must be known.
STATIC = ("r", "K_g", "velocity_limit")

#: The parameters, as ``SEAParameters`` or as a mapping of the dynamic fields to numbers (trial
#: values of an estimator, not checked: b_f may be slightly negative on the way).
Values = SEAParameters | Mapping[str, float]


def _numbers(params: Values) -> Mapping[str, float]:
    return params.to_dict() if isinstance(params, SEAParameters) else params


# A generic point for the structural rank (not special in any way).
_GENERIC = {"J_A": 7.3e-4, "b_f": 6.1e-3, "K_s": 0.053, "K_pv": 0.043, "K_iv": 1.27}


def invariants(values: Mapping[str, float], *, motor_side: bool, link_moves: bool
               ) -> np.ndarray:
    """The numbers the log's transfer functions fix, for parameter ``values``.

    Parameters
    ----------
    values : mapping of str to float
        ``J_A`` (kg·m²), ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv``
        (N·m/(rad/s)), ``K_iv`` (N·m/rad); other keys are ignored.
    motor_side : bool
        ``phi_A`` or ``omega_A`` is logged.
    link_moves : bool
        ``phi_L`` is logged (the link is not clamped).

    Returns
    -------
    numpy.ndarray
        G1's normalized coefficients ``[K_s K_pv / J_A, K_s K_iv / J_A,
        (b_f + K_pv) / J_A, (K_iv + K_s) / J_A]`` (N·m/(rad·s), N·m/(rad·s²),
        1/s, 1/s²), then ``K_s`` (N·m/rad) when ``motor_side`` or
        ``link_moves``, then ``K_iv / J_A`` (1/s²) when ``link_moves``: 4 to 6
        numbers.

    References
    ----------
    Yu & Zou (2017), Eqs. (2)-(3).

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> v = SEAParameters.paper().to_dict()
    >>> np.round(invariants(v, motor_side=False, link_moves=False), 3)
    array([   3.206,   94.38 ,   74.783, 2020.145])
    >>> invariants(v, motor_side=True, link_moves=True).size
    6
    """
    J, b, Ks, Kp, Ki = (values[n] for n in DYNAMIC)
    out = [Ks * Kp / J, Ks * Ki / J, (b + Kp) / J, (Ki + Ks) / J]
    if motor_side or link_moves:
        out.append(Ks)
    if link_moves:
        out.append(Ki / J)
    return np.array(out)


def _rank(unknown: Sequence[str], motor_side: bool, link_moves: bool) -> int:
    if not unknown:
        return 0
    base = invariants(_GENERIC, motor_side=motor_side, link_moves=link_moves)
    cols = []
    for name in unknown:
        moved = dict(_GENERIC)
        moved[name] *= 1.0 + 1e-6
        cols.append((invariants(moved, motor_side=motor_side, link_moves=link_moves) - base)
                    / (base * 1e-6))
    return int(np.linalg.matrix_rank(np.array(cols).T, tol=1e-6))


def undetermined(unknown: Sequence[str], *, motor_side: bool, link_moves: bool
                 ) -> list[tuple[str, ...]] | None:
    """None when the log determines every ``unknown``, else the smallest sets to fix.

    Each returned tuple is a smallest set of the unknowns which, once known,
    makes the rest determined. The test is the rank of the Jacobian of
    :func:`invariants` at a generic point (local identifiability); see
    :func:`alternatives` for two actuators with the same invariants.

    Parameters
    ----------
    unknown : sequence of str
        The dynamic fields to estimate, a subset of :data:`DYNAMIC`.
    motor_side : bool
        ``phi_A`` or ``omega_A`` is logged.
    link_moves : bool
        ``phi_L`` is logged (the link is not clamped).

    Returns
    -------
    list of tuple of str or None
        None when every unknown is determined; else each smallest set of the
        unknowns which, once known, determines the rest.

    Examples
    --------
    With the link clamped and only ``tau_L`` logged, any one of the five
    dynamic fields must be known; with the drive's gains known the rest is
    determined:

    >>> undetermined(DYNAMIC, motor_side=False, link_moves=False)
    [('J_A',), ('b_f',), ('K_s',), ('K_pv',), ('K_iv',)]
    >>> print(undetermined(["J_A", "b_f", "K_s"], motor_side=False, link_moves=False))
    None
    """
    unknown = list(unknown)
    rank = _rank(unknown, motor_side, link_moves)
    deficit = len(unknown) - rank
    if deficit == 0:
        return None
    options = [combo for combo in itertools.combinations(unknown, deficit)
               if _rank([u for u in unknown if u not in combo], motor_side, link_moves)
               == len(unknown) - deficit]
    return options


class Inputs:
    """The inputs of a log, transformed once, for many responses (one per parameter set).

    The inputs act on the model of
    :func:`~sea_impedance.model.plant.sea_matrices` (states ``phi_A``,
    ``omega_A``, ``xi``), sampled exactly with their holds.

    Parameters
    ----------
    dt : float
        Sample period, s.
    omega_d : numpy.ndarray or None
        Logged command, rad/s; sample ``k`` acts over ``[t_{k+delay}, t_{k+delay+1})``
        (zero-order hold). None: no command.
    phi_L : numpy.ndarray or None
        Measured link position, rad (first-order hold); None for a clamped link.
    delay : int
        Samples between logging a command and its reaching the servo.
    torque : numpy.ndarray, optional
        A torque acting on the motor side, Nm (first-order hold), e.g. friction.

    Raises
    ------
    DimensionError
        If no signal is given, or the signals given differ in length.

    Notes
    -----
    Each response is the convolution of an input with the sampled model's
    impulse response, by FFT; the inputs' transforms are kept, so a response
    costs one transform per output and input pair. The signals given have one
    length ``n``; at least one of them must be given.

    References
    ----------
    L. Ljung, *System Identification: Theory for the User*, 2nd ed., 1999,
    sec. 4.5 (sampling) and 7.3 (output error).

    Examples
    --------
    One command, two actuators:

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> p = SEAParameters.paper()
    >>> inputs = Inputs(1e-3, np.ones(2000), delay=1)
    >>> round(float(inputs.response(p)["tau_L"][-1]), 4)
    0.0932
    >>> round(float(inputs.response(p.replace(K_s=0.06))["tau_L"][-1]), 4)
    0.1146
    """

    def __init__(self, dt: float, omega_d: np.ndarray | None, phi_L: np.ndarray | None = None,
                 delay: int = 0, torque: np.ndarray | None = None) -> None:
        given = {name: x for name, x in (("omega_d", omega_d), ("phi_L", phi_L),
                                          ("torque", torque)) if x is not None}
        if not given:
            raise DimensionError("Inputs needs at least one signal: omega_d, phi_L and torque "
                                 "are all None; give the logged command or link position.")
        lengths = {name: len(x) for name, x in given.items()}
        if len(set(lengths.values())) > 1:
            raise DimensionError(f"the signals have different lengths {lengths}; give each "
                                 "with one sample per row of the log.")
        self.n = next(iter(lengths.values()))
        self.dt = dt
        self.nfft = next_fast_len(2 * self.n - 1, real=True)
        self.inputs: list[tuple[int, str, np.ndarray]] = []
        if omega_d is not None:
            v = np.concatenate([np.zeros(delay), omega_d[:self.n - delay]]) if delay else omega_d
            self.inputs.append((0, "zoh", np.fft.rfft(v, self.nfft)))
        if phi_L is not None:
            self.inputs.append((1, "foh", np.fft.rfft(phi_L, self.nfft)))
        if torque is not None:
            self.inputs.append((2, "foh", np.fft.rfft(torque, self.nfft)))

    def response(self, params: Values, outputs: Sequence[str] = ("tau_L",)
                 ) -> dict[str, np.ndarray]:
        """Each of ``outputs`` (``"tau_L"`` Nm, ``"phi_A"`` rad, ``"omega_A"`` rad/s), from rest.

        Parameters
        ----------
        params : SEAParameters or mapping of str to float
            The actuator, or trial values of its dynamic fields ``J_A`` (kg·m²),
            ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv`` (N·m/(rad/s)) and
            ``K_iv`` (N·m/rad); a mapping is not checked.
        outputs : sequence of str
            Any of ``"tau_L"``, ``"phi_A"``, ``"omega_A"``; default
            ``("tau_L",)``.

        Returns
        -------
        dict of str to numpy.ndarray
            Each output at the ``n`` samples: ``tau_L`` in Nm, ``phi_A`` in
            rad, ``omega_A`` in rad/s.
        """
        v = _numbers(params)
        A, B2, C, D2 = sea_matrices(*(v[n] for n in DYNAMIC))
        B = np.column_stack([B2, [0.0, 1.0 / v["J_A"], 0.0]])
        D = np.column_stack([D2, np.zeros(3)])
        rows = [{"tau_L": 0, "omega_A": 1, "phi_A": 2}[name] for name in outputs]
        n = self.n
        spectra = {name: np.zeros(self.nfft // 2 + 1, dtype=complex) for name in outputs}
        for j, method, U in self.inputs:
            Ad, Bd, Cd, Dd, _ = cont2discrete((A, B[:, j:j + 1], C, D[:, j:j + 1]), self.dt,
                                              method=method)
            states = _impulse_states(Ad, Bd[:, 0], n - 1)
            for name, i in zip(outputs, rows, strict=True):
                h = np.concatenate([[Dd[i, 0]], Cd[i] @ states])
                spectra[name] += U * np.fft.rfft(h, self.nfft)
        return {name: np.fft.irfft(spectra[name], self.nfft)[:n] for name in outputs}


def alternatives(values: Mapping[str, float], unknown: Sequence[str], *, motor_side: bool,
                 link_moves: bool, starts: int = 48, seed: int = 0) -> list[dict[str, float]]:
    """Other physical parameter sets with exactly the invariants of ``values``.

    :func:`undetermined` tests the rank at one point, which proves the
    parameters locally determined; a log may still fit two actuators (with only
    J_A known and the link clamped, K_s and K_iv enter G1 through their sum and
    product and can swap). This searches, from ``starts`` random points 1/100 to
    100 times ``values`` in each unknown, for other solutions of
    ``invariants(...) == invariants(values)``; b_f may be 0, the others positive.

    Parameters
    ----------
    values : mapping of str to float
        The estimate: every dynamic field (units as in :func:`invariants`).
    unknown : sequence of str
        The estimated fields, which the search moves; the others stay.
    motor_side : bool
        ``phi_A`` or ``omega_A`` is logged.
    link_moves : bool
        ``phi_L`` is logged (the link is not clamped).
    starts : int
        Number of random starting points of the search (default 48).
    seed : int
        Seed of the starting points (default 0): the result is deterministic.

    Returns
    -------
    list of dict
        Each other solution (all dynamic fields), differing from ``values`` by
        more than 0.1 % in some unknown.

    Examples
    --------
    With only ``J_A`` known and the link clamped, the paper's actuator and one
    with ``K_s`` and ``K_iv`` swapped give the same G1:

    >>> from sea_impedance import SEAParameters
    >>> v = SEAParameters.paper().to_dict()
    >>> other, = alternatives(v, ["b_f", "K_s", "K_pv", "K_iv"], motor_side=False,
    ...                       link_moves=False, starts=8)
    >>> {n: round(other[n], 4) for n in ("b_f", "K_s", "K_pv", "K_iv")}
    {'b_f': 0.05, 'K_s': 1.3455, 'K_pv': 0.0016, 'K_iv': 0.0484}
    """
    from scipy.optimize import least_squares

    unknown = list(unknown)
    target = invariants(values, motor_side=motor_side, link_moves=link_moves)
    base = np.array([values[n] if values[n] > 0 else 1e-3 * values["K_pv"] if n == "b_f"
                     else values[n] for n in unknown])
    lin = np.array([n == "b_f" for n in unknown])

    def point(z: np.ndarray) -> dict[str, float]:
        with np.errstate(over="ignore"):
            v = np.where(lin, base * z, base * np.exp(np.where(lin, 0.0, np.clip(z, -50, 50))))
        return {**values, **dict(zip(unknown, map(float, v), strict=True))}

    def residual(z: np.ndarray) -> np.ndarray:
        with np.errstate(over="ignore", invalid="ignore"):
            r = invariants(point(z), motor_side=motor_side, link_moves=link_moves) / target - 1
        return np.where(np.isfinite(r), r, 1e6)

    rng = np.random.default_rng(seed)
    found: list[dict[str, float]] = []
    for _ in range(starts):
        offsets = rng.uniform(-np.log(100.0), np.log(100.0), len(unknown))
        z0 = np.where(lin, np.exp(offsets), offsets)
        sol = least_squares(residual, z0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(sol.fun)) > 1e-9:
            continue
        other = point(sol.x)
        if other.get("b_f", 0.0) < -1e-12 * values["K_pv"]:
            continue
        differs = any(abs(other[n] / values[n] - 1) > 1e-3 if values[n] > 0
                      else abs(other[n]) > 1e-3 * values["K_pv"] for n in unknown)
        if differs and not any(all(math.isclose(other[n], f[n], rel_tol=1e-3) for n in unknown)
                               for f in found):
            found.append(other)
    return found


def simulate(params: Values, omega_d: np.ndarray | None, phi_L: np.ndarray | None,
             dt: float, delay: int, *, outputs: Sequence[str] = ("tau_L",),
             torque: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Sampled response of the linear SEA to a logged command, from rest.

    The arguments are those of :class:`Inputs` and :meth:`Inputs.response`.

    Parameters
    ----------
    params : SEAParameters or mapping of str to float
        The actuator, or trial values of its dynamic fields ``J_A`` (kg·m²),
        ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv`` (N·m/(rad/s)) and
        ``K_iv`` (N·m/rad); a mapping is not checked.
    omega_d : numpy.ndarray or None
        Logged command, rad/s, zero-order hold, reaching the servo ``delay``
        samples after it was logged; None: no command.
    phi_L : numpy.ndarray or None
        Measured link position, rad (first-order hold); None for a clamped link.
    dt : float
        Sample period, s.
    delay : int
        Samples between logging a command and its reaching the servo.
    outputs : sequence of str
        Any of ``"tau_L"``, ``"phi_A"``, ``"omega_A"``; default ``("tau_L",)``.
    torque : numpy.ndarray, optional
        A torque acting on the motor side, Nm (first-order hold).

    Returns
    -------
    dict of str to numpy.ndarray
        Each output at the samples: ``tau_L`` in Nm, ``phi_A`` in rad,
        ``omega_A`` in rad/s.

    References
    ----------
    Yu & Zou (2017), Eqs. (1)-(3).

    Examples
    --------
    A 1 rad/s step against the clamped link: the torque ramps at
    ``K_s K_iv / (K_s + K_iv)`` N·m/s, G1's gain at low frequency:

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> p = SEAParameters.paper()
    >>> y = simulate(p, np.ones(2000), None, 1e-3, 0, outputs=("tau_L", "omega_A"))
    >>> round(float(np.diff(y["tau_L"])[-1] / 1e-3), 4), round(p.K_s * p.K_iv / (p.K_s + p.K_iv), 4)
    (0.0467, 0.0467)
    >>> round(float(y["omega_A"][-1]), 4)
    0.9653
    """
    return Inputs(dt, omega_d, phi_L, delay, torque).response(params, outputs)


def _impulse_states(Ad: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """``[b, Ad b, Ad^2 b, ...]`` (``n`` columns) by doubling: ``log2 n`` matrix products.

    A transfer-function filter (``ss2tf`` then ``lfilter``) of the same system
    loses about six digits to the cancellation in its numerator when a pole is
    near ``z = 1``, as the SEA's integrator is; the fit's finite differences
    then see noise. These products keep full precision.
    """
    states = np.empty((Ad.shape[0], n))
    if n == 0:
        return states
    states[:, 0] = b
    filled, power = 1, Ad
    while filled < n:
        take = min(filled, n - filled)
        states[:, filled:filled + take] = power @ states[:, :take]
        filled += take
        power = power @ power
    return states


#: Sub-steps per sample at which the friction's direction is resolved.
FRICTION_OVERSAMPLE = 10


def _fine(log_dt: float, omega_d: np.ndarray, phi_L: np.ndarray | None, f: int
          ) -> tuple[np.ndarray, np.ndarray | None, float]:
    n = omega_d.size
    fine_t = np.arange(n * f) / f
    phi = None if phi_L is None else np.interp(fine_t, np.arange(n), phi_L)
    return np.repeat(omega_d, f), phi, log_dt / f


def motor_velocity(params: Values, omega_d: np.ndarray, phi_L: np.ndarray | None,
                   dt: float, delay: int, *, tau_c: float = 0.0, omega_c: float = 0.0,
                   oversample: int = FRICTION_OVERSAMPLE) -> np.ndarray:
    """The motor velocity on a grid ``oversample`` times finer than the samples, rad/s.

    It is the linear model's response plus, when ``tau_c`` is given, the
    response to the friction ``tau_c`` :func:`friction_shape` of that response
    (one fixed-point pass: near a reversal the friction shifts the moment the
    motor turns). The fine grid places each reversal to a fraction of a
    sample; at the samples alone the sampled friction torque is off by up to a
    sample at every reversal, a model error that biases the fit.

    Parameters
    ----------
    params : SEAParameters or mapping of str to float
        The actuator, or trial values of its dynamic fields ``J_A`` (kg·m²),
        ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv`` (N·m/(rad/s)) and
        ``K_iv`` (N·m/rad); a mapping is not checked.
    omega_d : numpy.ndarray
        Logged command, rad/s (held over each sample).
    phi_L : numpy.ndarray or None
        Measured link position, rad (interpolated linearly); None for a
        clamped link.
    dt : float
        Sample period, s.
    delay : int
        Command delay, samples.
    tau_c : float
        Coulomb friction torque, Nm; 0 (default) for the linear model alone.
    omega_c : float
        Smoothing velocity of the friction, rad/s (0: a sign).
    oversample : int
        Sub-steps per sample of the fine grid (default
        :data:`FRICTION_OVERSAMPLE`, 10).

    Returns
    -------
    numpy.ndarray
        The motor velocity ``omega_A``, rad/s, at ``len(omega_d) * oversample``
        points spaced ``dt / oversample``.

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> w = motor_velocity(SEAParameters.paper(), np.ones(2000), None, 1e-3, 0,
    ...                    tau_c=0.01, omega_c=0.1)
    >>> w.size, round(float(w[-1]), 4)
    (20000, 0.9653)
    """
    cmd, phi, h = _fine(dt, omega_d, phi_L, oversample)
    omega = simulate(params, cmd, phi, h, delay * oversample,
                     outputs=("omega_A",))["omega_A"]
    if tau_c:
        omega = omega + simulate(params, None, None, h, 0, outputs=("omega_A",),
                                 torque=tau_c * friction_shape(omega, omega_c))["omega_A"]
    return omega


def simulate_friction(params: Values, omega_d: np.ndarray, phi_L: np.ndarray | None, dt: float,
                      delay: int, *, tau_c: float, omega_c: float,
                      outputs: Sequence[str] = ("tau_L",),
                      substeps: int = FRICTION_OVERSAMPLE) -> dict[str, np.ndarray]:
    """The sampled response with the Coulomb friction ``-tau_c tanh(omega_A / omega_c)`` in the loop.

    Integrated as the SEA moves (:class:`~sea_impedance.model.plant.SeaMotion`, RK4
    with ``substeps`` per sample): near a reversal the friction holds the motor
    until the loop's torque overcomes it, which no superposition of linear
    responses reproduces. About 20 microseconds a sample (10 substeps) as Python, a
    fiftieth of that compiled by numba (:mod:`sea_impedance.model.rk4`).

    Parameters
    ----------
    params : SEAParameters or mapping of str to float
        The actuator, or trial values of its dynamic fields ``J_A`` (kg·m²),
        ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv`` (N·m/(rad/s)) and
        ``K_iv`` (N·m/rad); a mapping is not checked.
    omega_d : numpy.ndarray
        Logged command, rad/s, held over each sample and delayed by ``delay``
        samples.
    phi_L : numpy.ndarray or None
        Measured link position, rad (interpolated linearly); None for a
        clamped link.
    dt : float
        Sample period, s.
    delay : int
        Command delay, samples.
    tau_c : float
        Coulomb friction torque, Nm (0: the linear model).
    omega_c : float
        Smoothing velocity of the ``tanh``, rad/s (floored at 1e-12).
    outputs : sequence of str
        Any of ``"tau_L"``, ``"phi_A"``, ``"omega_A"``; default ``("tau_L",)``.
    substeps : int
        RK4 steps per sample (default :data:`FRICTION_OVERSAMPLE`, 10).

    Returns
    -------
    dict of str to numpy.ndarray
        Each output at the samples, from rest: ``tau_L = K_s (phi_A - phi_L)``
        in Nm, ``phi_A`` in rad, ``omega_A`` in rad/s.

    Examples
    --------
    Without friction it is :func:`simulate`; 0.01 Nm of friction lowers the
    torque of a 1 rad/s step:

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> p = SEAParameters.paper()
    >>> cmd = np.ones(2000)
    >>> y0 = simulate_friction(p, cmd, None, 1e-3, 0, tau_c=0.0, omega_c=0.1)
    >>> bool(np.allclose(y0["tau_L"], simulate(p, cmd, None, 1e-3, 0)["tau_L"], atol=1e-12))
    True
    >>> y = simulate_friction(p, cmd, None, 1e-3, 0, tau_c=0.01, omega_c=0.1)
    >>> round(float(y0["tau_L"][-1]), 4), round(float(y["tau_L"][-1]), 4)
    (0.0932, 0.0929)
    """
    v = _numbers(params)
    n = omega_d.size
    sea = SeaMotion(*(v[k] for k in DYNAMIC), h=dt / substeps, substeps=substeps,
                    coulomb_friction=tau_c, coulomb_velocity=max(omega_c, 1e-12))
    grid = np.arange(2 * n * substeps + 1) / (2.0 * substeps)
    phi = np.zeros(grid.size) if phi_L is None else np.interp(grid, np.arange(n), phi_L)
    cmd = np.concatenate([np.zeros(delay), omega_d[:n - delay]]) if delay else omega_d
    states = sea.run(cmd, phi)
    phi_s = np.zeros(n) if phi_L is None else phi_L
    out = {"tau_L": v["K_s"] * (states[:, 0] - phi_s), "phi_A": states[:, 0],
           "omega_A": states[:, 1]}
    return {name: out[name] for name in outputs}


def friction_shape(omega: np.ndarray, omega_c: float) -> np.ndarray:
    """Direction of a unit Coulomb friction: ``-tanh(omega / omega_c)``, ``-sign`` at 0.

    Parameters
    ----------
    omega : numpy.ndarray
        Motor velocity, rad/s.
    omega_c : float
        Smoothing velocity, rad/s; ``-sign(omega)`` when it is not positive.

    Returns
    -------
    numpy.ndarray
        The friction per N·m of ``tau_c``, from -1 to 1, the shape of
        ``omega``: it opposes the motion.

    Examples
    --------
    >>> import numpy as np
    >>> friction_shape(np.array([-1.0, 0.0, 1.0]), 0.0)
    array([ 1., -0., -1.])
    >>> np.round(friction_shape(np.array([-1.0, 1.0]), 0.5), 3)
    array([ 0.964, -0.964])
    """
    return -np.tanh(omega / omega_c) if omega_c > 0 else -np.sign(omega)


def friction_response(params: Values, push: np.ndarray, dt: float,
                      outputs: Sequence[str], *, oversample: int = FRICTION_OVERSAMPLE
                      ) -> dict[str, np.ndarray]:
    """The outputs at the samples for a Coulomb torque ``push`` (Nm per Nm of ``tau_c``).

    ``push`` is on the fine grid of :func:`motor_velocity` (same ``oversample``).

    Parameters
    ----------
    params : SEAParameters or mapping of str to float
        The actuator, or trial values of its dynamic fields ``J_A`` (kg·m²),
        ``b_f`` (N·m/(rad/s)), ``K_s`` (N·m/rad), ``K_pv`` (N·m/(rad/s)) and
        ``K_iv`` (N·m/rad); a mapping is not checked.
    push : numpy.ndarray
        Torque on the motor side per N·m of ``tau_c`` (e.g.
        :func:`friction_shape` of :func:`motor_velocity`), on the fine grid:
        ``oversample`` points per sample.
    dt : float
        Sample period, s.
    outputs : sequence of str
        Any of ``"tau_L"``, ``"phi_A"``, ``"omega_A"``.
    oversample : int
        Points of ``push`` per sample (default :data:`FRICTION_OVERSAMPLE`).

    Returns
    -------
    dict of str to numpy.ndarray
        Each output at the samples, from rest, per N·m of ``tau_c``: ``tau_L``
        in N·m/N·m, ``phi_A`` in rad/N·m, ``omega_A`` in (rad/s)/N·m.

    Examples
    --------
    A constant push of -1 Nm on the clamped actuator settles at
    ``-K_s / (K_s + K_iv)`` of torque (the velocity loop's integral holds the
    motor):

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> p = SEAParameters.paper()
    >>> y = friction_response(p, -np.ones(20000), 1e-3, ("tau_L",))
    >>> y["tau_L"].size, round(float(y["tau_L"][-1]), 4), round(-p.K_s / (p.K_s + p.K_iv), 4)
    (2000, -0.0347, -0.0347)
    """
    fine = simulate(params, None, None, dt / oversample, 0, outputs=outputs, torque=push)
    return {name: y[::oversample] for name, y in fine.items()}
