"""The impedance-matching generalized plant (paper, Fig. 4 and eq. 9-10).

Inputs are ordered ``[w; u]`` with ``w = [phi_L, d, n]`` and ``u = omega_d``;
outputs ``[z_inf; z_2; y]`` with ``z_inf = W_e e``, ``z_2 = W_u omega_d`` and
``y = [tau_L, e]``, where ``e = tau_d - tau_L`` and
``tau_d = -P_d W_phi phi_L``. This is the convention of MATLAB's ``h2hinfsyn``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import control
import numpy as np

from .errors import DimensionError, InvalidParameterError
from .parameters import ImpedanceTarget, SEAParameters
from .plant import sea_state_space
from .reference import shaped_reference
from .weights import Weights

__all__ = ["GeneralizedPlant", "PlantBlocks", "build_impedance_plant"]


class PlantBlocks(NamedTuple):
    """State-space blocks of a generalized plant ``[w; u] -> [z_inf; z_2; y]``.

    Each block is named by its output and input channel, so that nothing reads
    as the textbook two-port ``[z; y]`` (where ``C2``, ``D21`` belong to ``y``):
    ``Cinf, Dinf_w, Dinf_u`` give ``z_inf``, ``Ch2, Dh2_w, Dh2_u`` give ``z_2``
    and ``Cy, Dyw, Dyu`` give ``y``.
    """

    A: np.ndarray
    Bw: np.ndarray       # x' from w
    Bu: np.ndarray       # x' from u
    Cinf: np.ndarray     # z_inf from x
    Dinf_w: np.ndarray   # z_inf from w
    Dinf_u: np.ndarray   # z_inf from u
    Ch2: np.ndarray      # z_2 from x
    Dh2_w: np.ndarray    # z_2 from w
    Dh2_u: np.ndarray    # z_2 from u
    Cy: np.ndarray       # y from x
    Dyw: np.ndarray      # y from w
    Dyu: np.ndarray      # y from u


@dataclass(frozen=True)
class GeneralizedPlant:
    """A state space with named partitions ``[w; u] -> [z_inf; z_2; y]``.

    Attributes
    ----------
    sys : control.StateSpace
        The plant; its signal names are those of the partitions.
    n_w, n_u, n_zinf, n_z2, n_y : int
        Partition sizes. ``n_z2 = 0`` for a pure H-infinity problem and
        ``n_zinf = 0`` for a pure H2 problem.
    """

    sys: control.StateSpace
    n_w: int
    n_u: int
    n_zinf: int
    n_z2: int
    n_y: int
    metadata: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.sys, control.StateSpace):
            raise DimensionError(
                f"GeneralizedPlant.sys must be a control.StateSpace, got {type(self.sys).__name__}."
            )
        if not self.sys.isctime():
            raise DimensionError("the generalized plant must be continuous-time (dt=0).")
        for name in ("n_w", "n_u", "n_zinf", "n_z2", "n_y"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
                raise DimensionError(f"{name} must be a non-negative integer, got {value!r}.")
        if self.n_u < 1 or self.n_y < 1:
            raise DimensionError(
                f"a generalized plant needs at least one control and one measurement, "
                f"got n_u={self.n_u}, n_y={self.n_y}."
            )
        if self.n_w + self.n_u != self.sys.ninputs:
            raise DimensionError(
                f"n_w + n_u = {self.n_w} + {self.n_u} does not match the plant's "
                f"{self.sys.ninputs} inputs; inputs must be ordered [w; u]."
            )
        if self.n_zinf + self.n_z2 + self.n_y != self.sys.noutputs:
            raise DimensionError(
                f"n_zinf + n_z2 + n_y = {self.n_zinf} + {self.n_z2} + {self.n_y} does not match "
                f"the plant's {self.sys.noutputs} outputs; outputs must be ordered [z_inf; z_2; y]."
            )
        for m in (self.sys.A, self.sys.B, self.sys.C, self.sys.D):
            if not np.all(np.isfinite(np.asarray(m, dtype=float))):
                raise DimensionError("the generalized plant has non-finite entries (NaN or inf).")

    @classmethod
    def from_statespace(cls, sys: control.StateSpace, *, n_meas: int, n_ctrl: int,
                        n_z2: int = 0) -> GeneralizedPlant:
        """Wrap a plant given in the ``h2hinfsyn`` convention (sizes from the end)."""
        if not isinstance(sys, control.StateSpace):
            raise DimensionError(f"expected a control.StateSpace plant, got {type(sys).__name__}.")
        for name, value in (("n_meas", n_meas), ("n_ctrl", n_ctrl), ("n_z2", n_z2)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
                raise DimensionError(f"{name} must be a non-negative integer, got {value!r}.")
        if n_ctrl >= sys.ninputs:
            raise DimensionError(
                f"n_ctrl={n_ctrl} leaves no disturbance input: the plant has {sys.ninputs} inputs."
            )
        if n_meas + n_z2 >= sys.noutputs and n_z2 == 0:
            raise DimensionError(
                f"n_meas={n_meas} leaves no performance output: the plant has {sys.noutputs} outputs."
            )
        n_zinf = sys.noutputs - n_meas - n_z2
        if n_zinf < 0:
            raise DimensionError(
                f"n_meas + n_z2 = {n_meas + n_z2} exceeds the plant's {sys.noutputs} outputs."
            )
        return cls(sys=sys, n_w=sys.ninputs - n_ctrl, n_u=n_ctrl, n_zinf=n_zinf, n_z2=n_z2,
                   n_y=n_meas)

    @property
    def nstates(self) -> int:
        return int(self.sys.nstates)

    def blocks(self) -> PlantBlocks:
        A, B, C, D = (np.asarray(m, dtype=float) for m in (self.sys.A, self.sys.B, self.sys.C,
                                                            self.sys.D))
        w, z1, z2 = self.n_w, self.n_zinf, self.n_zinf + self.n_z2
        return PlantBlocks(A=A, Bw=B[:, :w], Bu=B[:, w:], Cinf=C[:z1], Dinf_w=D[:z1, :w],
                           Dinf_u=D[:z1, w:], Ch2=C[z1:z2], Dh2_w=D[z1:z2, :w], Dh2_u=D[z1:z2, w:],
                           Cy=C[z2:], Dyw=D[z2:, :w], Dyu=D[z2:, w:])

    @property
    def input_names(self) -> list[str]:
        return list(self.sys.input_labels)

    @property
    def output_names(self) -> list[str]:
        return list(self.sys.output_labels)

    def measurement_names(self) -> list[str]:
        return self.output_names[self.n_zinf + self.n_z2:]

    def control_names(self) -> list[str]:
        return self.input_names[self.n_w:]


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
        Desired impedance P_d = M_d s^2 + B_d s + K_d.
    weights : Weights, optional
        Defaults to :meth:`Weights.paper` for this target.

    Returns
    -------
    GeneralizedPlant
        Inputs ``[phi_L, d, n, omega_d]``, outputs ``[z_e, z_u, tau_L, e]``;
        each entry of its transfer matrix equals the paper's eq. (10).

    References
    ----------
    Yu and Zou (2017), Fig. 4, eq. (9)-(10).
    """
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    if weights is None:
        weights = Weights.paper(params, target)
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
