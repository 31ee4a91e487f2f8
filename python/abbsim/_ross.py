"""Reading a ROSS rotor (``ross-rotordynamics``, the optional extra ``abbsim[ross]``) as the
stationary-frame matrices abbsim takes.

ROSS is imported only inside the functions here (never by ``import abbsim``); this module
itself needs only numpy.

What ROSS does, checked in its source (ROSS 3.2.0) and by the tests in
``tests/python/test_ross.py``:

* **Equations.** ``ross.Rotor.A(speed)`` is the first-order matrix
  ``[[0, I], [-M^-1 K, -M^-1 (C + speed G)]]`` with ``M = rotor.M(f, speed)``,
  ``K = rotor.K(f, speed)``, ``C = rotor.C(f, speed)``, ``G = rotor.G()`` and, by default,
  ``f = speed`` (bearing tables evaluated synchronously); ``run_modal`` and ``run_campbell``
  take their eigenvalues from it. So ROSS's equations are
  ``M q'' + (C + Omega G) q' + K q = f`` with the spin speed ``Omega`` (rad/s) multiplying
  ``G`` with a plus sign: exactly abbsim's form, and :func:`ross_matrices` returns ROSS's
  ``G`` unchanged. ``G`` is skew; for a disk ``G[alpha, beta] = +Ip``, i.e.
  ``Id alpha'' + Omega Ip beta' = M_x``, ``Id beta'' - Omega Ip alpha' = M_y``: the angular
  momentum of a disk spinning at ``Omega > 0`` about ``+z`` (the sense from ``x`` to ``y``).
  Forward whirl (ROSS's ``"Forward"``) turns from ``x`` to ``y`` like the spin.
* **Coordinates.** ROSS has 6 DOF per shaft node, in the order ``x, y, z, alpha, beta,
  theta`` (``x`` horizontal, ``y`` vertical, ``z`` axial translation; ``alpha`` rotation about
  ``x``, ``beta`` about ``y``, ``theta`` torsion about ``z``), node ``n`` at ROSS indices
  ``6 n ... 6 n + 5``; bearing-support nodes (``n_link``) that are not shaft nodes carry only
  ``x, y, z``, after all shaft nodes. The axial (``z``) and torsional (``theta``) DOFs
  decouple from the lateral ones in ``M``, ``K``, ``C`` and ``G`` of every ROSS element (its
  shaft element adds them as separate blocks, bearings act on ``z`` alone with ``kzz, czz,
  mzz``); :func:`ross_matrices` checks that the coupling blocks are zero and drops those DOFs.
* **Tilt sign.** ROSS's beam element has ``M[x0, beta0] = +m2``, ``M[y0, alpha0] = -m2`` and
  ``K[x0, beta0] = +k2``, ``K[y0, alpha0] = -k2`` (``m2, k2 > 0``): a cantilever clamped at node
  0 and pushed by ``F_x`` at node 1 deflects ``x1 = F L^3 / (3 EI) > 0`` with
  ``beta1 = F L^2 / (2 EI) > 0``, pushed by ``F_y`` it deflects ``y1 > 0`` with ``alpha1 < 0``.
  So ``beta = +dx/dz`` and ``alpha = -dy/dz``: a point of the node's plane at axial distance
  ``z`` moves by ``(z beta, -z alpha)``, the right-handed convention, which is abbsim's
  (``ia = alpha``, ``ib = beta``). No sign is changed.
* **Damping.** ``C`` holds what ROSS puts in its ``C``: the bearings' and seals' damping and
  the rotor's own damping (``alpha M0 + beta K0``, modal damping, or the elements' damping).
  ROSS applies all of it to absolute (stationary-frame) velocities, so ``C`` here does too;
  the rotor's own part is also returned alone as ``C_rotor`` for a caller who wants to treat
  it as rotating (material) damping instead, which ROSS does not.
* **Speed-dependent bearings.** A ROSS bearing coefficient may be tabulated over the rotor
  speed, over the whirl frequency, or both (``BearingElement(..., speed=..., frequency=...)``,
  fluid-film bearings, seals, magnetic bearings). abbsim's matrices are constants, so with
  ``speed=None`` such a bearing is refused (:class:`abbsim.ParameterError` naming it and its
  node); with ``speed=w`` every coefficient is evaluated as ROSS's own ``run_modal(speed=w)``
  does: at rotor speed ``w`` and whirl frequency ``w`` (synchronous), and the matrices are
  valid at that speed only. A table whose values are all equal counts as constant. Only the
  lateral coefficients matter (``kzz, czz, mzz`` act on the dropped axial DOF).
* **Not read.** ``rotor.Ksdt()`` (stiffness times angular acceleration, only in ROSS's time
  integration with a speed ramp), a ``ross.MultiRotor`` (gear-coupled shafts spinning at
  different speeds: refused).

Axisymmetry: a matrix is axisymmetric when it commutes with the rotation of each node's
``(x, y)`` and ``(alpha, beta)`` pairs by 90 degrees about the axis (isotropic bearings
``kxx == kyy``, ``kxy == -kyx``, and the same for ``c`` and ``m``). :func:`ross_matrices` reports
it (``"axisymmetric"``, with the largest violation per matrix and where it is); it does not
refuse an anisotropic rotor itself. ``abbsim.Rotor.from_ross`` takes anisotropic bearings (``K``
and ``C``: the spinning-frame equations are then periodic, docs/guide/anisotropic.rst) and
refuses a mass or gyroscopic matrix that is not axisymmetric.
"""

