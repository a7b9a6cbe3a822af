"""The impedance-matching generalized plant (paper, Fig. 4 and eq. 9-10).

Inputs are ordered ``[w; u]`` with ``w = [phi_L, d, n]`` and ``u = omega_d``;
outputs ``[z_inf; z_2; y]`` with ``z_inf = W_e e``, ``z_2 = W_u omega_d`` and
``y = [tau_L, e]``, where ``e = tau_d - tau_L`` and
``tau_d = -P_d W_phi phi_L``. This is the convention of MATLAB's ``h2hinfsyn``.
"""

from __future__ import annotations

import control
import numpy as np

from ..errors import InvalidParameterError
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import sea_state_space
from ..model.reference import shaped_reference
from ..model.weights import Weights
from ..synthesis.plant import GeneralizedPlant, PlantBlocks

__all__ = ["GeneralizedPlant", "PlantBlocks", "build_impedance_plant"]


class _Assembly:
    """Builds a state space block by block in topological order (no algebraic loops).

    A signal is a pair (C, D): a row over the states so far and a row over the
    external inputs; rows are padded with zeros as states are added.
    """

    def __init__(self, n_inputs: int):
        self.A = np.zeros((0, 0))
        self.B = np.zeros((0, n_inputs))
        self.n_inputs = n_inputs

    def _pad(self, sig: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        C, D = sig
        n = self.A.shape[0]
        return np.hstack([C, np.zeros((C.shape[0], n - C.shape[1]))]), D

    def external(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        D = np.zeros((1, self.n_inputs))
        D[0, index] = 1.0
        return np.zeros((1, self.A.shape[0])), D

    def add(self, sys: control.StateSpace, inputs: list[tuple[np.ndarray, np.ndarray]]):
        Cin, Din = (np.vstack(parts) for parts in zip(*(self._pad(s) for s in inputs),
                                                       strict=True))
        As, Bs, Cs, Ds = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        n_old, k = self.A.shape[0], As.shape[0]
        A = np.zeros((n_old + k, n_old + k))
        A[:n_old, :n_old] = self.A
        A[n_old:, :n_old] = Bs @ Cin
        A[n_old:, n_old:] = As
        self.A = A
        self.B = np.vstack([self.B, Bs @ Din])
        C_out = np.hstack([Ds @ Cin, Cs])
        D_out = Ds @ Din
        return [(C_out[i:i + 1], D_out[i:i + 1]) for i in range(C_out.shape[0])]

    def combine(self, terms: list[tuple[float, tuple[np.ndarray, np.ndarray]]]):
        C = np.zeros((1, self.A.shape[0]))
        D = np.zeros((1, self.n_inputs))
        for gain, sig in terms:
            Cs, Ds = self._pad(sig)
            C, D = C + gain * Cs, D + gain * Ds
        return C, D



def build_impedance_plant(params: SEAParameters, target: ImpedanceTarget,
                          weights: Weights | None = None) -> GeneralizedPlant:
    """Build the paper's impedance-matching generalized plant.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        Desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    weights : Weights, optional
        Defaults to :meth:`Weights.for_actuator` for this actuator and target.

    Returns
    -------
    GeneralizedPlant
        Inputs ``[phi_L, d, n, omega_d]``, outputs ``[z_e, z_u, tau_L, e]``;
        each entry of its transfer matrix equals the paper's eq. (10). The
        partition is ``n_w = 3``, ``n_u = 1``, ``n_zinf = 1``, ``n_z2 = 1``,
        ``n_y = 2``; ``metadata`` holds the actuator, target and weights.

    Raises
    ------
    InvalidParameterError
        If ``params``, ``target`` or ``weights`` is of the wrong type.

    References
    ----------
    Yu and Zou (2017), Fig. 4, eq. (9)-(10).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> P = build_impedance_plant(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> P.sys.input_labels, P.sys.output_labels
    (['phi_L', 'd', 'n', 'omega_d'], ['z_e', 'z_u', 'tau_L', 'e'])
    >>> P.sys.nstates   # the SEA's 3 and W_e's 1 (W_phi = 1 for a stiffness)
    4
    """
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    if weights is None:
        weights = Weights.for_actuator(params, target)
    if not isinstance(weights, Weights):
        raise InvalidParameterError(f"weights must be a Weights value, got {type(weights).__name__}.")

    asm = _Assembly(n_inputs=4)  # phi_L, d, n, omega_d
    phi_L, d, n, u = (asm.external(i) for i in range(4))
    phi_f, pd_phi = asm.add(shaped_reference(target, weights.W_phi), [phi_L])
    (d_f,) = asm.add(weights.W_d, [d])
    (n_f,) = asm.add(weights.W_n, [n])
    v = asm.combine([(1.0, u), (1.0, d_f)])
    phi_s = asm.combine([(1.0, phi_f), (-1.0, n_f)])
    tau_L, _omega_A, _phi_A = asm.add(sea_state_space(params), [v, phi_s])
    e = asm.combine([(-1.0, pd_phi), (-1.0, tau_L)])
    (z_e,) = asm.add(weights.W_e, [e])
    (z_u,) = asm.add(weights.W_u, [u])
    outputs = [asm._pad(s) for s in (z_e, z_u, tau_L, e)]
    C = np.vstack([c for c, _ in outputs])
    D = np.vstack([dd for _, dd in outputs])
    sys = control.ss(asm.A, asm.B, C, D, inputs=["phi_L", "d", "n", "omega_d"],
                     outputs=["z_e", "z_u", "tau_L", "e"], name="impedance_plant")
    return GeneralizedPlant(sys=sys, n_w=3, n_u=1, n_zinf=1, n_z2=1, n_y=2,
                            metadata={"params": params, "target": target, "weights": weights})
