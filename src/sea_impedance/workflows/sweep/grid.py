"""The grid of a design sweep: ``design`` options, each a value or a list, and their product.

A grid file is TOML. Every key but ``params`` is a long option of
``sea-impedance design`` written with underscores (``kd_fraction``,
``bd_fraction``, ``gamma_e``, ``gamma_u``, ``robust``, ``max_velocity``,
``rate``, ...); its value is one value or a list of values, and the points are
the Cartesian product of the lists, in the order the keys appear (the last key
varies fastest). ``params = "my_sea.toml"`` selects the actuator (a path
relative to the grid file); without it, the paper's platform::

    params = "my_sea.toml"
    kd_fraction = [0.3, 0.45, 0.6, 0.75, 0.9]
    gamma_e = [0.03, 0.05]

Each point is a :class:`~sea_impedance.workflows.request.DesignRequest`
(:meth:`SweepPoint.request`), so that a sweep designs, verifies and measures
every point exactly as ``sea-impedance design`` does with those options
(:meth:`SweepPoint.argv` writes that command line). A point's ``id`` is a
hash of its options, which is how ``--resume`` knows a point is done even
after the grid grew.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..._validation import read_toml
from ...errors import InvalidParameterError
from ...model.spec import RequestOption
from ..request import DesignRequest, check_option_value, option_named, request_option_table

__all__ = ["SweepGrid", "SweepPoint", "load_grid", "grid_options"]

def grid_options() -> dict[str, RequestOption]:
    """The ``design`` options a grid may set: underscored name -> its declared option
    (``params`` is the grid's own key).

    Returns
    -------
    dict of str to RequestOption
        :func:`~sea_impedance.workflows.request.request_option_table` without
        ``params``.

    Examples
    --------
    >>> options = grid_options()
    >>> options["kd_fraction"].flag, "params" in options
    ('--kd-fraction', False)
    """
    return {k: v for k, v in request_option_table().items() if k != "params"}


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep: its options (name -> value) in grid order.

    Made by :meth:`SweepGrid.points`.

    Attributes
    ----------
    index : int
        Position in the grid's product (from 0).
    options : tuple of (str, value)
        The ``design`` options of this point, by underscored name, in the options'
        own units (see :class:`~sea_impedance.workflows.request.DesignRequest`).
    actuator : str
        The actuator TOML file's text, part of the point's :attr:`id`; default
        empty: the paper's platform.

    Examples
    --------
    >>> grid = SweepGrid.from_dict({"kd_fraction": [0.3, 0.6], "robust": 0.1})
    >>> point = grid.points()[1]
    >>> point.index, point.options
    (1, (('kd_fraction', 0.6), ('robust', 0.1)))
    >>> point.argv()
    ['design', '--kd-fraction=0.6', '--robust=0.1']
    >>> len(point.id)
    12
    """

    index: int
    options: tuple[tuple[str, Any], ...]
    actuator: str = ""

    @property
    def id(self) -> str:
        """A hash of the options (order-independent) and of the actuator file's text: the
        point's name on disk, so that a resumed sweep of another actuator designs anew."""
        text = json.dumps([sorted(self.options), self.actuator], separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def request(self, params_file: str | Path | None = None) -> DesignRequest:
        """The design request of this point (its actuator from ``params_file``).

        Parameters
        ----------
        params_file : str or Path, optional
            The actuator's TOML file; default None: the paper's platform.

        Returns
        -------
        DesignRequest
            :meth:`DesignRequest.from_options
            <sea_impedance.workflows.request.DesignRequest.from_options>` of the
            point's options (and ``params``).

        Raises
        ------
        InvalidParameterError
            If an option or value is refused (the message names the point's index).
        """
        options = dict(self.options)
        if params_file is not None:
            options["params"] = params_file
        return DesignRequest.from_options(options, source=f"sweep point {self.index}")

    def argv(self, params_file: str | None = None) -> list[str]:
        """The ``sea-impedance design`` arguments of this point.

        Parameters
        ----------
        params_file : str, optional
            The actuator's TOML file, given as ``--params``; default None: none.

        Returns
        -------
        list of str
            ``["design", "--params", FILE, "--kd-fraction=0.6", ...]``: each option as
            ``--flag=value`` (so that a negative value is not read as a flag), a list
            as ``--flag v1 v2``, a true boolean as the bare flag.
        """
        out = ["design"]
        if params_file is not None:
            out += ["--params", params_file]
        for name, value in self.options:
            flag = "--" + name.replace("_", "-")
            if isinstance(value, bool):
                if value:
                    out.append(flag)
            elif isinstance(value, list):
                out += [flag, *(repr(v) if isinstance(v, float) else str(v) for v in value)]
            else:   # --flag=value: a negative value such as -1e-05 is not read as a flag
                out.append(f"{flag}={repr(value) if isinstance(value, float) else value}")
        return out


@dataclass(frozen=True)
class SweepGrid:
    """A parsed grid: the swept options, the fixed ones and the actuator file.

    Made by :func:`load_grid` or :meth:`from_dict`; its points are the Cartesian
    product of the axes, the last varying fastest.

    Attributes
    ----------
    axes : tuple of (str, tuple)
        Every option with its values (one value for a fixed option), in the options'
        own units, in the grid's order.
    params_file : Path or None
        The actuator's TOML file, resolved against the grid file's folder; default
        None: the paper's platform.
    source : str
        Where the grid came from (for messages); default ``"the grid"``.

    Examples
    --------
    >>> grid = SweepGrid.from_dict({"kd_fraction": [0.3, 0.6, 0.9],
    ...                             "bd_fraction": [0.0, 0.5], "robust": 0.1})
    >>> grid.swept, len(grid.points())
    (('kd_fraction', 'bd_fraction'), 6)
    >>> grid.points()[1].options
    (('kd_fraction', 0.3), ('bd_fraction', 0.5), ('robust', 0.1))
    """

    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    params_file: Path | None = None
    source: str = "the grid"

    @property
    def swept(self) -> tuple[str, ...]:
        """The options with more than one value."""
        return tuple(name for name, values in self.axes if len(values) > 1)

    @property
    def names(self) -> tuple[str, ...]:
        """Every option of the grid, in its order."""
        return tuple(name for name, _ in self.axes)

    @property
    def actuator(self) -> str:
        """The actuator file's text (empty for the paper's platform)."""
        return self.params_file.read_text(encoding="utf-8") if self.params_file else ""

    def points(self) -> list[SweepPoint]:
        """The Cartesian product of the axes, the last axis varying fastest.

        Returns
        -------
        list of SweepPoint
            One per combination, ``index`` from 0, each with the actuator file's text
            (read now).
        """
        names, actuator = self.names, self.actuator
        return [SweepPoint(i, tuple(zip(names, combo, strict=True)), actuator)
                for i, combo in enumerate(itertools.product(*(v for _, v in self.axes)))]

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, base: Path | None = None,
                  source: str = "the grid") -> SweepGrid:
        """Check a grid's keys and values against the ``design`` options.

        A value is one value or a list of values (for an option of several numbers,
        such as ``motion_band``, a list of lists); a float option's integers are
        taken as floats, so that ``1`` and ``1.0`` are one point.

        Parameters
        ----------
        data : dict of str to value
            The grid's table: option names (:func:`grid_options`) and ``params``.
        base : Path, optional
            The folder ``params`` is relative to (the grid file's); default None: the
            current folder.
        source : str
            Where the grid came from, for the messages; default ``"the grid"``.

        Returns
        -------
        SweepGrid
            The grid.

        Raises
        ------
        InvalidParameterError
            If ``data`` is empty or sets only ``params``; if ``params`` is not a path
            or names no file; if a key is not an option, a list is empty or repeats a
            value, or a value is not of its option's kind.
        """
        if not isinstance(data, dict) or not data:
            raise InvalidParameterError(
                f"{source} is empty; give at least one design option, e.g. "
                "kd_fraction = [0.3, 0.6, 0.9].")
        known = grid_options()
        params_file = None
        axes = []
        for key, raw in data.items():
            if key == "params":
                if not isinstance(raw, str) or not raw:
                    raise InvalidParameterError(
                        f"{source}: params must be the path of an actuator TOML file, got "
                        f"{raw!r}.")
                params_file = (base / raw) if base is not None else Path(raw)
                if not params_file.is_file():
                    raise InvalidParameterError(
                        f"{source}: params file {str(params_file)!r} does not exist (paths are "
                        "relative to the grid file).")
                continue
            option = option_named(key, known, source)
            if option.nargs is None:           # one number: a list sweeps it
                values = tuple(raw) if isinstance(raw, list) else (raw,)
            elif isinstance(raw, list) and raw and all(isinstance(v, list) for v in raw):
                values = tuple(raw)            # several numbers: a list of lists sweeps it
            else:
                values = (raw,)
            if not values:
                raise InvalidParameterError(f"{source}: {key} = [] has no value; give one or "
                                            "more.")
            for v in values:
                check_option_value(option, v, source)
            if option.kind is float:           # 1 and 1.0 are one design, one id
                values = tuple([float(x) for x in v] if isinstance(v, list) else
                               v if isinstance(v, bool) else float(v) for v in values)
            if len(set(map(json.dumps, values))) < len(values):
                raise InvalidParameterError(
                    f"{source}: {key} = {list(values)} repeats a value; give each value once.")
            axes.append((key, values))
        if not axes:
            raise InvalidParameterError(
                f"{source} sets only params; give at least one design option, e.g. "
                "kd_fraction = [0.3, 0.6, 0.9].")
        return cls(axes=tuple(axes), params_file=params_file, source=source)


def load_grid(path: str | Path) -> SweepGrid:
    """Read a grid TOML file (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The grid file; its ``params`` is relative to its folder.

    Returns
    -------
    SweepGrid
        The grid (:meth:`SweepGrid.from_dict`), its ``source`` naming the file.

    Raises
    ------
    InvalidParameterError
        If the file is missing, not UTF-8 or not valid TOML, or its content is
        refused by :meth:`SweepGrid.from_dict`.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = Path(folder) / "grid.toml"
    ...     _ = path.write_text("kd_fraction = [0.3, 0.6]\\ngamma_e = [0.03, 0.05]\\n")
    ...     grid = load_grid(path)
    >>> grid.axes
    (('kd_fraction', (0.3, 0.6)), ('gamma_e', (0.03, 0.05)))
    >>> len(grid.points())
    4
    """
    path = Path(path)
    data = read_toml(path, "grid file")
    return SweepGrid.from_dict(data, base=path.parent, source=f"grid file {str(path)!r}")