from __future__ import annotations

import math
from typing import Any, Optional, cast

import numpy as _np

from ._abbsim import ParameterError

__all__ = ["AXISYMMETRY_RTOL", "axisymmetry", "ross_matrices"]

#: Relative size (to the matrix's largest entry) below which a coupling or asymmetry counts as
#: zero: ROSS assembles exact zeros there, so anything above rounding is real.
AXISYMMETRY_RTOL = 1e-12

_LATERAL = ("x", "y", "alpha", "beta")
_OTHER = ("z", "theta")
# the lateral coefficients of a ROSS bearing (kzz, czz, mzz act on the axial DOF only)
_LATERAL_COEFFICIENTS = tuple(f"{k}{ij}" for k in "kcm" for ij in ("xx", "yy", "xy", "yx"))
# whirl frequencies / speeds (rad/s) at which a bearing of unknown kind is probed
_PROBES = (0.0, 1.0, 37.0, 314.0, 2718.0)


def _ross() -> Any:
    try:
        import ross  # type: ignore[import-not-found, import-untyped, unused-ignore]
    except ImportError as exc:  # the optional extra is missing
        raise ImportError(
            "reading a ROSS rotor needs ROSS (`pip install ross-rotordynamics`, or the extra "
            "`abbsim[ross]`); ROSS 3.x requires CPython >= 3.13"
        ) from exc
    return ross


def _bearing_name(b: Any) -> str:
    tag = getattr(b, "tag", None)
    kind = type(b).__name__
    return f"{kind} {tag!r} at node {b.n}" if tag else f"{kind} at node {b.n}"


def _varying(coefficient: Any) -> bool:
    """True where a ROSS ``BearingCoefficient`` is a table whose values differ."""
    kind = getattr(coefficient, "kind", "constant")
    if kind == "constant":
        return False
    values = _np.asarray(getattr(coefficient, "values", []), dtype=float)
    return values.size > 1 and not bool(_np.all(values == values.flat[0]))


def _speed_dependent(b: Any) -> Optional[str]:
    """Which lateral coefficients of bearing ``b`` depend on speed or whirl frequency (a short
    description), or None."""
    names = [c for c in _LATERAL_COEFFICIENTS if hasattr(b, f"{c}_interpolated")]
    if names:
        varying = [c for c in names if _varying(getattr(b, f"{c}_interpolated"))]
        if not varying:
            return None
        axes = [a for a in ("speed", "frequency") if getattr(b, a, None) is not None]
        return f"{', '.join(varying)} tabulated over {' and '.join(axes) or 'an axis'}"
    # an element that does not follow BearingElement's coefficient tables: probe it
    ref = [_np.asarray(f(0.0, 0.0), dtype=float) for f in (b.K, b.C, b.M)]
    for w in _PROBES[1:]:
        for f, r in zip((b.K, b.C, b.M), ref):
            if not _np.array_equal(_np.asarray(f(w, w), dtype=float), r):
                return f"its matrices change between speed 0 and {w:g} rad/s"
    return None


