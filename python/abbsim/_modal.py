"""Modal analysis: Campbell diagrams and critical speeds (the Python face of
``abbsim_core::modal``).

Frequencies and eigenvalues are in rad/s, in the stationary frame. The convention for the
stationary eigenvalue ``s`` is ``Z = U + iV ~ exp(s t)`` for the orbit of each translation /
tilt pair: ``Im s > 0`` is forward whirl (the orbit turns with the spin), ``Im s < 0`` backward;
the whirl frequency is ``|Im s|``. See the Rust module docs (``abbsim_core::modal``) for the
transformation to the stationary frame and, with the balancer, the mapping of the rotating-frame
eigenvalues.

Saved results (:meth:`Campbell.save`) use the abbsim result format, one ``.npz`` file:

* one entry per array field, under the field's name (``numpy.savez``, no pickled objects, so
  ``numpy.load(path, allow_pickle=False)`` reads it);
* one entry ``"__abbsim__"``: a 0-d unicode array holding JSON with ``"class"`` (the result class
  name, e.g. ``"Campbell"``), ``"format"`` (the format version, an integer, now 1), ``"abbsim"``
  (the version that wrote it), ``"fields"`` (the scalar fields: numbers, strings, booleans) and
  ``"params"`` (the ``Params`` as its dimensional values, ``{"M": ..., "n_balls": ...}``, its
  ``"rotor"`` and the rotor's own parameters, e.g. ``"couple"``, ``"imbalance_phase"``,
  ``"race_ratio"`` of the rigid two-plane rotor, all bit for bit), and
  where needed ``"tuples"`` (names of fields in ``"fields"`` that are tuples, stored as JSON
  lists; tuples of tuples of scalars, e.g. ``Branch.stops``, as lists of lists) and ``"objects"`` (fields holding a nested result, e.g. ``BasinMap.ensemble``, or a
  tuple of them, e.g. ``StabilityMap.boundary``: the same description, recursively, without
  ``"format"``/``"abbsim"``, or a list of them; their arrays are stored under
  ``"<field>.<name>"`` or ``"<field>.<i>.<name>"``). Fields derived from others (e.g.
  ``Solution.r``) are not stored.

``Campbell``, ``StabilityMap``, ``Solution`` (not with a ``spin``), ``Ensemble``, ``BasinMap``,
``MonteCarlo``, ``PeriodicOrbits``, ``Branch`` and ``BifurcationCurve`` have ``save`` / ``load`` in
this format, through :func:`save_result` /
:func:`load_result`.
"""

from __future__ import annotations

import json
import pickle
from collections.abc import Sequence
from dataclasses import dataclass, fields, is_dataclass
from os import PathLike
from typing import Any, Optional, Union

import numpy as _np

from . import _abbsim, _checks
from ._abbsim import ParameterError, Params, System

__all__ = ["Campbell", "WHIRLS", "campbell", "critical_speeds", "load_result", "save_result"]

#: Whirl names in code order (``Campbell.whirl_code`` holds these indices; 255 = no mode).
WHIRLS: tuple[str, ...] = ("forward", "backward", "mixed")

#: Version of the result file format written by :func:`save_result`.
FORMAT_VERSION = 1

_DIMENSIONAL = ("M", "m", "R", "L", "EI", "J", "Jz", "eps", "D", "c_t", "c_r", "omega", "n_balls")

#: The keys of ``Params.to_dict`` that every rotor has (the rest are a rotor's own parameters).
_COMMON_KEYS = frozenset(Params.paper().to_dict())


def _frozen(a: _np.ndarray) -> _np.ndarray:
    a = _np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def _params_json(p: Union[Params, System]) -> dict[str, Any]:
    """The parameters as JSON: the dimensional fields, the rotor, and the rotor's own
    parameters (e.g. ``couple``, ``imbalance_phase``, ``race_ratio`` of the rigid two-plane
    rotor), each by its ``Params`` name. Floats are written with ``repr`` by ``json``, so the
    values come back bit for bit."""
    if isinstance(p, System):
        raise ParameterError(
            "invalid option `params`: a result of a System cannot be saved in the result format yet "
            "(save the System itself with System.save; pickle the result)"
        )
    d = p.to_dict()
    out: dict[str, Any] = {k: d[k] for k in _DIMENSIONAL}
    rotor = getattr(p, "rotor", None)
    if rotor is not None:
        out["rotor"] = str(rotor)
    for k in d.keys() - _COMMON_KEYS:  # the rotor-specific parameters, only where the rotor has them
        out[k] = d[k]
    return out


