"""LMI formulation of H-infinity, H2 and mixed output-feedback synthesis.

The change of variables of Scherer, Gahinet and Chilali (1997) turns the
closed-loop matrix inequalities into LMIs in ``(X, Y, Ahat, Bhat, Chat, Dhat)``
sharing one Lyapunov matrix (the common-Lyapunov mixed problem of Scherer
1995). With ``v`` those variables::

    A(v) = [[A X + Bu Chat, A + Bu Dhat Cy], [Ahat, Y A + Bhat Cy]]
    B(v) = [[Bw + Bu Dhat Dyw], [Y Bw + Bhat Dyw]]
    C(v) = [C X + Dzu Chat, C + Dzu Dhat Cy],   D(v) = Dzw + Dzu Dhat Dyw
    X(v) = [[X, I], [I, Y]]

The constraints, H-infinity and H2::

    ||T_inf|| < gamma:   [[He A(v), B(v), Cinf(v)^T], [*, -gamma I, D1(v)^T],
                          [*, *, -gamma I]] < 0
    ||T_2||_2^2 < nu:    [[He A(v), B(v)], [*, -I]] < 0,
                         [[X(v), Ch2(v)^T], [*, Q]] > 0,  trace Q < nu,  D2(v) = 0

References
----------
C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via
LMI optimization", IEEE TAC 42(7), 1997, Section IV and eq. (27)-(29).
C. Scherer, "Mixed H2/H-infinity control", in Trends in Control, Springer 1995.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.linalg as la

from ..errors import SolverError

__all__ = ["LMIData", "LMISolution", "solve_lmi", "recover_controller", "balancing_transform"]

_GOOD = ("optimal",)
_INACCURATE = ("optimal_inaccurate",)
_INFEASIBLE = ("infeasible", "infeasible_inaccurate")


@dataclass(frozen=True)
class LMIData:
    """Plant blocks in the coordinates the LMI is solved in (no D_yu).

    The blocks of :class:`~sea_impedance.synthesis.PlantBlocks` after the scalings
    of :func:`~sea_impedance.synthesis.scaling.scaled_data` (dimensionless, scaled
    units), without ``D_yu``, which is shifted out of the loop and restored on the
    controller (:func:`~sea_impedance.synthesis.scaling.unscale_controller`).

    Attributes
    ----------
    A : numpy.ndarray
        State matrix, ``(n, n)``.
    Bw, Bu : numpy.ndarray
        Input matrices of ``w`` and ``u``, ``(n, n_w)`` and ``(n, n_u)``.
    Cinf, Dinf_w, Dinf_u : numpy.ndarray
        ``z_inf`` from ``x``, ``w`` and ``u`` (``n_zinf`` rows; none for a pure H2
        problem).
    Ch2, Dh2_w, Dh2_u : numpy.ndarray
        ``z_2`` from ``x``, ``w`` and ``u`` (``n_z2`` rows; none for a pure
        H-infinity problem).
    Cy, Dyw : numpy.ndarray
        ``y`` from ``x`` and ``w``, ``(n_y, n)`` and ``(n_y, n_w)``.
    dk_offset : numpy.ndarray
        ``d0`` of the admissible controller feedthroughs
        ``vec(D_k) = d0 + N theta`` (column-major), ``(n_u * n_y,)``.
    dk_basis : numpy.ndarray
        ``N``, ``(n_u * n_y, k)``; the identity when every ``D_k`` is admissible.

    See Also
    --------
    sea_impedance.synthesis.pipeline.admissible_feedthroughs : ``d0`` and ``N``.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> b = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> data = LMIData(*b[:11], dk_offset=np.zeros(1), dk_basis=np.eye(1))   # any D_k
    >>> data.sizes                           # n, n_w, n_u, n_zinf, n_z2, n_y
    (1, 2, 1, 2, 0, 1)
    """

    A: np.ndarray
    Bw: np.ndarray
    Bu: np.ndarray
    Cinf: np.ndarray
    Dinf_w: np.ndarray
    Dinf_u: np.ndarray
    Ch2: np.ndarray
    Dh2_w: np.ndarray
    Dh2_u: np.ndarray
    Cy: np.ndarray
    Dyw: np.ndarray
    dk_offset: np.ndarray      # vec(Dhat) = dk_offset + dk_basis @ theta (column-major)
    dk_basis: np.ndarray

    @property
    def sizes(self) -> tuple[int, int, int, int, int, int]:
        """``(n, n_w, n_u, n_zinf, n_z2, n_y)``."""
        return (self.A.shape[0], self.Bw.shape[1], self.Bu.shape[1], self.Cinf.shape[0],
                self.Ch2.shape[0], self.Cy.shape[0])

    def transformed(self, T: np.ndarray) -> LMIData:
        """The same plant in state coordinates x = T x_new.

        Parameters
        ----------
        T : numpy.ndarray
            Invertible state transformation, ``(n, n)``.

        Returns
        -------
        LMIData
            ``A = T^-1 A T``, ``Bw = T^-1 Bw``, ``Bu = T^-1 Bu``, ``C = C T`` for
            ``Cinf``, ``Ch2`` and ``Cy``; the feedthroughs unchanged.
        """
        Ti = np.linalg.inv(T)
        return LMIData(A=Ti @ self.A @ T, Bw=Ti @ self.Bw, Bu=Ti @ self.Bu, Cinf=self.Cinf @ T,
                       Dinf_w=self.Dinf_w, Dinf_u=self.Dinf_u, Ch2=self.Ch2 @ T,
                       Dh2_w=self.Dh2_w, Dh2_u=self.Dh2_u,
                       Cy=self.Cy @ T, Dyw=self.Dyw, dk_offset=self.dk_offset,
                       dk_basis=self.dk_basis)


@dataclass(frozen=True)
class LMISolution:
    """The variables of one LMI solve, in the data's scaled coordinates.

    The change of variables of Scherer, Gahinet & Chilali (1997):
    :func:`recover_controller` maps them back to the controller.

    Attributes
    ----------
    X, Y : numpy.ndarray
        The two symmetric Lyapunov blocks, ``(n, n)``.
    Ahat, Bhat, Chat, Dhat : numpy.ndarray
        The transformed controller variables, ``(n, n)``, ``(n, n_y)``,
        ``(n_u, n)``, ``(n_u, n_y)`` (``Dhat`` is the controller feedthrough
        ``D_k``).
    gamma : float or None
        H-infinity bound, scaled units; None without an H-infinity channel or
        after a failed solve.
    nu : float or None
        H2 bound squared, scaled units; None without an H2 channel or after a
        failed solve.
    status : str
        CVXPY's status (``"optimal"``, ``"optimal_inaccurate"``, ``"infeasible"``,
        ...; ``"solver_error"`` for a breakdown). Unless ``"optimal"`` or
        ``"optimal_inaccurate"``, every matrix is zero.
    iterations : int
        Interior-point iterations (-1 when unknown).
    solve_time, setup_time : float
        Time of the solve and of loading the data, s.

    References
    ----------
    C. Scherer, P. Gahinet, M. Chilali (1997), "Multiobjective output-feedback
    control via LMI optimization", IEEE TAC 42(7):896-911, Section IV.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> b = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> data = LMIData(*b[:11], dk_offset=np.zeros(1), dk_basis=np.eye(1))   # any D_k
    >>> sol = solve_lmi(data, hinf=True, h2=False, gamma=None, nu=None, objective="gamma",
    ...                 bound=None)
    >>> sol.status, round(sol.gamma, 4), sol.nu
    ('optimal', 0.7321, None)
    """

    X: np.ndarray
    Y: np.ndarray
    Ahat: np.ndarray
    Bhat: np.ndarray
    Chat: np.ndarray
    Dhat: np.ndarray
    gamma: float | None
    nu: float | None
    status: str
    iterations: int
    solve_time: float
    setup_time: float


class _Template:
    """A parametrized (DPP) cvxpy problem for one structure of LMI problem.

    cvxpy compiles a parametrized problem once and then only maps new
    parameter values to solver data, so the repeated solves of a synthesis
    (and repeated designs of plants of the same size) skip the costly
    canonicalization. The plant data enter as parameters; products of plant
    matrices with the controller feedthrough are precomputed in numpy so that
    every product in the problem is parameter times variable.
    """

    def __init__(self, sizes: tuple[int, ...], nfree: int, hinf: bool, h2: bool,
                 objective: str, gamma_fixed: bool, nu_fixed: bool, bounded: bool):
        n, nw, nu_, n1, n2, ny = sizes
        P: dict[str, cp.Parameter] = {}
        self.params = P

        def par(name: str, shape: tuple[int, ...]) -> cp.Parameter:
            P[name] = cp.Parameter(shape, name=name)
            return P[name]

        self.X = cp.Variable((n, n), symmetric=True, name="X")
        self.Y = cp.Variable((n, n), symmetric=True, name="Y")
        self.Ah = cp.Variable((n, n), name="Ahat")
        self.Bh = cp.Variable((n, ny), name="Bhat")
        self.Ch = cp.Variable((nu_, n), name="Chat")
        self.theta = cp.Variable(nfree, name="theta") if nfree else None
        X, Y, Ah, Bh, Ch, th = self.X, self.Y, self.Ah, self.Bh, self.Ch, self.theta
        A, Bw, Bu = par("A", (n, n)), par("Bw", (n, nw)), par("Bu", (n, nu_))
        Cy, Dyw = par("Cy", (ny, n)), par("Dyw", (ny, nw))

        def affine(name: str, shape: tuple[int, int]) -> cp.Expression:
            """const + sum_i theta_i coef_i: a matrix affine in the free part of D_k."""
            expr = par(name, shape)
            for i in range(nfree):
                assert th is not None
                expr = expr + th[i] * par(f"{name}_{i}", shape)
            return expr

        A12 = affine("A12", (n, n))        # A + Bu Dk Cy
        Bcl = affine("Bcl", (n, nw))       # Bw + Bu Dk Dyw
        Av = cp.bmat([[A @ X + Bu @ Ch, A12], [Ah, Y @ A + Bh @ Cy]])
        HeA = Av + Av.T
        Bv = cp.vstack([Bcl, Y @ Bw + Bh @ Dyw])
        In = np.eye(n)
        Xv = cp.bmat([[X, In], [In, Y]])
        self.g = par("gamma", ()) if gamma_fixed else cp.Variable(name="gamma")
        self.v = par("nu", ()) if nu_fixed else cp.Variable(name="nu")
        margin = par("margin", ())
        cons = []
        if hinf:
            Cinf, Dinf_u = par("Cinf", (n1, n)), par("Dinf_u", (n1, nu_))
            C1v = cp.hstack([Cinf @ X + Dinf_u @ Ch, affine("C1c", (n1, n))])
            D1v = affine("D1c", (n1, nw))
            M = cp.bmat([[HeA, Bv, C1v.T], [Bv.T, -self.g * np.eye(nw), D1v.T],
                         [C1v, D1v, -self.g * np.eye(n1)]])
            cons.append(M << -margin * np.eye(2 * n + nw + n1))
        if h2:
            Ch2, Dh2_u = par("Ch2", (n2, n)), par("Dh2_u", (n2, nu_))
            Q = cp.Variable((n2, n2), symmetric=True, name="Q")
            C2v = cp.hstack([Ch2 @ X + Dh2_u @ Ch, affine("C2c", (n2, n))])
            cons += [cp.bmat([[HeA, Bv], [Bv.T, -np.eye(nw)]]) << -margin * np.eye(2 * n + nw),
                     cp.bmat([[Xv, C2v.T], [C2v, Q]]) >> margin * np.eye(2 * n + n2),
                     cp.trace(Q) <= self.v]
        else:
            cons.append(Xv >> margin * np.eye(2 * n))
        if bounded:
            cons.append(cp.trace(X) + cp.trace(Y) <= par("bound", ()))
        if objective == "gamma":
            self.problem = cp.Problem(cp.Minimize(self.g), cons)
        elif objective == "nu":
            self.problem = cp.Problem(cp.Minimize(self.v), cons)
        elif objective == "center":
            t = cp.Variable(name="t")
            cons.append(Xv >> t * np.eye(2 * n))
            self.problem = cp.Problem(cp.Maximize(t), cons)
        else:  # pragma: no cover - internal misuse
            raise ValueError(f"unknown objective {objective!r}")

    def set(self, data: LMIData, gamma: float | None, nu: float | None, bound: float | None,
            margin: float) -> np.ndarray:
        """Load the plant data; return the constant part of D_k (nu x ny)."""
        n, nw, nu_, n1, n2, ny = data.sizes
        Dk0 = data.dk_offset.reshape((nu_, ny), order="F")
        basis = [data.dk_basis[:, i].reshape((nu_, ny), order="F")
                 for i in range(data.dk_basis.shape[1])]
        values = {"A": data.A, "Bw": data.Bw, "Bu": data.Bu, "Cy": data.Cy, "Dyw": data.Dyw,
                  "Cinf": data.Cinf, "Dinf_u": data.Dinf_u, "Ch2": data.Ch2, "Dh2_u": data.Dh2_u,
                  "gamma": gamma, "nu": nu, "bound": None if bound is None else 2 * n * bound,
                  "margin": margin}

        def affine(name: str, const: np.ndarray, left: np.ndarray, right: np.ndarray) -> None:
            values[name] = const + left @ Dk0 @ right
            for i, Ni in enumerate(basis):
                values[f"{name}_{i}"] = left @ Ni @ right

        affine("A12", data.A, data.Bu, data.Cy)
        affine("Bcl", data.Bw, data.Bu, data.Dyw)
        affine("C1c", data.Cinf, data.Dinf_u, data.Cy)
        affine("D1c", data.Dinf_w, data.Dinf_u, data.Dyw)
        affine("C2c", data.Ch2, data.Dh2_u, data.Cy)
        for name, param in self.params.items():
            param.value = values[name]
        return Dk0

    def dk_value(self, Dk0: np.ndarray, data: LMIData) -> np.ndarray:
        if self.theta is None:
            return Dk0
        nu_, ny = Dk0.shape
        theta = _value(self.theta)
        return Dk0 + sum(theta[i] * data.dk_basis[:, i].reshape((nu_, ny), order="F")
                         for i in range(theta.size))


_TEMPLATES: dict[tuple, _Template] = {}
_MAX_TEMPLATES = 64


def _template(data: LMIData, hinf: bool, h2: bool, objective: str, gamma_fixed: bool,
              nu_fixed: bool, bounded: bool) -> _Template:
    key = (data.sizes, data.dk_basis.shape[1], hinf, h2, objective, gamma_fixed, nu_fixed,
           bounded)
    template = _TEMPLATES.get(key)
    if template is None:
        if len(_TEMPLATES) >= _MAX_TEMPLATES:
            _TEMPLATES.pop(next(iter(_TEMPLATES)))
        template = _TEMPLATES[key] = _Template(data.sizes, data.dk_basis.shape[1], hinf, h2,
                                               objective, gamma_fixed, nu_fixed, bounded)
    return template


def solve_lmi(data: LMIData, *, hinf: bool, h2: bool, gamma: float | None, nu: float | None,
              objective: str, bound: float | None, margin: float = 1e-7,
              solver: str = "CLARABEL") -> LMISolution:
    """Solve one LMI problem.

    The problem is a parametrized CVXPY problem, compiled once per structure
    (sizes, constraints, objective) and cached, so that repeated solves only load
    new data.

    Parameters
    ----------
    data : LMIData
        The plant in the coordinates of the solve.
    hinf, h2 : bool
        Which constraints to impose.
    gamma, nu : float or None
        Fixed bounds, scaled units (``nu`` is the H2 bound squared); ``None`` makes
        the bound a variable.
    objective : {"gamma", "nu", "center"}
        Minimize gamma, minimize nu (= H2 bound squared), or, with both bounds
        fixed, maximize the distance of X(v) from singularity (which keeps
        the recovered controller well conditioned).
    bound : float or None
        Upper bound on the mean eigenvalue of X and Y,
        ``trace X + trace Y <= 2 n bound`` (needed by "center", which would
        otherwise be unbounded); None for no bound.
    margin : float, optional
        Strictness margin of the inequalities (default 1e-7).
    solver : str, optional
        CVXPY conic solver (default ``"CLARABEL"``).

    Returns
    -------
    LMISolution
        The variables and status; a failed or infeasible solve is reported by its
        status (zero matrices), not raised.

    Raises
    ------
    ValueError
        If ``objective`` is not one of the three.

    References
    ----------
    Scherer, Gahinet & Chilali (1997), IEEE TAC 42(7), Section IV (the LMIs of
    the module docstring); C. Scherer (1995), "Mixed H2/H-infinity control", in
    *Trends in Control*, Springer (the common Lyapunov matrix).

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> b = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> data = LMIData(*b[:11], dk_offset=np.zeros(1), dk_basis=np.eye(1))   # any D_k
    >>> sol = solve_lmi(data, hinf=True, h2=False, gamma=None, nu=None, objective="gamma",
    ...                 bound=None)
    >>> sol.status, round(sol.gamma, 4)       # the optimal H-infinity level
    ('optimal', 0.7321)
    """
    t0 = time.perf_counter()
    n, nw, nu_, n1, n2, ny = data.sizes
    tpl = _template(data, hinf, h2, objective, gamma is not None, nu is not None,
                    bound is not None)
    Dk0 = tpl.set(data, gamma, nu, bound, margin)
    problem = tpl.problem
    t1 = time.perf_counter()
    status_override = None
    try:
        with warnings.catch_warnings():
            # An "inaccurate" status is acceptable here: every controller is verified
            # independently of the solver before it is returned.
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=solver)
    except cp.error.SolverError:
        # A numerical breakdown of the solver: reported as a status so that the
        # caller can retry in other coordinates.
        status_override = "solver_error"
    t2 = time.perf_counter()
    status = status_override or str(problem.status)
    stats = problem.solver_stats if status_override is None else None
    iters = int(stats.num_iters) if stats is not None and stats.num_iters is not None else -1
    if status not in _GOOD + _INACCURATE:
        return LMISolution(X=np.zeros((n, n)), Y=np.zeros((n, n)), Ahat=np.zeros((n, n)),
                           Bhat=np.zeros((n, ny)), Chat=np.zeros((nu_, n)),
                           Dhat=np.zeros((nu_, ny)), gamma=None, nu=None, status=status,
                           iterations=iters, solve_time=t2 - t1, setup_time=t1 - t0)
    # A bound is read back only for the channels that are constrained.
    g = gamma if (gamma is not None or not hinf) else float(_value(tpl.g))
    v = nu if (nu is not None or not h2) else float(_value(tpl.v))
    return LMISolution(
        X=_sym(_value(tpl.X)), Y=_sym(_value(tpl.Y)), Ahat=_value(tpl.Ah), Bhat=_value(tpl.Bh),
        Chat=_value(tpl.Ch), Dhat=tpl.dk_value(Dk0, data),
        gamma=g if hinf else None, nu=v if h2 else None,
        status=status, iterations=iters, solve_time=t2 - t1, setup_time=t1 - t0)


def _value(v: cp.Variable | cp.Parameter) -> np.ndarray:
    if v.value is None:  # pragma: no cover - only after a failed solve
        raise SolverError(f"the LMI solver returned no value for {v.name()}.")
    return np.asarray(v.value, dtype=float)


def _sym(M: np.ndarray) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    return 0.5 * (M + M.T)


def balancing_transform(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """T with T^-1 X T^-T = T^T Y T = diagonal (both equal), for X, Y > 0.

    In the new coordinates ``x = T x_new`` both Lyapunov blocks become
    ``Sigma = diag(sqrt(eig(X Y)))`` (ascending). Eigenvalues are clipped at a tiny
    fraction of the largest, so nearly singular blocks give a finite ``T``.

    Parameters
    ----------
    X, Y : numpy.ndarray
        Symmetric positive definite matrices, ``(n, n)``.

    Returns
    -------
    numpy.ndarray
        The transformation ``T``, ``(n, n)``.

    Examples
    --------
    >>> import numpy as np
    >>> X, Y = np.diag([4.0, 1.0]), np.diag([1.0, 9.0])
    >>> T = balancing_transform(X, Y)
    >>> Ti = np.linalg.inv(T)
    >>> np.round(Ti @ X @ Ti.T, 6), np.round(T.T @ Y @ T, 6)
    (array([[2., 0.],
           [0., 3.]]), array([[2., 0.],
           [0., 3.]]))
    """
    wx, Ux = np.linalg.eigh(X)
    wx = np.clip(wx, 1e-12 * max(wx.max(), 1e-300), None)
    L = Ux * np.sqrt(wx)                      # X = L L^T
    S2, U = np.linalg.eigh(L.T @ Y @ L)       # = U diag(S2) U^T
    S2 = np.clip(S2, 1e-24 * max(S2.max(), 1e-300), None)
    return L @ U / (S2 ** 0.25)


def recover_controller(data: LMIData, sol: LMISolution):
    """Controller matrices (Ak, Bk, Ck, Dk) from the LMI variables.

    Uses M N^T = I - X Y factored by an SVD so that both factors share the
    conditioning of I - X Y, then inverts the change of variables:
    ``Dk = Dhat``, ``Ck = (Chat - Dk Cy X) M^-T``, ``Bk = N^-1 (Bhat - Y Bu Dk)``,
    ``Ak = N^-1 (Ahat - Y (A + Bu Dk Cy) X - N Bk Cy X - Y Bu Ck M^T) M^-T``.

    Parameters
    ----------
    data : LMIData
        The plant the LMI was solved for.
    sol : LMISolution
        A successful solve of ``data``.

    Returns
    -------
    Ak, Bk, Ck, Dk : numpy.ndarray
        The controller in the scaled coordinates of ``data`` (order ``n``,
        without ``D_yu``): ``(n, n)``, ``(n, n_y)``, ``(n_u, n)``, ``(n_u, n_y)``.

    Raises
    ------
    SolverError
        If ``I - X Y`` is singular to working precision (smallest singular value at
        most 1e-14 of ``max(1, largest)``), as at an optimum on the boundary.

    References
    ----------
    Scherer, Gahinet & Chilali (1997), IEEE TAC 42(7), Section IV.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> b = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> data = LMIData(*b[:11], dk_offset=np.zeros(1), dk_basis=np.eye(1))   # any D_k
    >>> sol = solve_lmi(data, hinf=True, h2=False, gamma=0.8, nu=None, objective="center",
    ...                 bound=10.0)
    >>> Ak, Bk, Ck, Dk = recover_controller(data, sol)
    >>> from sea_impedance.synthesis import closed_loop, hinf_norm
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> hinf_norm(closed_loop(gp, control.ss(Ak, Bk, Ck, Dk))) < 0.8
    True
    """
    A, Bu, Cy = data.A, data.Bu, data.Cy
    X, Y = sol.X, sol.Y
    n = A.shape[0]
    U, s, Vt = la.svd(np.eye(n) - X @ Y)
    if s[-1] <= 1e-14 * max(1.0, s[0]):
        raise SolverError(
            "controller recovery failed: I - XY is singular to working precision "
            f"(singular values from {s[0]:.3g} down to {s[-1]:.3g})."
        )
    root = np.sqrt(s)
    M = U * root
    N = Vt.T * root
    Dk = sol.Dhat
    Ck = la.solve(M, (sol.Chat - Dk @ Cy @ X).T).T          # (Chat - Dk Cy X) M^-T
    Bk = la.solve(N, sol.Bhat - Y @ Bu @ Dk)                 # N^-1 (Bhat - Y Bu Dk)
    inner = sol.Ahat - Y @ (A + Bu @ Dk @ Cy) @ X - N @ Bk @ Cy @ X - Y @ Bu @ Ck @ M.T
    Ak = la.solve(M, la.solve(N, inner).T).T                 # N^-1 inner M^-T
    return Ak, Bk, Ck, Dk