def _check_speed(speed: object) -> Optional[float]:
    if speed is None:
        return None
    if isinstance(speed, bool) or not isinstance(speed, (int, float, _np.integer, _np.floating)):
        raise ParameterError(f"invalid option `speed` = {speed!r}: must be a real number (rad/s) or None")
    w = float(cast(float, speed))
    if not math.isfinite(w) or w < 0.0:
        raise ParameterError(f"invalid option `speed` = {w!r}: must be finite and >= 0 (rad/s)")
    return w


def _rotation(layout: _np.ndarray, n: int) -> _np.ndarray:
    """The 90-degree rotation about the axis, on every node's (x, y) and (alpha, beta) pairs:
    ``(x, y) -> (-y, x)``; a node without tilts has only the translation pair."""
    j = _np.zeros((n, n))
    for ix, iy, ia, ib in layout:
        for u, v in ((ix, iy), (ia, ib)):
            if u >= 0:
                j[v, u] = 1.0
                j[u, v] = -1.0
    return j


def axisymmetry(
    matrices: dict[str, _np.ndarray], layout: _np.ndarray, node_numbers: Optional[_np.ndarray] = None
) -> dict[str, Any]:
    """How far stationary-frame matrices are from axisymmetric.

    A matrix ``A`` is axisymmetric when it commutes with the rotation ``J`` by 90 degrees of
    every node's ``(x, y)`` and ``(alpha, beta)`` pairs about the axis (then with the rotation
    by any angle, ``cos(phi) I + sin(phi) J``). For each matrix the violation is
    ``max |A J - J A| / max |A|`` (0 for a zero matrix), with the row where it is largest.

    Parameters
    ----------
    matrices : dict of str to ndarray, each (n, n)
        e.g. ``{"M": M, "K": K, "C": C, "G": G}``.
    layout : ndarray of int, shape (k, 4)
        Per node the indices ``[ix, iy, ia, ib]`` (``-1`` for a node without tilts).
    node_numbers : ndarray of int, shape (k,), optional
        The nodes' own numbers, to name them (default ``0 .. k-1``).

    Returns
    -------
    dict
        ``"axisymmetric"`` (bool: every violation <= :data:`AXISYMMETRY_RTOL`),
        ``"violation"`` (dict matrix -> float), ``"worst"`` (dict matrix ->
        ``(node, dof, value)``: the node number, ``"x"``/``"y"``/``"alpha"``/``"beta"`` and the
        violation there, or None where it is 0).
    """
    layout = _np.asarray(layout, dtype=_np.int64)
    numbers = _np.arange(len(layout)) if node_numbers is None else _np.asarray(node_numbers)
    n = next(iter(matrices.values())).shape[0]
    j = _rotation(layout, n)
    where: dict[int, tuple[int, str]] = {}
    for node, row in zip(numbers, layout):
        for dof, i in zip(_LATERAL, row):
            if i >= 0:
                where[int(i)] = (int(node), dof)
    violation: dict[str, float] = {}
    worst: dict[str, Any] = {}
    for name, a in matrices.items():
        a = _np.asarray(a, dtype=float)
        scale = float(_np.max(_np.abs(a))) if a.size else 0.0
        if scale == 0.0:
            violation[name], worst[name] = 0.0, None
            continue
        d = _np.abs(a @ j - j @ a) / scale
        i = int(_np.argmax(_np.max(d, axis=1)))
        v = float(d[i].max())
        violation[name] = v
        node, dof = where.get(i, (-1, "?"))
        worst[name] = (node, dof, v) if v > 0.0 else None
    return {
        "axisymmetric": all(v <= AXISYMMETRY_RTOL for v in violation.values()),
        "violation": violation,
        "worst": worst,
    }


def _dof_names(rotor: Any) -> dict[int, tuple[str, int]]:
    """ROSS global DOF index -> (dof letter, node number), from every element's
    ``dof_global_index`` (keys such as ``"alpha_3"``)."""
    names: dict[int, tuple[str, int]] = {}
    for elm in rotor.elements:
        for key, index in (getattr(elm, "dof_global_index", None) or {}).items():
            letter, node = key.rsplit("_", 1)
            entry = (letter, int(node))
            old = names.setdefault(int(index), entry)
            if old != entry:
                raise ParameterError(
                    f"invalid ROSS rotor: DOF {int(index)} is {old[0]}_{old[1]} in one element and "
                    f"{letter}_{node} in another"
                )
    return names