def _params_from_json(d: dict[str, Any]) -> Params:
    d = dict(d)
    rotor = d.pop("rotor", None)
    dims = {k: d.pop(k) for k in _DIMENSIONAL if k in d}
    p = Params(**dims)
    if rotor is not None and getattr(p, "rotor", rotor) != rotor:
        p = p.replace(rotor=rotor)
    if d:  # the rotor's own parameters, after the rotor is set
        p = p.replace(**d)
    return p


def _is_scalars(x: Any) -> bool:
    """A JSON scalar, or a tuple of them (the entries of a tuple field, e.g. the
    ``(reason, value)`` stops of a ``Branch``)."""
    if isinstance(x, tuple):
        return all(isinstance(y, (str, int, float, bool)) for y in x)
    return isinstance(x, (str, int, float, bool))


def _encode(obj: Any, prefix: str, arrays: dict[str, _np.ndarray]) -> dict[str, Any]:
    """The JSON description of the result dataclass ``obj``; its arrays go into ``arrays``
    under ``prefix + name``."""
    scalars: dict[str, Any] = {}
    tuples: list[str] = []
    objects: dict[str, Any] = {}
    params = None
    for f in fields(obj):
        if not f.init:  # derived in __post_init__
            continue
        v = getattr(obj, f.name)
        if f.name == "params":
            params = _params_json(v)
        elif isinstance(v, _np.ndarray):
            arrays[prefix + f.name] = v
        elif is_dataclass(v):
            objects[f.name] = _encode(v, f"{prefix}{f.name}.", arrays)
        elif isinstance(v, tuple) and v and all(is_dataclass(x) for x in v):
            objects[f.name] = [_encode(x, f"{prefix}{f.name}.{i}.", arrays) for i, x in enumerate(v)]
        elif isinstance(v, tuple) and all(_is_scalars(x) for x in v):
            scalars[f.name] = [list(x) if isinstance(x, tuple) else x for x in v]
            tuples.append(f.name)
        elif v is None or isinstance(v, (str, int, float, bool)):
            scalars[f.name] = v
        else:
            raise ParameterError(
                f"invalid option `{prefix}{f.name}` = {v!r}: a {type(v).__name__} cannot be saved in the abbsim result format"
            )
    meta: dict[str, Any] = {"class": type(obj).__name__, "fields": scalars, "params": params}
    if tuples:
        meta["tuples"] = tuples
    if objects:
        meta["objects"] = objects
    return meta


def _decode(meta: dict[str, Any], prefix: str, z: Any, path: str, cls: Optional[type] = None) -> Any:
    """The result that ``_encode`` described (nested classes are looked up in ``abbsim``)."""
    import abbsim

    if cls is None:
        cls = getattr(abbsim, str(meta.get("class")), None)
    if not (isinstance(cls, type) and is_dataclass(cls)):
        raise ParameterError(f"invalid option `path` = {path!r}: unknown result class {meta.get('class')!r}")
    kw: dict[str, Any] = dict(meta["fields"])
    for name in meta.get("tuples", ()):
        kw[name] = tuple(tuple(x) if isinstance(x, list) else x for x in kw[name])
    for name, sub in meta.get("objects", {}).items():
        if isinstance(sub, list):
            kw[name] = tuple(_decode(m, f"{prefix}{name}.{i}.", z, path) for i, m in enumerate(sub))
        else:
            kw[name] = _decode(sub, f"{prefix}{name}.", z, path)
    for f in fields(cls):
        if f.init and prefix + f.name in z.files:
            kw[f.name] = _frozen(z[prefix + f.name])
    if meta.get("params") is not None:
        kw["params"] = _params_from_json(meta["params"])
    return cls(**kw)


def save_result(path: Union[str, PathLike[str]], obj: Any) -> None:
    """Write a result dataclass to ``path`` in the abbsim result format (see the module docs).

    Array fields (numpy arrays) become ``.npz`` entries, a field named ``params`` is stored as
    its dimensional values, tuples of scalars as JSON lists, nested result dataclasses (and
    tuples of them) recursively; every other field must be a JSON scalar or None, else
    ParameterError naming the field.
    """
    arrays: dict[str, _np.ndarray] = {}
    meta = _encode(obj, "", arrays)
    meta = {"class": meta.pop("class"), "format": FORMAT_VERSION, "abbsim": _abbsim.__version__, **meta}
    with open(path, "wb") as fh:
        arrays["__abbsim__"] = _np.array(json.dumps(meta))
        _np.savez(fh, **arrays)  # type: ignore[arg-type]


