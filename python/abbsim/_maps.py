"""Stability maps over any two parameters (the Python face of abbsim-sweep)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as _np

from . import _abbsim, _checks, _value
from ._abbsim import ParameterError, Params, System

__all__ = ["BoundaryCurve", "StabilityMap", "VERDICTS", "stability_map"]

#: Verdict names in code order (``StabilityMap.codes`` holds these indices).
VERDICTS: tuple[str, ...] = ("unstable", "stable", "marginal", "no_equilibrium", "failed")

_COLOURS = {
    "unstable": "#ebebeb",
    "stable": "#78be78",
    "marginal": "#f0c850",
    "no_equilibrium": "#9696af",
    "failed": "#dc3c3c",
}


def _frozen(a: _np.ndarray) -> _np.ndarray:
    a = _np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class BoundaryCurve:
    """One stability boundary: crossings of one kind on consecutive rows or columns.

    Attributes
    ----------
    from_verdict, to_verdict : str
        Verdicts on the side of smaller and larger index.
    direction : str
        ``"x"``: located by bisection in x along rows; ``"y"``: in y along columns.
    x, y : ndarray, shape (k,)
        Points of the curve, in the units of the axis parameters.

    Equal to another curve when every field holds the same values (arrays element-wise); it
    pickles and copies to an equal curve.
    """

    from_verdict: str
    to_verdict: str
    direction: str
    x: _np.ndarray
    y: _np.ndarray

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore


@dataclass(frozen=True)
class StabilityMap(_value.Saved):
    """A filled stability map. Arrays are read-only, shape ``(len(y), len(x))``, row-major:
    ``verdict[iy, ix]`` is the verdict at ``x_name = x[ix]``, ``y_name = y[iy]``.

    Attributes
    ----------
    x_name, y_name : str
        The parameters on the axes: names as in ``Params`` for a map around a ``Params``,
        quantity names of ``System.quantity`` (``"omega"``, ``"balancers[0].ball_mass"``,
        ``"rotor.K"``, ...) for a map around a ``System``.
    x, y : ndarray
        Axis values (SI units for dimensional parameters and for every quantity of a System,
        1 for ratios, counts and matrix scale factors).
    verdict : ndarray of str
        ``"stable"``, ``"unstable"``, ``"marginal"``, ``"no_equilibrium"`` or ``"failed"``:
        ``VERDICTS[codes]``, a read-only array built on each access (56 bytes per cell; the
        map itself stores only the codes).
    codes : ndarray of uint8
        The verdicts as indices into ``VERDICTS``, 1 byte per cell: with ``abscissa`` the map
        holds 9 bytes per cell (the 0.45 GB of the 50 million-cell limit).
    abscissa : ndarray of float64
        Spectral abscissa max Re(lambda), rad/s (structural zero roots excluded); NaN where not
        computed (method ``"fast"`` when Routh-Hurwitz decided, no equilibrium, failed cells).
    method : str
        ``"fast"`` or ``"full"``.
    failures : int
        Number of failed cells; ``first_failure`` describes the first one (or is None).
    boundary : tuple of BoundaryCurve
        The stability boundaries located by bisection (empty if not traced).
    evaluations : int
        Cell evaluations spent on the boundary.
    """

    x_name: str
    y_name: str
    x: _np.ndarray
    y: _np.ndarray
    codes: _np.ndarray
    abscissa: _np.ndarray
    method: str
    failures: int
    first_failure: Optional[str]
    fallbacks: int
    boundary: tuple[BoundaryCurve, ...]
    evaluations: int

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    @property
    def verdict(self) -> _np.ndarray:
        """Verdict names ``VERDICTS[codes]``, shape ``(len(y), len(x))``, read-only; built on
        each access from the compact ``codes``."""
        return _frozen(_np.array(VERDICTS)[self.codes])

    @property
    def stable(self) -> _np.ndarray:
        """Boolean array, True where the verdict is ``"stable"``."""
        return self.codes == 1

    def __repr__(self) -> str:
        counts = ", ".join(
            f"{v}={int((self.codes == i).sum())}" for i, v in enumerate(VERDICTS) if (self.codes == i).any()
        )
        return (
            f"StabilityMap({self.y_name} [{self.y[0]:g} .. {self.y[-1]:g}] x {self.x_name} "
            f"[{self.x[0]:g} .. {self.x[-1]:g}], shape={self.shape}, method={self.method!r}, "
            f"{counts}, boundary curves={len(self.boundary)}, failures={self.failures})"
        )

    @property
    def shape(self) -> tuple[int, int]:
        """``(len(y), len(x))``."""
        return (len(self.y), len(self.x))

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` with dimensions ``(y_name, x_name)`` holding ``verdict`` and
        ``abscissa`` (rad/s). Needs xarray (imported here)."""
        import xarray as xr

        dims = (self.y_name, self.x_name)
        return xr.Dataset(
            {"verdict": (dims, self.verdict), "abscissa": (dims, self.abscissa, {"units": "rad/s"})},
            coords={self.x_name: self.x, self.y_name: self.y},
            attrs={"method": self.method, "failures": self.failures},
        )

    def plot(self, ax: Any = None, *, legend: bool = True, curves: Sequence[Any] = ()) -> Any:
        """Draw the map with its boundary on matplotlib axes (created if None); returns the axes.

        ``curves``: ``BifurcationCurve`` objects (``abbsim.bifurcation_curve`` in the same two
        parameters) drawn over the map, Hopf curves dashed red, fold curves dashed blue: the
        exact boundaries beside the sampled ones. matplotlib is imported only here.
        """
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch

        if ax is None:
            _, ax = plt.subplots()
        cmap = ListedColormap([_COLOURS[v] for v in VERDICTS])
        ax.pcolormesh(self.x, self.y, self.codes, cmap=cmap, vmin=-0.5, vmax=4.5, shading="nearest")
        for k, c in enumerate(self.boundary):
            ax.plot(c.x, c.y, "k-", lw=1.2, label="boundary" if k == 0 else None)
        drawn: list[str] = []
        for cv in curves:
            if (cv.x_name, cv.y_name) == (self.x_name, self.y_name):
                xs, ys = cv.x, cv.y
            elif (cv.y_name, cv.x_name) == (self.x_name, self.y_name):
                xs, ys = cv.y, cv.x
            else:
                raise ParameterError(
                    f"invalid option `curves`: a curve in ({cv.x_name}, {cv.y_name}) on a map in "
                    f"({self.x_name}, {self.y_name})"
                )
            colour = "tab:red" if cv.kind == "hopf" else "tab:blue"
            first = cv.kind not in drawn
            drawn.append(cv.kind)
            ax.plot(xs, ys, "--", color=colour, lw=1.4, label=f"{cv.kind} curve" if first else None)
        ax.set_xlabel(self.x_name)
        ax.set_ylabel(self.y_name)
        ax.set_title(f"stability map ({self.method})")
        if legend:
            present = [v for i, v in enumerate(VERDICTS) if bool((self.codes == i).any())]
            handles: list[Any] = [Patch(color=_COLOURS[v], label=v) for v in present]
            if self.boundary:
                from matplotlib.lines import Line2D

                handles.append(Line2D([0], [0], color="k", label="boundary"))
            for kind in dict.fromkeys(drawn):
                from matplotlib.lines import Line2D

                colour = "tab:red" if kind == "hopf" else "tab:blue"
                handles.append(Line2D([0], [0], color=colour, ls="--", label=f"{kind} curve"))
            ax.legend(handles=handles, loc="upper right", fontsize="small")
        return ax


