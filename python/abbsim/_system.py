"""Your own rotor: ``abbsim.Rotor``, ``Balancer``, ``Imbalance``, ``System`` (compiled, in
``abbsim._abbsim``), the typed balanced state of a system (:class:`BalancedState`) and the
system file format ``abbsim-system/1`` (:func:`save_system`, :func:`load_system`).

The file format (also the command line's ``--system``): a JSON (``.json``) or TOML (``.toml``)
file that names an ``.npz`` matrix file (path relative to the JSON/TOML file's directory) with
arrays ``M``, ``K`` (n x n float64) and optional ``C``, ``C_rot``, ``G`` (a missing one is zero),
stored unscaled. Keys: ``format = "abbsim-system/1"`` (required), ``matrices`` (required),
``omega`` (rad/s, required), ``polar_inertia`` (kg m^2, optional), ``coords`` (optional names),
``nodes`` (required: ``name`` optional, ``translation = [ix, iy]``, ``tilt = [ia, ib]``
optional), ``balancers`` (``node``, ``n_balls``, ``ball_mass``, ``radius``, ``drag``,
``offset`` optional, ``tilt_terms`` optional), ``imbalances`` (``node``, ``me``, ``phase``,
``couple``, ``couple_phase``, ``polar_inertia``, all but the first two optional), ``scales``
(optional: ``mass``, ``stiffness``, ``damping``, ``damping_rotating``, ``gyroscopic``). Unknown
keys are an error naming the key; every check of ``Rotor.from_matrices`` and ``System`` applies
on loading. Everything SI, stationary frame.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Optional, Union

import numpy as _np

from . import _value
from ._abbsim import Balancer, Imbalance, ParameterError, Rotor, System

__all__ = ["BalancedState", "FORMAT", "load_system", "save_system"]

#: The format string of a system file.
FORMAT = "abbsim-system/1"

_TOP = {"format", "matrices", "omega", "polar_inertia", "coords", "nodes", "balancers", "imbalances", "scales"}
_NODE = {"name", "translation", "tilt"}
_BALANCER = {"node", "n_balls", "ball_mass", "radius", "drag", "offset", "tilt_terms"}
_IMBALANCE = {"node", "me", "phase", "couple", "couple_phase", "polar_inertia"}
_SCALES = {"mass", "stiffness", "damping", "damping_rotating", "gyroscopic"}
_MATRICES = ("M", "K", "C", "C_rot", "G")


def _frozen(a: Any) -> _np.ndarray:
    a = _np.ascontiguousarray(_np.asarray(a, dtype=_np.float64))
    a.setflags(write=False)
    return a


@dataclass(frozen=True, repr=False)
class BalancedState:
    """The balanced state of a :class:`System`: the equilibrium in the spinning frame with the
    balls at rest relative to the rotor and every race centre on the axis.

    Where the balls cancel the imbalance in every rotor row (a balancer in the plane of the
    imbalance) the rotor is at rest on the axis everywhere; otherwise (a balancer off the
    imbalance's plane, imbalance at several nodes of a flexible rotor) the rest of the rotor
    keeps a **residual whirl**: a synchronous whirl, constant in the spinning frame.

    Attributes
    ----------
    phi : ndarray, shape (n_balls,)
        Ball angles, rad, balancer by balancer, in the spinning frame (from its x axis).
    q : ndarray, shape (ndof,)
        The whole balanced state (rotor coordinates, then the ball angles), m and rad; the
        rates are zero.
    rotor : ndarray, shape (rotor_ndof,)
        Its rotor part: the residual whirl, spinning frame, m and rad (all 0 without one).
    node_names : tuple of str
        The rotor's node names.
    whirl : ndarray, shape (k,)
        Per node, the residual whirl radius ``hypot(x, y)``, m (the node's centre orbits the
        axis at this radius, synchronously, in the stationary frame).
    tilt : ndarray, shape (k,)
        Per node, the residual tilt ``hypot(a, b)``, rad (NaN for a node that does not tilt).
    loads : ndarray, shape (n_balancers, 2)
        The load each balancer's balls cancel, kg m (spinning frame x, y): minus the resultant
        ``m R sum(cos phi, sin phi)`` they supply.
    """

    phi: _np.ndarray
    q: _np.ndarray
    rotor: _np.ndarray
    node_names: tuple[str, ...]
    whirl: _np.ndarray
    tilt: _np.ndarray
    loads: _np.ndarray

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    @property
    def residual_whirl(self) -> float:
        """The largest residual whirl radius over the nodes, m (0 where the balls cancel the
        imbalance everywhere)."""
        return float(self.whirl.max()) if self.whirl.size else 0.0

    def __repr__(self) -> str:
        deg = ", ".join(f"{math.degrees(v):.4g}" for v in self.phi)
        w = ", ".join(f"{n}: {r:.3e}" for n, r in zip(self.node_names[:6], self.whirl[:6]))
        more = ", ..." if len(self.node_names) > 6 else ""
        return f"BalancedState(phi=[{deg}] deg, residual whirl [m]: {{{w}{more}}})"


def balanced_state(system: System) -> BalancedState:
    """The :class:`BalancedState` of ``system`` (see ``abbsim.balanced_equilibrium``)."""
    from . import _abbsim

    phi, rotor, loads = _abbsim._balanced_state(system)
    nodes = system.rotor.nodes
    whirl = _np.array([math.hypot(rotor[n["translation"][0]], rotor[n["translation"][1]]) for n in nodes])
    tilt = _np.array(
        [math.nan if n["tilt"] is None else math.hypot(rotor[n["tilt"][0]], rotor[n["tilt"][1]]) for n in nodes]
    )
    return BalancedState(
        phi=_frozen(phi),
        q=_frozen(_np.concatenate([rotor, phi])),
        rotor=_frozen(rotor),
        node_names=tuple(str(n["name"]) for n in nodes),
        whirl=_frozen(whirl),
        tilt=_frozen(tilt),
        loads=_frozen(_np.asarray(loads, dtype=_np.float64).reshape(-1, 2)),
    )


# ---------------------------------------------------------------------------------------------
# the file format
# ---------------------------------------------------------------------------------------------


def _path(name: str, value: object) -> Path:
    if isinstance(value, (str, PathLike)):
        return Path(value)
    raise ParameterError(f"invalid option `{name}` = {value!r}: must be a path (str or os.PathLike)")


def save_system(system: System, path: Union[str, PathLike[str]], matrices: Optional[Union[str, PathLike[str]]] = None) -> None:
    """Write ``system`` as ``path`` (JSON) and its matrices as an ``.npz`` (``matrices``,
    relative to the JSON file's directory; default ``<stem>.npz`` beside it), unscaled, in the
    abbsim-system/1 format (module docs). Floats are written with ``repr`` (bit for bit)."""
    if not isinstance(system, System):
        raise ParameterError(f"invalid option `system` = {system!r}: must be an abbsim.System")
    p = _path("path", path)
    if p.suffix.lower() != ".json":
        raise ParameterError(f"invalid option `path` = {str(p)!r}: a system is written as .json (TOML is read only)")
    rel = Path(p.stem + ".npz") if matrices is None else _path("matrices", matrices)
    if rel.is_absolute():
        raise ParameterError(f"invalid option `matrices` = {str(rel)!r}: must be relative to the JSON file's directory")
    r = system.rotor
    every = {k: _np.asarray(getattr(r, k), dtype=_np.float64) for k in _MATRICES}
    arrays: dict[str, Any] = {k: v for k, v in every.items() if k in ("M", "K") or v.any()}
    doc: dict[str, Any] = {
        "format": FORMAT,
        "matrices": rel.as_posix(),
        "omega": system.omega,
    }
    if r.polar_inertia is not None:
        doc["polar_inertia"] = r.polar_inertia
    doc["coords"] = list(r.coords)
    doc["nodes"] = [
        {"name": n["name"], "translation": list(n["translation"]), **({"tilt": list(n["tilt"])} if n["tilt"] else {})}
        for n in r.nodes
    ]
    doc["balancers"] = [
        {
            "node": b.node,
            "n_balls": b.n_balls,
            "ball_mass": b.ball_mass,
            "radius": b.radius,
            "drag": b.drag,
            "offset": b.offset,
            **({} if b.tilt_terms is None else {"tilt_terms": b.tilt_terms}),
        }
        for b in system.balancers
    ]
    doc["imbalances"] = [
        {
            "node": m.node,
            "me": m.me,
            "phase": m.phase,
            "couple": m.couple,
            "couple_phase": m.couple_phase,
            "polar_inertia": m.polar_inertia,
        }
        for m in system.imbalances
    ]
    doc["scales"] = dict(system.scales)
    target = p.parent / rel
    # np.savez appends .npz to a name without it; write to the exact name through a handle
    with open(target, "wb") as f:
        _np.savez(f, **arrays)
    p.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def _unknown(where: str, d: dict[str, Any], allowed: set[str]) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise ParameterError(f"invalid option `{where}{extra[0]}`: unknown key (known: {', '.join(sorted(allowed))})")


def _table(where: str, value: object) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ParameterError(f"invalid option `{where}` = {value!r}: must be a table (object)")
    return value


def _list(where: str, value: object) -> list[Any]:
    if not isinstance(value, list):
        raise ParameterError(f"invalid option `{where}` = {value!r}: must be an array")
    return value


def _renamed(where: str, cls: str, make: Any) -> Any:
    """``make()`` with a refusal's ``Balancer.radius`` named as the file's ``balancers[1].radius``."""
    try:
        return make()
    except ParameterError as exc:
        raise ParameterError(str(exc).replace(f"`{cls}.", f"`{where}.")) from None
    except TypeError as exc:  # a key of the right name but the wrong kind of value
        raise ParameterError(f"invalid option `{where}`: {exc}") from None


def load_system(path: Union[str, PathLike[str]]) -> System:
    """Read an abbsim-system/1 file (``.json`` or ``.toml``, module docs) as a :class:`System`.

    Raises
    ------
    ParameterError
        A missing or unknown key (named), the wrong format string, a missing or unreadable
        matrix file, and every refusal of ``Rotor.from_matrices`` / ``System`` (named by field).
    """
    p = _path("path", path)
    try:
        text = p.read_bytes()
    except OSError as exc:
        raise ParameterError(f"invalid option `path` = {str(p)!r}: cannot be read ({exc.strerror})") from None
    suffix = p.suffix.lower()
    try:
        if suffix == ".toml":
            import tomllib

            doc = tomllib.loads(text.decode("utf-8"))
        elif suffix == ".json":
            doc = json.loads(text.decode("utf-8"))
        else:
            raise ParameterError(f"invalid option `path` = {str(p)!r}: must end in .json or .toml")
    except ParameterError:
        raise
    except ImportError:
        raise ParameterError(f"invalid option `path` = {str(p)!r}: reading TOML needs Python >= 3.11 (tomllib)") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise ParameterError(f"invalid option `path` = {str(p)!r}: not valid {suffix[1:].upper()} ({exc})") from None
    doc = _table("(file)", doc)
    _unknown("", doc, _TOP)
    for key in ("format", "matrices", "omega", "nodes"):
        if key not in doc:
            raise ParameterError(f"invalid option `{key}`: missing (required in a system file)")
    if doc["format"] != FORMAT:
        raise ParameterError(f"invalid option `format` = {doc['format']!r}: must be {FORMAT!r}")
    if not isinstance(doc["matrices"], str):
        raise ParameterError(f"invalid option `matrices` = {doc['matrices']!r}: must be a relative path")
    npz = p.parent / doc["matrices"]
    try:
        with _np.load(npz, allow_pickle=False) as z:
            arrays = {k: _np.asarray(z[k]) for k in z.files}
    except (OSError, ValueError) as exc:
        raise ParameterError(f"invalid option `matrices` = {doc['matrices']!r}: cannot be read as .npz ({exc})") from None
    extra = sorted(set(arrays) - set(_MATRICES))
    if extra:
        raise ParameterError(f"invalid option `matrices`: array {extra[0]!r} is not one of M, K, C, C_rot, G")
    for k in ("M", "K"):
        if k not in arrays:
            raise ParameterError(f"invalid option `matrices`: array {k!r} is missing (M and K are required)")
    nodes = []
    for i, n in enumerate(_list("nodes", doc["nodes"])):
        n = _table(f"nodes[{i}]", n)
        _unknown(f"nodes[{i}].", n, _NODE)
        nodes.append(dict(n))
    rotor = Rotor.from_matrices(
        arrays["M"],
        arrays["K"],
        arrays.get("C"),
        arrays.get("C_rot"),
        arrays.get("G"),
        nodes=nodes,
        polar_inertia=doc.get("polar_inertia"),
        coords=doc.get("coords"),
    )
    balancers = []
    for i, b in enumerate(_list("balancers", doc.get("balancers", []))):
        b = _table(f"balancers[{i}]", b)
        _unknown(f"balancers[{i}].", b, _BALANCER)
        for key in ("node", "n_balls", "ball_mass", "radius", "drag"):
            if key not in b:
                raise ParameterError(f"invalid option `balancers[{i}].{key}`: missing")
        balancers.append(_renamed(f"balancers[{i}]", "Balancer", lambda: Balancer(**b)))
    imbalances = []
    for i, m in enumerate(_list("imbalances", doc.get("imbalances", []))):
        m = _table(f"imbalances[{i}]", m)
        _unknown(f"imbalances[{i}].", m, _IMBALANCE)
        for key in ("node", "me"):
            if key not in m:
                raise ParameterError(f"invalid option `imbalances[{i}].{key}`: missing")
        imbalances.append(_renamed(f"imbalances[{i}]", "Imbalance", lambda: Imbalance(**m)))
    scales = _table("scales", doc.get("scales", {}))
    _unknown("scales.", scales, _SCALES)
    return System(rotor, balancers, imbalances, doc["omega"], scales=scales)