def load_result(path: Union[str, PathLike[str]], cls: type) -> Any:
    """Read a result of class ``cls`` written by :func:`save_result`.

    Raises
    ------
    ParameterError
        ``"not an abbsim result file: PATH"`` for a file that is not in the abbsim result
        format (not an ``.npz``, no ``__abbsim__`` entry, unreadable metadata or missing
        fields); a file of another result class or of a newer format is named as such.
    OSError
        If the file cannot be opened (e.g. ``FileNotFoundError``).
    """
    from numpy.lib.npyio import NpzFile

    def not_ours() -> ParameterError:
        return ParameterError(f"not an abbsim result file: {path}")

    try:
        z = _np.load(path, allow_pickle=False)
    except OSError:
        raise
    except Exception as exc:  # numpy's ValueError/UnpicklingError/EOFError for foreign bytes
        raise not_ours() from exc
    if not isinstance(z, NpzFile):  # a plain .npy array
        raise not_ours()
    with z:
        try:
            meta = json.loads(str(z["__abbsim__"][()]))
        except (KeyError, ValueError, IndexError, TypeError) as exc:
            raise not_ours() from exc
        if not isinstance(meta, dict) or not isinstance(meta.get("class"), str):
            raise not_ours()
        if meta.get("class") != cls.__name__:
            raise ParameterError(
                f"invalid option `path` = {str(path)!r}: holds a {meta.get('class')!r}, not a {cls.__name__!r}"
            )
        try:
            version = int(meta.get("format", 0))
        except (TypeError, ValueError) as exc:
            raise not_ours() from exc
        if version > FORMAT_VERSION:
            raise ParameterError(
                f"invalid option `path` = {str(path)!r}: format {meta.get('format')} is newer than {FORMAT_VERSION}"
            )
        try:
            return _decode(meta, "", z, str(path), cls)
        except ParameterError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:  # fields missing or of the wrong kind
            raise not_ours() from exc


