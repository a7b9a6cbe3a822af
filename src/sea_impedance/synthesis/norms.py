"""System norms computed independently of any optimizer.

The H-infinity norm uses the Hamiltonian (Boyd-Balakrishnan-Bruinsma)
iteration; the H2 norm uses the controllability Gramian. Neither calls an LMI
solver, so they serve as the independent check of every synthesized controller.

References
----------
S. Boyd, V. Balakrishnan, P. Kabamba, "A bisection method for computing the
H-infinity norm of a transfer matrix", MCSS 2 (1989); N. A. Bruinsma and
M. Steinbuch, "A fast algorithm to compute the H-infinity norm of a transfer
function matrix", Systems & Control Letters 14 (1990).
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import scipy.linalg as la

from ..lti import freqresp

__all__ = ["hinf_norm", "h2_norm", "is_stable", "spectral_abscissa", "peak_frequency"]


def _matrices(sys: control.StateSpace) -> tuple[np.ndarray, ...]:
    from ..errors import DimensionError

    if isinstance(sys, control.TransferFunction):
        sys = control.ss(sys)
    if not isinstance(sys, control.StateSpace):
        raise DimensionError(f"expected a control.StateSpace, got {type(sys).__name__}.")
    if not sys.isctime():
        raise DimensionError(f"the system is discrete-time (dt={sys.dt}); these norms are for "
                             "continuous-time systems.")
    mats = tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if not all(np.all(np.isfinite(m)) for m in mats):
        raise DimensionError("the system has non-finite entries (NaN or inf).")
    return mats


def spectral_abscissa(sys: control.StateSpace) -> float:
    """Largest real part of the poles of a continuous-time system.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (a ``control.TransferFunction`` is converted).

    Returns
    -------
    float
        ``max Re(eig(A))``, rad/s; ``-inf`` for a static gain (no states).

    Raises
    ------
    DimensionError
        If ``sys`` is not a state space or transfer function, is discrete-time, or has
        non-finite entries.

    Examples
    --------
    >>> import control
    >>> round(spectral_abscissa(control.ss(control.tf([1], [1, 0.2, 1]))), 6)
    -0.1
    >>> spectral_abscissa(control.ss([], [], [], [[2.0]]))
    -inf
    """
    A = _matrices(sys)[0]
    if A.size == 0:
        return -np.inf
    return float(np.max(np.linalg.eigvals(A).real))


def is_stable(sys: control.StateSpace, *, margin: float = 0.0) -> bool:
    """Whether every pole of a continuous-time system has real part below ``-margin``.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (a ``control.TransferFunction`` is converted).
    margin : float, optional
        Required distance of the poles from the imaginary axis, rad/s (default 0:
        open left half plane; a pole on the axis is not stable).

    Returns
    -------
    bool
        ``spectral_abscissa(sys) < -margin``; True for a static gain.

    Raises
    ------
    DimensionError
        If ``sys`` is not a state space or transfer function, is discrete-time, or has
        non-finite entries.

    Examples
    --------
    >>> import control
    >>> G = control.ss(control.tf([1], [1, 0.2, 1]))      # poles at -0.1 +- 0.995j
    >>> is_stable(G), is_stable(G, margin=0.05), is_stable(G, margin=0.2)
    (True, True, False)
    """
    return spectral_abscissa(sys) < -margin


def _sigma_max(A, B, C, D, omega: float) -> float:
    if D.size == 0:
        return 0.0
    return float(np.linalg.norm(freqresp((A, B, C, D), [1j * omega])[0], 2))


def _sigma_grid(A, B, C, D, omegas: np.ndarray) -> np.ndarray:
    """Largest singular value of G(j w) on a grid (batched solves)."""
    return np.linalg.norm(freqresp((A, B, C, D), 1j * omegas), ord=2, axis=(1, 2))


def _polish(A, B, C, D, w_lo: float, w_hi: float, iters: int = 60) -> tuple[float, float]:
    """Golden-section search of sigma_max on [w_lo, w_hi] in log frequency."""
    if w_lo <= 0.0:
        w_lo = max(w_hi * 1e-6, 1e-12)
    a, b = np.log(w_lo), np.log(w_hi)
    r = (np.sqrt(5.0) - 1.0) / 2.0
    c, d = b - r * (b - a), a + r * (b - a)
    fc, fd = _sigma_max(A, B, C, D, np.exp(c)), _sigma_max(A, B, C, D, np.exp(d))
    for _ in range(iters):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - r * (b - a)
            fc = _sigma_max(A, B, C, D, np.exp(c))
        else:
            a, c, fc = c, d, fd
            d = a + r * (b - a)
            fd = _sigma_max(A, B, C, D, np.exp(d))
    return (fc, float(np.exp(c))) if fc >= fd else (fd, float(np.exp(d)))


def _imaginary_axis_frequencies(A, B, C, D, gamma: float, tol: float) -> np.ndarray:
    """Frequencies where sigma_max(G(jw)) may equal gamma, from the Hamiltonian's eigenvalues.

    The tolerance on the real part is loose on purpose: a frequency found in
    excess only costs an evaluation, a frequency missed would end the
    iteration early.
    """
    p, m = D.shape
    R = gamma**2 * np.eye(m) - D.T @ D
    S = gamma**2 * np.eye(p) - D @ D.T
    Rinv = np.linalg.inv(R)
    Sinv = np.linalg.inv(S)
    F = A + B @ Rinv @ D.T @ C
    H = np.block([
        [F, gamma * B @ Rinv @ B.T],
        [-gamma * C.T @ Sinv @ C, -F.T],
    ])
    eig = np.linalg.eigvals(H)
    scale = max(1.0, float(np.max(np.abs(eig))) if eig.size else 1.0)
    on_axis = eig[np.abs(eig.real) <= tol * scale]
    return np.sort(np.unique(np.abs(on_axis.imag)))


def peak_frequency(sys: control.StateSpace, *, rtol: float = 1e-10) -> tuple[float, float]:
    r"""H-infinity norm of a continuous-time system and the frequency where it is reached.

    A dense logarithmic grid spanning the poles gives a first lower bound,
    polished by a golden-section search; the Hamiltonian iteration of Boyd,
    Balakrishnan, Bruinsma and Steinbuch then raises it until the level
    ``(1 + 2 rtol)`` times the bound has no crossing left.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (a ``control.TransferFunction`` is converted).
    rtol : float, optional
        Relative accuracy of the norm (default 1e-10): the iteration stops when
        the level ``(1 + 2 rtol)`` times the lower bound crosses no singular value.

    Returns
    -------
    norm : float
        :math:`\sup_\omega \bar\sigma(G(j\omega))`, in the units of the outputs
        per unit of the inputs; ``inf`` if a pole has a real part ``>= 0``.
    frequency : float
        Frequency of the peak, rad/s: 0 for a peak at DC, ``inf`` when the
        feedthrough ``D`` gives the peak (and for a static gain), ``nan`` for an
        unstable system.

    Raises
    ------
    DimensionError
        If ``sys`` is not a state space or transfer function, is discrete-time, or has
        non-finite entries.

    References
    ----------
    S. Boyd, V. Balakrishnan, P. Kabamba (1989), "A bisection method for computing
    the H-infinity norm of a transfer matrix and related problems", Math. Control
    Signals Systems 2:207-219. N. A. Bruinsma, M. Steinbuch (1990), "A fast
    algorithm to compute the H-infinity norm of a transfer function matrix",
    Systems & Control Letters 14:287-293.

    Examples
    --------
    >>> import control
    >>> norm, w = peak_frequency(control.ss(control.tf([1], [1, 0.2, 1])))
    >>> round(norm, 6), round(w, 4)          # resonance at sqrt(1 - 2 zeta^2) rad/s
    (5.025189, 0.9899)
    """
    A, B, C, D = _matrices(sys)
    if A.shape[0] and spectral_abscissa(sys) >= 0.0:
        return np.inf, float("nan")
    d_norm = float(np.linalg.norm(D, 2)) if D.size else 0.0
    if A.shape[0] == 0 or B.size == 0 or C.size == 0:
        return d_norm, np.inf
    mags = np.abs(np.linalg.eigvals(A))
    mags = mags[mags > 0]
    lo = (mags.min() if mags.size else 1.0) / 100.0
    hi = (mags.max() if mags.size else 1.0) * 100.0
    grid = np.concatenate([[0.0], np.geomspace(lo, hi, 60 * max(1, int(np.log10(hi / lo))))])
    values = _sigma_grid(A, B, C, D, grid)
    k = int(np.argmax(values))
    lower, w_peak = float(values[k]), float(grid[k])
    if k > 0:
        val, w = _polish(A, B, C, D, grid[k - 1], grid[min(k + 1, grid.size - 1)])
        if val > lower:
            lower, w_peak = val, w
    if d_norm >= lower:
        lower, w_peak = d_norm, np.inf
    if lower == 0.0:
        return 0.0, 0.0
    for _ in range(100):
        gamma = (1.0 + 2.0 * rtol) * lower
        freqs = _imaginary_axis_frequencies(A, B, C, D, gamma, tol=1e-6)
        if freqs.size == 0:
            break
        edges = np.concatenate([freqs, [freqs[-1] * 1.5 + 1.0]]) if freqs.size == 1 else freqs
        improved = False
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            w = np.sqrt(a * b) if a > 0 else 0.5 * (a + b)
            value = _sigma_max(A, B, C, D, w)
            if value > lower * (1.0 + rtol):
                val, wp = _polish(A, B, C, D, a if a > 0 else b * 1e-3, b)
                lower, w_peak = (val, wp) if val > value else (value, w)
                improved = True
        if not improved:
            break
    return lower, float(w_peak)


def hinf_norm(sys: control.StateSpace, *, rtol: float = 1e-10) -> float:
    r"""H-infinity norm of a stable continuous-time system (inf if unstable).

    The norm of :func:`peak_frequency`, without the frequency.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (a ``control.TransferFunction`` is converted).
    rtol : float, optional
        Relative accuracy of the Hamiltonian iteration (default 1e-10).

    Returns
    -------
    float
        :math:`\sup_\omega \bar\sigma(G(j\omega))`, in the units of the outputs
        per unit of the inputs; ``inf`` if a pole has a real part ``>= 0``.

    Raises
    ------
    DimensionError
        If ``sys`` is not a state space or transfer function, is discrete-time, or has
        non-finite entries.

    References
    ----------
    Boyd, Balakrishnan & Kabamba (1989); Bruinsma & Steinbuch (1990) (see
    :func:`peak_frequency`).

    Examples
    --------
    >>> import control
    >>> round(hinf_norm(control.ss(control.tf([1], [1, 0.2, 1]))), 6)  # peak 1/(2 zeta sqrt(1-zeta^2))
    5.025189
    """
    return peak_frequency(sys, rtol=rtol)[0]


def h2_norm(sys: control.StateSpace) -> float:
    r"""H2 norm from the Gramians (inf if unstable or with feedthrough).

    Both Gramians are computed in coordinates balanced by a diagonal
    similarity; when ``trace(C Wc C^T)`` and ``trace(B^T Wo B)`` disagree (a
    stiff system, e.g. poles from 0.1 to 1e6 rad/s, makes the Lyapunov
    solutions inaccurate), the norm is computed instead by integrating
    ``||G(jw)||_F^2`` over frequency, so that no inaccurate value is returned.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (a ``control.TransferFunction`` is converted).

    Returns
    -------
    float
        :math:`\sqrt{\operatorname{trace}(C W_c C^T)}`, in output units per input
        unit times s^-1/2; ``inf`` with a feedthrough ``D`` above rounding (1e-14
        of ``max(1, ||B|| ||C||)``) or with a pole of real part ``>= 0``; 0 for a
        system without states or without inputs or outputs.

    Raises
    ------
    DimensionError
        If ``sys`` is not a state space or transfer function, is discrete-time, or has
        non-finite entries.

    Examples
    --------
    >>> import control
    >>> round(h2_norm(control.ss(control.tf([1], [1, 1]))), 6)  # sqrt(1/2)
    0.707107
    """
    A, B, C, D = _matrices(sys)
    # A feedthrough at the level of rounding (e.g. a controller feedthrough that
    # cancels the plant's, recovered in floating point) is zero, not infinite.
    scale = max(1.0, float(np.linalg.norm(C, 2) * np.linalg.norm(B, 2)) if C.size and B.size
                else 1.0)
    if D.size and float(np.max(np.abs(D))) > 1e-14 * scale:
        return np.inf
    if A.shape[0] == 0 or B.size == 0 or C.size == 0:
        return 0.0
    if spectral_abscissa(sys) >= 0.0:
        return np.inf
    _, (bal, _perm) = la.matrix_balance(A, permute=False, separate=True)
    Ab = A * (1.0 / bal)[:, None] * bal[None, :]
    Bb, Cb = B / bal[:, None], C * bal[None, :]
    with np.errstate(all="ignore"):
        Wc = la.solve_continuous_lyapunov(Ab, -Bb @ Bb.T)
        Wo = la.solve_continuous_lyapunov(Ab.T, -Cb.T @ Cb)
    vc, vo = float(np.trace(Cb @ Wc @ Cb.T)), float(np.trace(Bb.T @ Wo @ Bb))
    if vc > 0 and vo > 0 and abs(vc - vo) <= 1e-7 * max(vc, vo):
        return float(np.sqrt(0.5 * (vc + vo)))
    return _h2_by_frequency(Ab, Bb, Cb)


def _h2_by_frequency(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> float:
    """sqrt((1/pi) int_0^inf ||G(jw)||_F^2 dw) by adaptive quadrature in log frequency."""
    from scipy.integrate import quad

    n = A.shape[0]
    mags = np.abs(np.linalg.eigvals(A))
    w_lo, w_hi = max(float(mags.min()), 1e-12) * 1e-4, float(mags.max()) * 1e4
    eye = np.eye(n)

    def frob2(w: float) -> float:
        G = C @ np.linalg.solve(1j * w * eye - A, B)
        return float(np.real(np.vdot(G, G)))

    def integrand(x: float) -> float:
        w = np.exp(x)
        return frob2(w) * w

    points = sorted(set(np.log(np.clip(mags, w_lo * 10, w_hi / 10)).tolist()))
    edges = [np.log(w_lo)] + points + [np.log(w_hi)]
    G0 = C @ np.linalg.solve(-A, B)
    CB = C @ B
    tails = float(np.sum(np.abs(G0) ** 2)) * w_lo + float(np.sum(np.abs(CB) ** 2)) / w_hi
    total = 0.0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if b > a:
                total += quad(integrand, a, b, limit=200, epsrel=1e-10, epsabs=0.0)[0]
    if caught:
        # The adaptive quadrature was not sure of itself: cross-check with a dense
        # trapezoid and keep the larger value, so that a bound check stays on the safe side.
        x = np.linspace(edges[0], edges[-1], 200_001)
        w = np.exp(x)
        f = np.sum(np.abs(freqresp((A, B, C, np.zeros((C.shape[0], B.shape[1]))), 1j * w)) ** 2,
                   axis=(1, 2)) * w
        dense = float(np.trapezoid(f, x))
        total = max(total, dense)
    return float(np.sqrt(max(total + tails, 0.0) / np.pi))
