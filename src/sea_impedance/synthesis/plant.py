"""The generalized plant of an output-feedback synthesis, ``[w; u] -> [z_inf; z_2; y]``.

A generic container (MATLAB ``h2hinfsyn``'s ordering): the inputs are the
disturbances ``w`` followed by the controls ``u``; the outputs the H-infinity
channel ``z_inf``, the H2 channel ``z_2`` and the measurements ``y``. Nothing
here knows of actuators; the impedance-matching plant of the paper is built in
:mod:`sea_impedance.design.impedance_plant`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import control
import numpy as np

from ..errors import DimensionError

__all__ = ["GeneralizedPlant", "PlantBlocks"]


class PlantBlocks(NamedTuple):
    """State-space blocks of a generalized plant ``[w; u] -> [z_inf; z_2; y]``.

    Each block is named by its output and input channel, so that nothing reads
    as the textbook two-port ``[z; y]`` (where ``C2``, ``D21`` belong to ``y``):
    ``Cinf, Dinf_w, Dinf_u`` give ``z_inf``, ``Ch2, Dh2_w, Dh2_u`` give ``z_2``
    and ``Cy, Dyw, Dyu`` give ``y``. Built by :meth:`GeneralizedPlant.blocks`; the
    entries are in the units of the plant's signals.

    Attributes
    ----------
    A : numpy.ndarray
        State matrix, ``(n, n)``.
    Bw, Bu : numpy.ndarray
        Input matrices of ``w`` and ``u``, ``(n, n_w)`` and ``(n, n_u)``.
    Cinf, Dinf_w, Dinf_u : numpy.ndarray
        ``z_inf`` from ``x``, ``w`` and ``u``: ``(n_zinf, n)``, ``(n_zinf, n_w)``,
        ``(n_zinf, n_u)``.
    Ch2, Dh2_w, Dh2_u : numpy.ndarray
        ``z_2`` from ``x``, ``w`` and ``u``: ``(n_z2, n)``, ``(n_z2, n_w)``,
        ``(n_z2, n_u)``.
    Cy, Dyw, Dyu : numpy.ndarray
        ``y`` from ``x``, ``w`` and ``u``: ``(n_y, n)``, ``(n_y, n_w)``, ``(n_y, n_u)``.

    Examples
    --------
    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    >>> blk = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> blk.Dinf_u.ravel(), blk.Dyw.ravel(), blk.Ch2.shape
    (array([0., 1.]), array([0., 1.]), (0, 1))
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
        The continuous-time plant, inputs ordered ``[w; u]`` and outputs
        ``[z_inf; z_2; y]``; its signal names are those of the partitions.
    n_w, n_u, n_zinf, n_z2, n_y : int
        Partition sizes. ``n_z2 = 0`` for a pure H-infinity problem and
        ``n_zinf = 0`` for a pure H2 problem; ``n_u`` and ``n_y`` at least 1.
    metadata : dict, optional
        Free-form record of how the plant was built (empty by default); not used by
        the synthesis and not compared, kept by the reductions and regularizations.

    Raises
    ------
    DimensionError
        If ``sys`` is not a continuous-time ``control.StateSpace``, a size is not a
        non-negative integer, ``n_u`` or ``n_y`` is 0, the sizes do not add up to
        the plant's inputs and outputs, or an entry is not finite.

    See Also
    --------
    GeneralizedPlant.from_statespace : the sizes counted from the end, as
        ``h2hinfsyn`` does.

    Examples
    --------
    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]],
    ...                inputs=["d", "n", "u"], outputs=["z_x", "z_u", "y"])
    >>> gp = GeneralizedPlant(P, n_w=2, n_u=1, n_zinf=2, n_z2=0, n_y=1)
    >>> gp.nstates, gp.measurement_names(), gp.control_names()
    (1, ['y'], ['u'])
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
        """Wrap a plant given in the ``h2hinfsyn`` convention (sizes from the end).

        The last ``n_ctrl`` inputs are ``u`` and the others ``w``; the last
        ``n_meas`` outputs are ``y``, the ``n_z2`` before them ``z_2`` and the
        rest ``z_inf``.

        Parameters
        ----------
        sys : control.StateSpace
            The continuous-time plant, inputs ``[w; u]``, outputs ``[z_inf; z_2; y]``.
        n_meas : int
            Number of measurements ``y``.
        n_ctrl : int
            Number of controls ``u``.
        n_z2 : int, optional
            Number of H2-channel outputs ``z_2`` (default 0: every performance
            output is in ``z_inf``).

        Returns
        -------
        GeneralizedPlant
            The plant with ``n_w = sys.ninputs - n_ctrl`` and
            ``n_zinf = sys.noutputs - n_meas - n_z2``.

        Raises
        ------
        DimensionError
            If ``sys`` is not a ``control.StateSpace``, a size is not a non-negative
            integer, no input is left for ``w``, no output is left for ``z`` (with
            ``n_z2 = 0``), ``n_meas + n_z2`` exceeds the outputs, or the plant
            fails the checks of :class:`GeneralizedPlant`.

        Examples
        --------
        >>> import control
        >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
        ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
        >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
        >>> gp.n_w, gp.n_u, gp.n_zinf, gp.n_z2, gp.n_y
        (2, 1, 2, 0, 1)
        """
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
        """Number of plant states."""
        return int(self.sys.nstates)

    def blocks(self) -> PlantBlocks:
        """The state-space matrices cut along the partitions.

        Returns
        -------
        PlantBlocks
            Float copies of ``A``, ``B``, ``C``, ``D`` split by ``[w; u]`` and
            ``[z_inf; z_2; y]`` (empty blocks for an empty channel).
        """
        A, B, C, D = (np.asarray(m, dtype=float) for m in (self.sys.A, self.sys.B, self.sys.C,
                                                            self.sys.D))
        w, z1, z2 = self.n_w, self.n_zinf, self.n_zinf + self.n_z2
        return PlantBlocks(A=A, Bw=B[:, :w], Bu=B[:, w:], Cinf=C[:z1], Dinf_w=D[:z1, :w],
                           Dinf_u=D[:z1, w:], Ch2=C[z1:z2], Dh2_w=D[z1:z2, :w], Dh2_u=D[z1:z2, w:],
                           Cy=C[z2:], Dyw=D[z2:, :w], Dyu=D[z2:, w:])

    @property
    def input_names(self) -> list[str]:
        """Signal names of the inputs ``[w; u]``."""
        return list(self.sys.input_labels)

    @property
    def output_names(self) -> list[str]:
        """Signal names of the outputs ``[z_inf; z_2; y]``."""
        return list(self.sys.output_labels)

    def measurement_names(self) -> list[str]:
        """Signal names of the measurements ``y`` (the controller's inputs).

        Returns
        -------
        list of str
            The last ``n_y`` output names.
        """
        return self.output_names[self.n_zinf + self.n_z2:]

    def control_names(self) -> list[str]:
        """Signal names of the controls ``u`` (the controller's outputs).

        Returns
        -------
        list of str
            The last ``n_u`` input names.
        """
        return self.input_names[self.n_w:]