@dataclass(frozen=True, eq=False)
class Campbell:
    """A Campbell diagram: whirl frequencies of the modes against spin speed.

    Per-mode arrays have shape ``(k, modes)`` (k speeds); each row is ascending in frequency.
    With the balancer, speeds with fewer modes are padded (NaN, ``""``, False, line -1).

    Attributes
    ----------
    params : Params or System
        The system (its own spin speed is not used).
    balancer : bool
        False: the rotor alone; True: the rotor with its balancer about the balanced state.
    omega : ndarray, shape (k,)
        Spin speeds, rad/s.
    frequency : ndarray, shape (k, modes)
        Stationary-frame whirl frequencies ``|Im s|``, rad/s, ascending per speed.
    eigenvalue : ndarray of complex, shape (k, modes)
        Stationary-frame eigenvalues ``s``, rad/s (``Im s > 0`` forward, ``< 0`` backward).
    eigenvalue_rotating : ndarray of complex, shape (k, modes)
        The rotating-frame eigenvalues they come from, rad/s.
    whirl_code : ndarray of uint8, shape (k, modes)
        Indices into ``WHIRLS`` (255 for padding); ``whirl`` gives the names.
    log_dec, damping_ratio : ndarray, shape (k, modes)
        Log decrement ``-2 pi Re(s) / |Im s|`` and damping ratio ``-Re(s) / |s|``.
    rotor_share, ball_share : ndarray, shape (k, modes)
        Kinetic-energy fractions of rotor and ball motion in each mode (1 and 0 without the
        balancer).
    stable : ndarray of bool, shape (k, modes)
        ``Re(s) < -1e-9 max|s|`` (marginal modes are not stable).
    line : ndarray of int64, shape (k, modes)
        Tracked line of each entry (eigenvector correlation, MAC), -1 for padding; draw a line by
        selecting ``line == j``.
    critical : ndarray, shape (c,)
        Forward synchronous critical speeds in the range of ``omega`` (rad/s), rotor alone.
    """

    params: Union[Params, System]
    balancer: bool
    omega: _np.ndarray
    frequency: _np.ndarray
    eigenvalue: _np.ndarray
    eigenvalue_rotating: _np.ndarray
    whirl_code: _np.ndarray
    log_dec: _np.ndarray
    damping_ratio: _np.ndarray
    rotor_share: _np.ndarray
    ball_share: _np.ndarray
    stable: _np.ndarray
    line: _np.ndarray
    critical: _np.ndarray

    @property
    def whirl(self) -> _np.ndarray:
        """Whirl names, shape (k, modes): ``"forward"``, ``"backward"``, ``"mixed"`` (``""`` for
        padding). Stored compactly as ``whirl_code``."""
        names = _np.array(list(WHIRLS) + [""], dtype="<U8")
        return names[_np.minimum(self.whirl_code, 3)]

    @property
    def n_modes(self) -> int:
        """Number of mode columns."""
        return int(self.frequency.shape[1])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Campbell):
            return NotImplemented
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, _np.ndarray):
                if a.shape != b.shape or a.dtype != b.dtype or not _np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"):
                    return False
            elif a != b:
                return False
        return True

    def __hash__(self) -> int:
        """Consistent with ``==``: the parameters, the balancer flag and the shape (equal
        diagrams have equal ones; the arrays themselves are compared by ``==`` only)."""
        return hash(("Campbell", self.params, self.balancer, self.frequency.shape))

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        try:  # Params pickles itself where it can (bit for bit); else its dimensional values
            pickle.dumps(self.params)
        except (TypeError, pickle.PicklingError):
            state["params"] = _params_json(self.params)
        return (_campbell_from_state, (state,))

    def __repr__(self) -> str:
        k = len(self.omega)
        w = self.whirl
        lo, hi = (self.omega[0], self.omega[-1]) if k else (float("nan"), float("nan"))
        crit = ", ".join(f"{c:.6g}" for c in self.critical)
        return (
            f"Campbell({'rotor with balancer' if self.balancer else 'rotor alone'}, omega [{lo:g} .. {hi:g}] rad/s "
            f"x {k} speeds, {self.n_modes} modes, forward={int((w == 'forward').sum())}, "
            f"backward={int((w == 'backward').sum())}, mixed={int((w == 'mixed').sum())}, "
            f"critical speeds=[{crit}] rad/s)"
        )

    def save(self, path: Union[str, PathLike[str]]) -> None:
        """Write to ``path`` (``.npz``, the abbsim result format of the module docs).

        Examples
        --------
        >>> import abbsim, numpy as np, tempfile, os
        >>> c = abbsim.campbell(abbsim.Params.paper(), omega_ratio=np.linspace(0, 2, 5))
        >>> path = os.path.join(tempfile.mkdtemp(), "c.npz")
        >>> c.save(path)
        >>> abbsim.Campbell.load(path) == c
        True
        """
        save_result(path, self)

    @classmethod
    def load(cls, path: Union[str, PathLike[str]]) -> Campbell:
        """Read a Campbell diagram written by :meth:`save`."""
        return load_result(path, cls)  # type: ignore[no-any-return]

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` with dimensions ``omega`` (spin speed, rad/s) and ``mode``
        (0 .. modes-1, ascending frequency per speed) holding ``frequency`` (rad/s, stationary
        frame), ``eigenvalue`` and ``eigenvalue_rotating`` (complex, rad/s), ``whirl``
        (``"forward"`` | ``"backward"`` | ``"mixed"``), ``log_dec``, ``damping_ratio``,
        ``rotor_share``, ``ball_share``, ``stable`` and ``line``, with the coordinate
        ``omega_ratio`` along ``omega`` and the critical speeds (rad/s) as the variable
        ``critical`` on its own dimension. Needs xarray (imported here).
        """
        import xarray as xr

        dims = ("omega", "mode")
        rad_s = {"units": "rad/s"}
        data: dict[str, Any] = {
            "frequency": (dims, self.frequency, rad_s),
            "eigenvalue": (dims, self.eigenvalue, rad_s),
            "eigenvalue_rotating": (dims, self.eigenvalue_rotating, rad_s),
            "whirl": (dims, self.whirl),
            "log_dec": (dims, self.log_dec),
            "damping_ratio": (dims, self.damping_ratio),
            "rotor_share": (dims, self.rotor_share),
            "ball_share": (dims, self.ball_share),
            "stable": (dims, self.stable),
            "line": (dims, self.line),
            "critical": ("critical_speed", self.critical, rad_s),
        }
        coords = {
            "omega": ("omega", self.omega, rad_s),
            "mode": _np.arange(self.n_modes),
            "omega_ratio": ("omega", self.omega / self.params.omega0),
        }
        return xr.Dataset(data, coords=coords, attrs={"balancer": int(self.balancer)})

    def plot(self, ax: Any = None, *, damping_panel: bool = False, legend: bool = True) -> Any:
        """Draw the diagram as users of ROSS know it: whirl frequency (rad/s, stationary frame)
        against spin speed (rad/s), one curve per tracked line, the whirl direction in colour,
        line style and marker (forward: blue, solid, upward triangles; backward: red, dashed,
        downward triangles; mixed or ball-only modes: grey, dotted, circles), the synchronous
        line 1x (whirl frequency = spin speed) dash-dotted, and the forward critical speeds
        (rotor alone) as stars where a forward line crosses 1x, labelled in rad/s and omega0.
        Unstable stretches (Re s > 0, damping ratio < 0) are underlaid in translucent red; with
        the balancer, modes that are mostly ball motion (``ball_share > 0.5``) are thin, and a
        line is not joined across a jump of its stationary frequency (a ball mode whose larger
        whirl component changes, see the module docs).

        matplotlib is imported only here. With ``damping_panel=True`` a second panel below
        shows the damping ratio of every line in the same styles; then ``ax`` must be None and
        a pair of axes is returned, else the one axes.
        """
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D

        if damping_panel:
            if ax is not None:
                raise ParameterError("invalid option `ax`: must be None with damping_panel=True")
            _, (ax, ax2) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.4), height_ratios=(2.2, 1.0))
        elif ax is None:
            _, ax = plt.subplots()
        w = self.omega
        k = len(w)
        mark_every = max(1, k // 10)
        shown: set[int] = set()
        unstable_shown = ball_shown = False
        for j in _np.unique(self.line[self.line >= 0]):
            sel = self.line == j
            rows = _np.nonzero(sel.any(axis=1))[0]
            f = _np.where(sel, self.frequency, 0.0).sum(axis=1)[rows]
            z = _np.where(sel, self.damping_ratio, 0.0).sum(axis=1)[rows]
            code = _np.where(sel, self.whirl_code, 0).max(axis=1)[rows]
            balls = _np.where(sel, self.ball_share, 0.0).sum(axis=1)[rows]
            # runs of one whirl direction and one kind (rotor or ball motion), each drawn in its
            # style and joined to the next point; a line is not joined across a jump of its
            # stationary frequency (slope above 8, e.g. a ball mode whose dominant whirl
            # component changes), which no whirl line has
            ball_mode = balls > 0.5
            jump = _np.abs(_np.diff(f)) > 8.0 * _np.abs(_np.diff(w[rows]))
            kind_change = (_np.diff(code) != 0) | (_np.diff(ball_mode) != 0)
            cuts = [0, *(_np.nonzero(kind_change | jump)[0] + 1).tolist(), len(rows)]
            for a, b in zip(cuts[:-1], cuts[1:]):
                c = int(code[a]) if int(code[a]) in _WHIRL_STYLE else 2
                colour, dash, marker = _WHIRL_STYLE[c]
                end = b if (b == len(rows) or jump[b - 1]) else b + 1
                thin = bool(ball_mode[a])
                ax.plot(
                    w[rows[a:end]], f[a:end], dash, color=colour, lw=0.9 if thin else 1.6,
                    alpha=0.55 if thin else 1.0, marker=marker, ms=3.0 if thin else 4.5,
                    markevery=slice((mark_every - rows[a] % mark_every) % mark_every, None, mark_every),
                )  # fmt: skip
                if damping_panel:
                    ax2.plot(w[rows[a:end]], z[a:end], dash, color=colour, lw=0.9 if thin else 1.3)
                shown.add(c)
                ball_shown = ball_shown or thin
            bad = z < -1e-9  # Re s > 0: a growing mode
            if bad.any():
                ax.plot(w[rows], _np.where(bad, f, _np.nan), "-", color="red", lw=7, alpha=0.22, solid_capstyle="butt")
                unstable_shown = True
        ax.plot(w, w, "-.", color="k", lw=1.0)
        w0 = self.params.omega0
        for c in self.critical:
            ax.axvline(c, color="0.35", lw=0.8, ls=":")
            ax.annotate(
                f"{c:.4g} rad/s\n= {c / w0:.3g} $\\omega_0$", (c, c), xytext=(8, -26), textcoords="offset points",
                fontsize="x-small", bbox={"fc": "white", "ec": "0.6", "lw": 0.5, "alpha": 0.9},
            )  # fmt: skip
        if len(self.critical):
            ax.plot(self.critical, self.critical, "*", color="gold", mec="k", ms=13, zorder=5)
        ax.set_xlabel("spin speed omega (rad/s)")
        ax.set_ylabel("whirl frequency (rad/s)")
        top = float(_np.nanmax(self.frequency)) if _np.isfinite(self.frequency).any() else 1.0
        ax.set_ylim(0, 1.08 * max(top, 1e-300))
        if k > 1:
            ax.set_xlim(float(w[0]), float(w[-1]))
        if legend:
            names = {0: "forward whirl", 1: "backward whirl", 2: "mixed / ball modes"}
            handles = [
                Line2D([], [], color=_WHIRL_STYLE[c][0], ls=_WHIRL_STYLE[c][1], marker=_WHIRL_STYLE[c][2], ms=4.5, label=names[c])
                for c in (0, 1, 2)
                if c in shown
            ]
            handles.append(Line2D([], [], color="k", ls="-.", lw=1.0, label="1x (synchronous)"))
            if len(self.critical):
                handles.append(Line2D([], [], color="gold", mec="k", marker="*", ls="none", ms=11, label="critical speed"))
            if ball_shown:
                handles.append(Line2D([], [], color="0.3", lw=0.9, alpha=0.55, label="thin: mostly ball motion"))
            if unstable_shown:
                handles.append(Line2D([], [], color="red", lw=7, alpha=0.22, label="unstable (Re s > 0)"))
            ax.legend(handles=handles, loc="upper left", fontsize="small", framealpha=0.9)
        ax.set_title("Campbell diagram, " + ("rotor with balancer" if self.balancer else "rotor alone"))
        if damping_panel:
            ax2.axhline(0.0, color="k", lw=0.8)
            ax2.set_ylabel("damping ratio")
            ax2.set_xlabel("spin speed omega (rad/s)")
            return ax, ax2
        return ax


#: Colour, line style and marker per whirl code (forward, backward, mixed), as in ROSS's plots.
_WHIRL_STYLE = {0: ("tab:blue", "-", "^"), 1: ("tab:red", "--", "v"), 2: ("0.5", ":", "o")}


def _campbell_from_state(state: dict[str, Any]) -> Campbell:
    kw = dict(state)
    if isinstance(kw["params"], dict):
        kw["params"] = _params_from_json(kw["params"])
    for k, v in kw.items():
        if isinstance(v, _np.ndarray):
            kw[k] = _frozen(v)
    return Campbell(**kw)


def _speeds(omega_ratio: object) -> _np.ndarray:
    r = _checks.vector("omega_ratio", omega_ratio)
    if r.size == 0:
        raise ParameterError("invalid option `omega_ratio` of length 0: must have at least one speed")
    bad = ~_np.isfinite(r) | (r < 0)
    if bad.any():
        i = int(_np.argmax(bad))
        raise ParameterError(f"invalid option `omega_ratio[{i}]` = {float(r[i])!r}: must be finite and >= 0")
    if r.size > 1 and not (_np.diff(r) > 0).all():
        i = int(_np.argmax(~(_np.diff(r) > 0))) + 1
        raise ParameterError(
            f"invalid option `omega_ratio[{i}]` = {float(r[i])!r}: must be greater than omega_ratio[{i - 1}] = "
            f"{float(r[i - 1])!r} (strictly increasing)"
        )
    return r


def _speed_grid(w0: float, omega_ratio: object, omega: object, default_n: int) -> tuple[_np.ndarray, _np.ndarray]:
    """The speeds ``(omega in rad/s, omega/omega0)`` of an analysis over speed, given as
    ``omega_ratio`` or (keyword) ``omega``, not both; default ``linspace(0, 3, default_n)`` of
    omega/omega0. Each checked by :func:`_speeds` (the error names the argument given), and
    ``omega_ratio * omega0`` must not overflow."""
    if omega is not None:
        if omega_ratio is not None:
            raise ParameterError("invalid option `omega`: give the speeds as `omega` (rad/s) or `omega_ratio`, not both")
        try:
            w = _speeds(omega)
        except ParameterError as exc:
            raise ParameterError(str(exc).replace("`omega_ratio", "`omega")) from None
        r = w / w0
    else:
        r = _speeds(_np.linspace(0.0, 3.0, default_n) if omega_ratio is None else omega_ratio)
        with _np.errstate(over="ignore"):
            w = r * w0
    if not _np.isfinite(w).all():
        i = int(_np.argmax(~_np.isfinite(w)))
        raise ParameterError(
            f"invalid option `omega_ratio[{i}]` = {float(r[i])!r}: omega = omega_ratio * omega0 overflows"
        )
    return w, r


def _as_ratio(exc: ParameterError, r: _np.ndarray) -> ParameterError:
    """A core error about ``speeds[i]`` (rad/s) as the user gave it: ``omega_ratio[i]``."""
    import re

    m = re.match(r"invalid option `speeds\[(\d+)\]` = [^:]*: (.*)", str(exc), re.S)
    if m is None:
        return exc
    i = int(m.group(1))
    return ParameterError(f"invalid option `omega_ratio[{i}]` = {float(r[i])!r}: {m.group(2)}")


def _critical(
    p: Union[Params, System], lo: float, hi: float, ratio: tuple[float, float], fn: Any = None
) -> Any:
    """``_abbsim._critical_speeds`` (or ``fn``) with the range errors named as the user gave
    them (``omega_ratio``, a ratio of omega0, not the core's ``lo``/``hi`` in rad/s)."""
    try:
        return (fn or _abbsim._critical_speeds)(p, lo, hi)
    except ParameterError as exc:
        text = str(exc)
        for end, name, value in (("lo", "start", ratio[0]), ("hi", "end", ratio[1])):
            if text.startswith(f"invalid option `{end}` ="):
                rule = text.split(": ", 1)[1] if ": " in text else text
                raise ParameterError(f"invalid option `omega_ratio` range {name} = {value!r}: {rule}") from None
        raise


def campbell(
    p: Union[Params, System], omega_ratio: object = None, balancer: bool = False, *, omega: object = None
) -> Campbell:
    """Campbell diagram of ``p``: stationary-frame whirl frequencies, whirl direction and damping of
    every mode at each spin speed, tracked into lines.

    Parameters
    ----------
    p : Params or System
        The system (its rotor; with ``balancer=True`` also its balls). For a System omega0 is
        ``p.omega0`` (its lowest undamped natural frequency), and ``modes`` its rotor's
        coordinates.
    omega_ratio : array_like, shape (k,), optional
        Spin speeds omega/omega0, finite, >= 0, strictly increasing. Default ``linspace(0, 3, 61)``.
    omega : array_like, shape (k,), optional (keyword)
        The spin speeds in rad/s instead of ``omega_ratio`` (not both): used as given.
    balancer : bool, optional
        False (default): the rotor alone, ``modes`` = its coordinates (4 for the paper's rotor).
        True: the rotor with its balls about the balanced state (needs ``n_balls >= 1``).

    Returns
    -------
    Campbell
        With ``.omega`` (k,) rad/s, ``.frequency`` (k, modes) rad/s ascending per speed,
        ``.whirl``, ``.log_dec``, ``.damping_ratio``, ``.rotor_share``, ``.ball_share``,
        ``.stable``, ``.line`` and ``.critical`` (forward critical speeds in the range, rotor
        alone, also with ``balancer=True``).

    Raises
    ------
    ParameterError
        Empty, non-finite, negative or non-increasing ``omega_ratio``; ``balancer=True`` with
        ``n_balls = 0``.
    NoEquilibriumError
        ``balancer=True`` and the balls cannot balance the rotor.

    Examples
    --------
    >>> import abbsim, numpy as np
    >>> p = abbsim.Params.paper()
    >>> c = abbsim.campbell(p, omega_ratio=np.linspace(0, 3, 31))
    >>> c.frequency.shape
    (31, 4)
    >>> sorted(str(w) for w in set(c.whirl[0]))
    ['backward', 'forward']
    >>> cb = abbsim.campbell(p, omega_ratio=[0.5, 1.5], balancer=True)
    >>> bool(np.allclose(cb.rotor_share + cb.ball_share, 1.0, equal_nan=True))
    True
    """
    p = _checks.system_or_params(p)
    if not isinstance(balancer, (bool, _np.bool_)):
        raise ParameterError(f"invalid option `balancer` = {balancer!r}: must be True or False")
    omega, r = _speed_grid(float(p.omega0), omega_ratio, omega, 61)
    try:
        raw = _abbsim._campbell(p, omega.tolist(), bool(balancer))
    except ParameterError as exc:
        raise _as_ratio(exc, r) from None
    k = len(omega)
    crit = (
        _critical(p, float(omega[0]), float(omega[-1]), (float(r[0]), float(r[-1])))
        if k > 1
        else _np.zeros(0)
    )
    return Campbell(
        params=p,
        balancer=bool(balancer),
        omega=_frozen(omega),
        frequency=_frozen(raw.frequency),
        eigenvalue=_frozen(raw.eigenvalue),
        eigenvalue_rotating=_frozen(raw.eigenvalue_rotating),
        whirl_code=_frozen(raw.whirl_code),
        log_dec=_frozen(raw.log_dec),
        damping_ratio=_frozen(raw.damping_ratio),
        rotor_share=_frozen(raw.rotor_share),
        ball_share=_frozen(raw.ball_share),
        stable=_frozen(raw.stable),
        line=_frozen(raw.line),
        critical=_frozen(_np.asarray(crit, dtype=_np.float64)),
    )


def _ratio_range(omega_ratio: object) -> tuple[float, float]:
    """The checked range ``(lo, hi)`` of omega/omega0 of the critical-speed functions."""
    a: object
    b: object
    try:
        a, b = omega_ratio  # type: ignore[misc]
    except (TypeError, ValueError):
        raise ParameterError(
            f"invalid option `omega_ratio` = {omega_ratio!r}: must be a pair (lo, hi) of reals"
        ) from None
    # the one scalar rule (bools and strings refused), as every other option
    lo, hi = _checks.real("omega_ratio[0]", a), _checks.real("omega_ratio[1]", b)
    if not (_np.isfinite(lo) and lo >= 0):
        raise ParameterError(f"invalid option `omega_ratio` range start = {lo!r}: must be finite and >= 0")
    if not (_np.isfinite(hi) and hi > lo):
        raise ParameterError(
            f"invalid option `omega_ratio` range end = {hi!r}: must be finite and greater than the start {lo!r}"
        )
    return lo, hi


def critical_speeds(
    p: Union[Params, System], omega_ratio: Sequence[float] = (0.0, 5.0), *, whirl: bool = False
) -> Any:
    """Synchronous critical speeds of the rotor alone: where a whirl line crosses the 1x line
    (whirl frequency = spin speed), located by Brent's method to 1e-10 relative. For isotropic
    supports the forward lines (the imbalance excites forward whirl only); for anisotropic
    supports every line (the split critical speeds, from the eigenvalues of the rotor's
    stationary-frame matrices: exact for the rotor without balls), since the imbalance then
    excites the backward whirl between them too. The frequencies are damped ones (the
    eigenvalues' imaginary parts).

    Parameters
    ----------
    p : Params or System
        The system (its rotor; for a System omega0 is ``p.omega0``).
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0, ``0 <= lo < hi``. Default (0, 5). A range of
        up to 5 omega0 is scanned at 401 equally spaced speeds; a wider one as finely up to
        about 1.25 omega0 and then in steps of 1 % of the speed (about 1,500 speeds for
        (0, 1e6)); a range that would need more than 20,000 speeds is refused. Crossings closer
        together than the scan spacing can be missed.
    whirl : bool, optional (keyword)
        Also return the whirl direction of the mode at each critical speed ("forward",
        "backward" or "mixed": a mode whose orbits are lines, or whose pairs disagree).

    Returns
    -------
    ndarray, shape (c,)
        Critical speeds, rad/s, ascending; with ``whirl=True`` a pair (speeds, tuple of whirl
        names).

    See Also
    --------
    critical_speeds_per_direction : the per-direction approximation the literature prints.

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper().replace(c_t=0.0, c_r=0.0)
    >>> w = abbsim.critical_speeds(p, omega_ratio=(0.0, 5.0))
    >>> len(w), bool(abbsim.natural_frequencies(p)[0] < w[0] < p.omega0)
    (1, True)
    """
    p = _checks.system_or_params(p)
    lo, hi = _ratio_range(omega_ratio)
    w0 = p.omega0
    if not isinstance(whirl, (bool, _np.bool_)):
        raise ParameterError(f"invalid option `whirl` = {whirl!r}: must be True or False")
    if whirl:
        w, names = _critical(p, lo * w0, hi * w0, (lo, hi), _abbsim._critical_speeds_whirl)
        return _np.asarray(w, dtype=_np.float64), tuple(names)
    return _np.asarray(_critical(p, lo * w0, hi * w0, (lo, hi)), dtype=_np.float64)


def critical_speeds_per_direction(
    p: Union[Params, System], omega_ratio: Sequence[float] = (0.0, 5.0)
) -> dict[str, _np.ndarray]:
    """The per-direction approximation of the critical speeds that the literature prints for
    anisotropic supports (e.g. Rodrigues et al., ENOC 2008, sqrt(k_x/M) per direction): the
    forward critical speeds of the isotropic rotor with the x-direction supports in both
    directions, and of the one with the y-direction supports, each **undamped** and with the
    rotor's gyroscopic terms. An approximation for comparison with published values, not the
    rotor's critical speeds (:func:`critical_speeds` gives those; the two agree for a rotor
    without gyroscopic coupling, e.g. the Jeffcott rotor).

    Parameters
    ----------
    p : Params or System
        A system with anisotropic supports.
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0, as :func:`critical_speeds`.

    Returns
    -------
    dict
        ``{"x": ndarray, "y": ndarray}``: the x-direction and y-direction critical speeds, rad/s.

    Raises
    ------
    ParameterError
        For isotropic supports (named ``supports``), or a bad range.
    """
    p = _checks.system_or_params(p)
    lo, hi = _ratio_range(omega_ratio)
    w0 = p.omega0
    x, y = _critical(p, lo * w0, hi * w0, (lo, hi), _abbsim._critical_speeds_per_direction)
    return {"x": _np.asarray(x, dtype=_np.float64), "y": _np.asarray(y, dtype=_np.float64)}