def _axis(which: str, spec: object) -> tuple[str, _np.ndarray]:
    if not isinstance(spec, (tuple, list)) or len(spec) != 2 or not isinstance(spec[0], str):
        raise ParameterError(f"invalid option `{which}` = {spec!r}: must be a pair (name, values)")
    name, values = spec
    try:
        arr = _np.require(values, dtype=_np.float64, requirements=["C", "A"])
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"invalid option `{which}`: values cannot be read as real numbers ({exc})") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ParameterError(f"invalid option `{which}` of shape {arr.shape}: values must be one-dimensional")
    return name, arr


def stability_map(
    p: Union[Params, System],
    x: tuple[str, Sequence[float] | _np.ndarray],
    y: tuple[str, Sequence[float] | _np.ndarray],
    method: str = "fast",
    n_threads: Optional[int] = None,
    *,
    boundary: bool = True,
    rel_tol: float = 1e-6,
    progress: Optional[Callable[[int, int], object]] = None,
) -> StabilityMap:
    """Stability of the balanced state over a grid of two parameters, filled in parallel.

    Each cell is ``p.replace(y_name=y[iy]).replace(x_name=x[ix])`` for a ``Params`` (setting a
    ratio keeps the other ratios), ``p.with_(y_name, y[iy]).with_(x_name, x[ix])`` for a
    ``System``: its verdict and abscissa are those of ``abbsim.stability`` of that cell.
    Runs with the GIL released; Ctrl-C interrupts it between chunks of cells.

    Parameters
    ----------
    p : Params or System
        The base. A ``System`` (a rotor of one's own with its balancers and imbalances) is
        analysed in its spinning frame, as ``abbsim.stability`` does: the balanced state is
        the equilibrium with the balls at rest relative to the rotor (with a residual whirl
        where the balls cannot bring every node to rest).
    x, y : (str, array_like)
        Axis name and its values, finite and strictly monotonic. For a ``Params``: any
        ``Params`` field or ratio (``"omega_ratio"``, ``"mass_ratio"``, ...; SI units for
        fields, 1 for ratios). For a ``System``: any name of ``p.quantities()`` --
        ``"omega"`` (rad/s; ``omega_ratio`` is a ``Params`` name only: give
        ``omega = ratio * omega0`` in the unit you mean -- ``System.omega0`` is the system's
        lowest undamped natural frequency without balls, which for the paper's tilting rotor
        is not ``Params.omega0``), ``"balancers[k].ball_mass"`` (kg), ``.radius`` (m),
        ``.drag`` (N m s), ``.n_balls`` (whole numbers), ``.offset`` (m),
        ``"imbalances[k].me"`` (kg m), ``.phase`` (rad), ``.couple`` (kg m^2),
        ``.couple_phase`` (rad), and the matrix scale factors ``"rotor.M"``, ``"rotor.K"``,
        ``"rotor.C"``, ``"rotor.C_rot"``, ``"rotor.G"`` (1 = as given). Every value must be
        one ``System.with_`` accepts (checked before any cell is filled).
    method : {"fast", "full"}
        ``"fast"``: Routh-Hurwitz verdict, eigenvalues only where the test is close to a tie;
        ``"full"``: eigenvalues and abscissa in every cell. Both give the same verdicts.
    n_threads : int, optional
        Worker threads (default: all cores; any integer, numpy integers included, >= 1). The
        result does not depend on it.
    boundary : bool
        Locate the boundaries by bisection (``rel_tol`` of the axis span).
    rel_tol : float
        Tolerance of that bisection, relative to the axis span (a real > 0).
    progress : callable(done, total), optional
        Called between chunks with the number of cells done; an exception it raises stops
        the fill and propagates.

    Returns
    -------
    StabilityMap
        Arrays of shape ``(len(y), len(x))``.

    Raises
    ------
    ParameterError
        Unknown names (for a System: a name it has no quantity of, e.g. a balancer index it
        does not have, or a ``Params``-only name such as ``"omega_ratio"``), a value of a
        System quantity out of its domain, empty or non-monotonic axes, coupled or identical
        axes, grids larger than 50 million cells, bad ``method`` or ``n_threads``.
    KeyboardInterrupt
        On Ctrl-C.

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> m = abbsim.stability_map(abbsim.Params.paper(), x=("omega_ratio", [0.5, 1.0, 3.0]),
    ...                          y=("mass_ratio", [0.01, 0.02]))
    >>> m.shape, m.verdict[0].tolist()
    ((2, 3), ['unstable', 'unstable', 'stable'])

    The paper's rotor as a ``System``, over its quantities (spin in rad/s, ball mass in kg;
    the Params' ``omega0`` turns the ratios into speeds):

    >>> p = abbsim.Params.paper()
    >>> ms = abbsim.stability_map(p.to_system(), x=("omega", np.array([0.5, 1.0, 3.0]) * p.omega0),
    ...                           y=("balancers[0].ball_mass", [0.01, 0.02]))
    >>> ms.x_name, ms.verdict.tolist()
    ('omega', [['unstable', 'unstable', 'stable'], ['unstable', 'unstable', 'stable']])
    """
    if not isinstance(p, (Params, System)):
        raise ParameterError(
            f"invalid option `p` of type {type(p).__name__}: must be abbsim.Params or abbsim.System"
        )
    xn, xs = _axis("x", x)
    yn, ys = _axis("y", y)
    if not isinstance(method, str):
        raise ParameterError(f"invalid option `method` = {method!r}: must be `fast` or `full`")
    threads = None if n_threads is None else _checks.integer("n_threads", n_threads)
    if threads is not None and threads < 1:
        raise ParameterError(f"invalid option `n_threads` = {n_threads!r}: must be an integer >= 1 or None")
    tol = _checks.real("rel_tol", rel_tol)
    r = _abbsim._stability_map(p, xn, xs, yn, ys, method, threads, bool(boundary), tol, progress)
    return StabilityMap(
        x_name=xn,
        y_name=yn,
        x=_frozen(r.x),
        y=_frozen(r.y),
        codes=_frozen(r.codes),
        abscissa=_frozen(r.abscissa),
        method=r.method,
        failures=r.failures,
        first_failure=r.first_failure,
        fallbacks=r.fallbacks,
        boundary=_curves(r),
        evaluations=r.evaluations,
    )


def _curves(r: _abbsim.RawStabilityMap) -> tuple[BoundaryCurve, ...]:
    """The boundary curves of the typed raw result of ``_abbsim._stability_map`` or
    ``_abbsim._trace_map``."""
    return tuple(
        BoundaryCurve(c.from_verdict, c.to_verdict, c.direction, _frozen(c.x), _frozen(c.y)) for c in r.curves
    )