def ross_matrices(rotor: Any, speed: Optional[float] = None) -> dict[str, Any]:
    """The stationary-frame matrices and node layout of a ``ross.Rotor``, lateral DOFs only.

    The equations they describe are ROSS's own:
    ``M q'' + (C + Omega G) q' + K q = f`` (``Omega`` the spin speed, rad/s; stationary frame,
    ``C`` acting on absolute velocities). See the module docs for ROSS's conventions and how
    they were checked.

    Parameters
    ----------
    rotor : ross.Rotor
        The rotor (not a ``ross.MultiRotor``).
    speed : float, optional
        Rotor speed (rad/s) at which speed- or frequency-dependent bearing coefficients are
        evaluated, as ROSS's ``run_modal(speed=speed)`` does (rotor speed and whirl frequency
        both ``speed``); the matrices are then valid at that speed only. Default None: every
        bearing must be speed-independent.

    Returns
    -------
    dict
        ``"M"``, ``"K"``, ``"C"``, ``"G"`` : ndarray (n, n), SI units (kg, N/m, N s/m, kg m^2 per
        radian of spin...), the lateral DOFs of ROSS's matrices in ROSS's order (per node
        ``x, y, alpha, beta``; support nodes ``x, y``); ``"C_rotor"``: the part of ``C`` that is
        the rotor's own damping (not the bearings'); ``"nodes"`` : ndarray of int (k,), ROSS's
        node numbers; ``"layout"`` : ndarray of int (k, 4), per node ``[ix, iy, ia, ib]`` into
        the matrices (``ia`` rotation about ``x``, ``ib`` about ``y``; ``-1, -1`` for a support
        node without tilts); ``"node_positions"`` : ndarray (k,), axial position (m) of each
        shaft node (NaN for support nodes); ``"dofs"`` : list of str, e.g. ``"alpha_3"``;
        ``"ross_dofs"`` : ndarray of int (n,), each DOF's index in ROSS's full matrices;
        ``"speed"`` : the ``speed`` given (None or float); ``"axisymmetric"``,
        ``"axisymmetry"`` : as :func:`axisymmetry` (the report, not a refusal);
        ``"ross_version"`` : str.

    Raises
    ------
    ParameterError
        ``rotor`` is not a ``ross.Rotor``, or is a ``ross.MultiRotor``; ``speed`` is not a
        finite number >= 0; with ``speed=None``, a bearing whose lateral coefficients depend on
        speed or whirl frequency (named with its node); lateral DOFs coupled to axial or
        torsional ones.
    ImportError
        ROSS is not installed.

    Examples
    --------
    >>> import ross, abbsim._ross  # doctest: +SKIP
    >>> d = abbsim._ross.ross_matrices(ross.rotor_example_6dof())  # doctest: +SKIP
    >>> d["M"].shape, d["layout"][2].tolist(), d["axisymmetric"]  # doctest: +SKIP
    ((28, 28), [8, 9, 10, 11], False)
    """
    ross = _ross()
    if not isinstance(rotor, ross.Rotor):
        raise ParameterError(f"invalid option `rotor` = {type(rotor).__name__}: must be a ross.Rotor")
    multi = getattr(ross, "MultiRotor", None)
    if multi is not None and isinstance(rotor, multi):
        raise ParameterError(
            "invalid option `rotor`: a ross.MultiRotor (shafts coupled by gears spin at different "
            "speeds) cannot be one abbsim rotor"
        )
    w = _check_speed(speed)
    if w is None:
        dependent = [(b, why) for b in rotor.bearing_elements if (why := _speed_dependent(b)) is not None]
        if dependent:
            b, why = dependent[0]
            rest = [_bearing_name(o) for o, _ in dependent[1:]]
            others = f"; also the {', '.join(rest[:3])}" if rest else ""
            others += f" and {len(rest) - 3} more" if len(rest) > 3 else ""
            raise ParameterError(
                f"invalid option `rotor`: the {_bearing_name(b)} is speed-dependent ({why}){others}; "
                f"abbsim's matrices are constant: pass `speed=` (rad/s) to take the coefficients at "
                f"one speed, as ROSS's run_modal(speed=...) does"
            )
        f = s = 0.0
    else:
        f = s = w
    full = {
        "M": _np.asarray(rotor.M(f, s), dtype=float),
        "K": _np.asarray(rotor.K(f, s), dtype=float),
        "C": _np.asarray(rotor.C(f, s), dtype=float),
        "G": _np.asarray(rotor.G(), dtype=float),
    }
    c_rotor = _np.asarray(getattr(rotor, "C0", _np.zeros_like(full["C"])), dtype=float)
    ndof = int(rotor.ndof)
    for name, a in full.items():
        if a.shape != (ndof, ndof) or not _np.isfinite(a).all():
            raise ParameterError(
                f"invalid ROSS rotor: its matrix {name} has shape {a.shape} (expected ({ndof}, {ndof})) "
                f"or non-finite entries"
            )
    names = _dof_names(rotor)
    if sorted(names) != list(range(ndof)):
        missing = sorted(set(range(ndof)) - set(names))
        raise ParameterError(f"invalid ROSS rotor: DOFs {missing[:5]} of {ndof} belong to no element")
    unknown = sorted({letter for letter, _ in names.values()} - set(_LATERAL) - set(_OTHER))
    if unknown:
        raise ParameterError(f"invalid ROSS rotor: DOF kinds {unknown} are not x, y, z, alpha, beta, theta")
    lateral = [i for i in range(ndof) if names[i][0] in _LATERAL]
    other = [i for i in range(ndof) if names[i][0] in _OTHER]
    if other:
        for name, a in full.items():
            scale = float(_np.max(_np.abs(a))) or 1.0
            block = _np.abs(a[_np.ix_(lateral, other)]) + _np.abs(a[_np.ix_(other, lateral)]).T
            v = float(block.max()) / scale
            if v > AXISYMMETRY_RTOL:
                i, k = _np.unravel_index(int(_np.argmax(block)), block.shape)
                li, ok = names[lateral[i]], names[other[k]]
                raise ParameterError(
                    f"invalid ROSS rotor: its matrix {name} couples the lateral DOF {li[0]}_{li[1]} "
                    f"to {ok[0]}_{ok[1]} (|coupling| = {v:.3g} of its largest entry); abbsim takes the "
                    f"lateral DOFs only"
                )
    sel = _np.ix_(lateral, lateral)
    out: dict[str, Any] = {k: _np.ascontiguousarray(a[sel]) for k, a in full.items()}
    out["C_rotor"] = _np.ascontiguousarray(c_rotor[sel]) if c_rotor.shape == (ndof, ndof) else _np.zeros_like(out["C"])
    position = {ross_i: red_i for red_i, ross_i in enumerate(lateral)}
    node_numbers = sorted({node for _, node in names.values()})
    layout = _np.full((len(node_numbers), 4), -1, dtype=_np.int64)
    index = {(letter, node): i for i, (letter, node) in names.items()}
    for row, node in enumerate(node_numbers):
        for col, letter in enumerate(_LATERAL):
            at = index.get((letter, node))
            if at is not None:
                layout[row, col] = position[at]
        if layout[row, 0] < 0 or layout[row, 1] < 0 or (layout[row, 2] < 0) != (layout[row, 3] < 0):
            raise ParameterError(
                f"invalid ROSS rotor: node {node} has lateral DOFs {layout[row].tolist()} "
                f"(needs x and y, and alpha with beta)"
            )
    shaft_nodes = [int(n) for n in rotor.nodes]
    pos = {int(n): float(z) for n, z in zip(rotor.nodes, rotor.nodes_pos)}
    out["nodes"] = _np.asarray(node_numbers, dtype=_np.int64)
    out["layout"] = layout
    out["node_positions"] = _np.asarray([pos.get(n, math.nan) if n in shaft_nodes else math.nan for n in node_numbers])
    out["dofs"] = [f"{names[i][0]}_{names[i][1]}" for i in lateral]
    out["ross_dofs"] = _np.asarray(lateral, dtype=_np.int64)
    out["speed"] = w
    report = axisymmetry({k: out[k] for k in ("M", "K", "C", "G")}, layout, out["nodes"])
    out["axisymmetric"] = report["axisymmetric"]
    out["axisymmetry"] = report
    out["ross_version"] = str(getattr(ross, "__version__", "unknown"))
    return out
