"""Cross-method (independent derivation): the Euler terms of a time-varying spin, with sympy.

``test_sympy_derivation`` derives the paper's equations from the energies with the rotor angle
ωt. Here the rotor angle is a function θ(t) with θ' = ω(t), θ'' = ω̇, everything else as there
(same energies, same δ-bookkeeping, same first-order truncation, regular coordinates
q = (x, y, α, β, φ_1 … φ_n)). What changes:

* θ enters the energies only where ωt did (the space components of the shaft deflection in V and
  of its rate in F; T is written in the spinning frame and depends on ω, not on θ). So the
  energies are the ones of ``energies`` with t replaced by θ/ω (checked: no t is left).
* The total time derivative in Lagrange's equation gains ∂/∂θ · ω + ∂/∂ω · ω̇. The first
  reproduces the ∂/∂t of today's derivation, the second gives the Euler terms: in row k,
  ``ω̇ ∂²T/∂q̇_k∂ω`` (T is quadratic in (q̇, ω), so these are the mass couplings between q_k and
  θ). They are truncated and normalised exactly like the rest.
* Which spin angle is prescribed (form (B) of docs/spin-euler-terms.md): the literal
  substitution makes θ the Euler angle about Z of the paper's sequence (form (A),
  :func:`spin_energies_euler`), whose frame has the spin-axis rate ω(1 − (α² + β²)/2) + α̇β; its
  α̇β does not turn with the configuration. The prescribed angle is the rotation-invariant
  θ_B = θ + ½αβ: T gains ``−½ ω (αβ)˙ ∂²T₀/∂ω²`` (:func:`polar_correction`: J_z ω α̇β →
  ½J_z ω(α̇β − β̇α), each ball's mR² ω α̇β → ½mR² ω(α̇β − β̇α)), the balls' relative mR² φ̇ α̇β
  stays as printed. At constant ω that is a total derivative: every row at ω̇ = 0 is today's
  (checked), and (B) − (A) is −½(J_z, mR²) ω̇ (β, α) in the tilt rows (checked). The (B)
  Lagrangian is invariant under turning the configuration about the spin axis except for the
  printed mR² φ̇ α̇β (checked).
* θ is a coordinate of its own: its Lagrange equation, ``d/dt ∂T/∂ω − ∂(T − V)/∂θ + ∂F/∂ω = τ``,
  is the drive torque τ (about the spin axis, N·m) needed to impose θ(t). V does not depend on θ
  (checked), so τ = d/dt p_θ + ∂F/∂ω with p_θ = ∂T/∂ω, the angular momentum about the axis.

Energy. T (homogeneous quadratic in (q̇, ω): the inertial kinetic energy) and V are those of the
Lagrangian L₂ = T − V truncated after δ², which is what the truncated equations come from. F is
homogeneous quadratic in (q̇, ω) (the shaft's translational damping acts on the inertial
velocity), so the dissipated power is P = Σ q̇_k ∂F/∂q̇_k + ω ∂F/∂ω = 2F. Lagrange's identity
then gives, exactly, ``Σ_k q̇_k E_k + ω E_θ = d(T + V)/dt + P`` for the rows E of L₂.

The truncated equations are not exactly those of L₂ (ERRATA 5: their mass matrix is not
symmetric): the x, y, α, β rows are (those rows keep every order of L₂: their δ⁰ part vanishes
identically and L₂ produces nothing beyond δ²), but each φ row drops its δ² part, written c₂_φ
below (it holds the partner ``mR² α̈ β`` of the α row's ``mR² β φ̈``). Along a solution of the
truncated equations the balance is therefore

    ∫ τ ω dt = Δ(T + V) + ∫ P dt − ∫ Σ_i φ̇_i c₂_φi dt

exactly: the first three terms alone close only to the truncation defect ``Σ φ̇_i c₂_φi``, of
the same order δ² as the vibration energy, relative size mR²/J (the balls' share of the tilt
inertia) and proportional to the balls' rates φ̇ (it vanishes when the balls sit still). No
Lagrangian energy can absorb it: an L whose φ rows lose c₂_φ would change the α, β rows at the
kept order. The test checks the identity symbolically.

Jeffcott (disk kept parallel, α = β ≡ 0, q = (x, y, φ_i)): the exact Lagrangian restricted to
α = β = 0 is a polynomial of degree 2 in (x, y) and needs no truncation; its equations are the
paper's x, y, φ rows at α = β = 0 plus the Euler terms, and its balance
``∫ τ ω dt = Δ(T + V) + ∫ P dt`` is exact (checked symbolically).

The resulting terms are written out in ``docs/spin-euler-terms.md``; the tests below pin them.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Callable, cast

import numpy as np
import sympy as sp


def _load_derivation() -> ModuleType:
    """The sibling module (pytest runs with --import-mode=importlib: no package to import from)."""
    name = "_sympy_derivation_for_spin"
    if name in sys.modules:
        return sys.modules[name]
    path = Path(__file__).with_name("test_sympy_derivation.py")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


D = _load_derivation()
_P, W, T_SYM, DELTA = D._P, D.W, D.T_SYM, D.DELTA
M, m, R, L, EI, J, Jz, EPS, DRAG, CT, CR = _P[:11]
Array = np.ndarray

#: the rotor angle θ (θ' = ω) and the spin's acceleration ω̇ = θ''
TH, WD = sp.symbols("theta omega_dot", real=True)


def spin_energies_euler(order: int | None) -> dict[str, sp.Expr]:
    """The energies of ``energies("regular", order)`` with the rotor angle θ in place of ωt: the
    literal substitution, θ the Euler angle about Z of the paper's sequence (form (A))."""
    e = D.energies("regular", order)
    out = {k: v.subs(T_SYM, TH / W) for k, v in e.items()}
    assert all(T_SYM not in v.free_symbols for v in out.values())
    return cast(dict[str, sp.Expr], out)


def polar_correction(t: sp.Expr, order: int | None) -> sp.Expr:
    """What form (B) adds to a kinetic energy ``t`` of form (A): ``−½ ω (αβ)˙ ∂²T₀/∂ω²``.

    The Euler sequence (θ about Z, α about x', β about y'') gives the frame the spin-axis
    angular velocity Ω_z = ω(1 − (α² + β²)/2) + α̇β: its second-order term α̇β is not invariant
    under turning the configuration about the spin axis (α̇β → (α̇β)' ≠ α̇β when (α, β) is
    rotated), because the Euler angle θ is not. The rotation-invariant spin angle is
    θ_B = θ + ½αβ (Ω_z = ω_B(1 − (α² + β²)/2) + ½(α̇β − β̇α) with ω_B = θ̇_B). Prescribing θ_B
    instead of θ changes the spin rate in T₀ (the O(δ⁰) part of T: ½J_z ω² of the disk,
    ½mR²(ω + φ̇)² of a ball) by −½(αβ)˙; kept to O(δ²), T gains ``−½(αβ)˙ ∂T₀/∂ω``. Of it,
    form (B) takes the part of the spin, ``−½ ω (αβ)˙ ∂²T₀/∂ω²`` (J_z ω α̇β → ½J_z ω(α̇β − β̇α);
    a ball's m R² ω α̇β → ½mR² ω(α̇β − β̇α)), and leaves the balls' relative term
    m R² φ̇ α̇β as printed (the paper's constant-spin equations, ERRATA 5: its part
    ``−½ mR² φ̇ (αβ)˙`` would change the mR² β Σφ̈ of eq. (20)). At constant ω the correction is
    the total derivative ``−d/dt(½ ω αβ ∂²T₀/∂ω²)``: no constant-spin equation changes (checked
    below for every row)."""
    q, qd, _ = D._coordinates("regular")
    al, be, ald, bed = q[2], q[3], qd[2], qd[3]
    small = {v: 0 for v in (*q[:4], *qd[:4], EPS)}  # the δ-scaled quantities
    t0 = t.subs(DELTA, 0) if order is not None else t.subs(small)
    scale = DELTA**2 if order is not None else sp.Integer(1)
    return -sp.Rational(1, 2) * scale * (ald * be + al * bed) * W * sp.diff(t0, W, 2)


def spin_energies(order: int | None) -> dict[str, sp.Expr]:
    """The energies with the prescribed spin angle in its rotation-invariant form (B): those of
    :func:`spin_energies_euler` with :func:`polar_correction` added to T_rot and T_ball."""
    out = dict(spin_energies_euler(order))
    for k in ("T_rot", "T_ball"):
        out[k] = out[k] + polar_correction(out[k], order)
    return out


def ddt(e: sp.Expr, q: list[sp.Symbol], qd: list[sp.Symbol], qdd: list[sp.Symbol]) -> sp.Expr:
    """Total time derivative along (q(t), θ(t)): θ' = ω, ω' = ω̇."""
    chain = sum((sp.diff(e, a) * b for a, b in zip([*q, *qd], [*qd, *qdd])), sp.Integer(0))
    return chain + sp.diff(e, TH) * W + sp.diff(e, W) * WD


def lagrange_spin(
    lag: sp.Expr, diss: sp.Expr, q: list[sp.Symbol], qd: list[sp.Symbol], qdd: list[sp.Symbol]
) -> list[sp.Expr]:
    """Eq. (17) for every coordinate of q and then for θ (the last row: the drive torque)."""
    rows = [
        ddt(sp.diff(lag, qd[k]), q, qd, qdd) - sp.diff(lag, q[k]) + sp.diff(diss, qd[k])
        for k in range(len(q))
    ]
    rows.append(ddt(sp.diff(lag, W), q, qd, qdd) - sp.diff(lag, TH) + sp.diff(diss, W))
    return rows


def _zero(e: sp.Expr) -> bool:
    """e ≡ 0 (expanded; then with sin² + cos² = 1)."""
    d = sp.expand(e)
    return bool(d == 0 or sp.expand(sp.trigsimp(d)) == 0)


@dataclass(frozen=True)
class SpinModel:
    """Symbolic results for one rotor (the rotor part, and one generic ball with angle φ).

    Rows are the coordinates' equations (as in ``test_sympy_derivation``: rotor rows without the
    φ row, ball rows with it); ``torque_*`` the θ rows; ``energy_*``, ``power_*`` T + V and 2F;
    ``defect`` the φ row's dropped part c₂_φ (zero for Jeffcott).
    """

    q: list[sp.Symbol]
    qd: list[sp.Symbol]
    qdd: list[sp.Symbol]
    rotor: list[sp.Expr]
    ball: list[sp.Expr]
    today_rotor: list[sp.Expr]
    today_ball: list[sp.Expr]
    torque_rotor: sp.Expr
    torque_ball: sp.Expr
    energy_rotor: sp.Expr
    energy_ball: sp.Expr
    power_rotor: sp.Expr
    power_ball: sp.Expr
    defect: sp.Expr
    #: Lagrange's identity residual Σ q̇ E + ω E_θ − d(T+V)/dt − P with the untruncated L₂ rows
    identity_rotor: sp.Expr
    identity_ball: sp.Expr


@functools.cache
def stodola_green() -> SpinModel:
    """The paper's rotor, first-order truncated, with θ(t)."""
    q, qd, qdd = D._coordinates("regular")
    e = spin_energies(2)  # the Lagrangian to O(δ²)
    lag_rot, lag_ball = e["T_rot"] - e["V"], e["T_ball"]
    raw_rot = lagrange_spin(lag_rot, e["F_rot"], q[:4], qd[:4], qdd[:4])
    raw_ball = lagrange_spin(lag_ball, e["F_ball"], q, qd, qdd)
    rot, rot_null = D.normalise("regular", q, raw_rot[:4])
    ball, ball_null = D.normalise("regular", q, raw_ball[:5])
    assert all(_zero(z) for z in (*rot_null, *ball_null))
    # today's equations, derived as test_sympy_derivation does (rotor angle ωt)
    e0 = D.energies("regular", 2)
    old_rot = D._lagrange(e0["T_rot"] - e0["V"], e0["F_rot"], q, qd, qdd, 4)
    old_ball = D._lagrange(e0["T_ball"], e0["F_ball"], q, qd, qdd, 5)
    today_rot = D.normalise("regular", q, old_rot)[0]
    today_ball = D.normalise("regular", q, old_ball)[0]
    one = {DELTA: 1}
    defect = D._taylor(raw_ball[4], DELTA, 2)[2]
    energy_rot = (e["T_rot"] + e["V"]).subs(one)
    energy_ball = e["T_ball"].subs(one)
    power_rot, power_ball = 2 * e["F_rot"].subs(one), 2 * e["F_ball"].subs(one)

    def identity(
        raw: list[sp.Expr], qq: list[sp.Symbol], energy: sp.Expr, power: sp.Expr
    ) -> sp.Expr:
        work = sum((v * r for v, r in zip(qd, raw[: len(qq)])), sp.Integer(0)) + W * raw[-1]
        return work.subs(one) - ddt(energy, q, qd, qdd) - power

    return SpinModel(
        q=q,
        qd=qd,
        qdd=qdd,
        rotor=[r.subs(one) for r in rot],
        ball=[b.subs(one) for b in ball],
        today_rotor=[r.subs(one).subs(T_SYM, TH / W) for r in today_rot],
        today_ball=[b.subs(one).subs(T_SYM, TH / W) for b in today_ball],
        torque_rotor=raw_rot[4].subs(one),
        torque_ball=raw_ball[5].subs(one),
        energy_rotor=energy_rot,
        energy_ball=energy_ball,
        power_rotor=power_rot,
        power_ball=power_ball,
        defect=defect,
        identity_rotor=identity(raw_rot, q[:4], energy_rot, power_rot),
        identity_ball=identity(raw_ball, q, energy_ball, power_ball),
    )


@functools.cache
def jeffcott() -> SpinModel:
    """The disk kept parallel (α = β ≡ 0): the exact Lagrangian restricted, no truncation."""
    q, qd, qdd = D._coordinates("regular")
    e = spin_energies(None)
    flat = {v: 0 for v in (q[2], q[3], qd[2], qd[3], qdd[2], qdd[3])}
    e = {k: v.subs(flat) for k, v in e.items()}
    qq, qqd, qqdd = [q[0], q[1], q[4]], [qd[0], qd[1], qd[4]], [qdd[0], qdd[1], qdd[4]]
    lag_rot, lag_ball = e["T_rot"] - e["V"], e["T_ball"]
    raw_rot = lagrange_spin(lag_rot, e["F_rot"], qq[:2], qqd[:2], qqdd[:2])
    raw_ball = lagrange_spin(lag_ball, e["F_ball"], qq, qqd, qqdd)
    today_rot = [
        r.subs(flat).subs(T_SYM, TH / W)
        for r in D._lagrange(*_today(e_flat=flat), q, qd, qdd, 4)[:2]
    ]
    e0 = {k: v.subs(flat) for k, v in D.energies("regular", None).items()}
    today_ball_all = D._lagrange(e0["T_ball"], e0["F_ball"], q, qd, qdd, 5)
    today_ball = [today_ball_all[k].subs(flat).subs(T_SYM, TH / W) for k in (0, 1, 4)]
    energy_rot = e["T_rot"] + e["V"]
    power_rot, power_ball = 2 * e["F_rot"], 2 * e["F_ball"]

    def identity(raw: list[sp.Expr], n: int, energy: sp.Expr, power: sp.Expr) -> sp.Expr:
        work = sum((v * r for v, r in zip(qqd, raw[:n])), sp.Integer(0)) + W * raw[-1]
        return work - ddt(energy, qq, qqd, qqdd) - power

    return SpinModel(
        q=qq,
        qd=qqd,
        qdd=qqdd,
        rotor=raw_rot[:2],
        ball=raw_ball[:3],
        today_rotor=today_rot,
        today_ball=today_ball,
        torque_rotor=raw_rot[2],
        torque_ball=raw_ball[3],
        energy_rotor=energy_rot,
        energy_ball=e["T_ball"],
        power_rotor=power_rot,
        power_ball=power_ball,
        defect=sp.Integer(0),
        identity_rotor=identity(raw_rot, 2, energy_rot, power_rot),
        identity_ball=identity(raw_ball, 3, e["T_ball"], power_ball),
    )


def _today(e_flat: dict[sp.Symbol, int]) -> tuple[sp.Expr, sp.Expr]:
    """Today's (ωt) exact rotor Lagrangian and dissipation, restricted to α = β = 0."""
    e0 = D.energies("regular", None)
    return (e0["T_rot"] - e0["V"]).subs(e_flat), e0["F_rot"].subs(e_flat)


# ---------------------------------------------------------------------------------------------
# the results, written out (docs/spin-euler-terms.md); s = sin φ, c = cos φ


def euler_terms() -> dict[str, list[sp.Expr]]:
    """The ω̇ coefficient of each row: rotor (x, y, α, β), one ball (x, y, α, β, φ), Jeffcott
    rotor (x, y) and ball (x, y, φ)."""
    x, y, al, be, ph = D._coordinates("regular")[0]
    s, c = sp.sin(ph), sp.cos(ph)
    mr2 = m * R**2
    ball_xy = [-m * (y + R * s), m * (x + R * c)]
    ball_phi = mr2 + m * R * (x * c + y * s)
    half = sp.Rational(1, 2)
    return {
        "rotor": [-M * y, M * (x + EPS), (half * Jz - J) * be, (J - half * Jz) * al],
        "ball": [
            *ball_xy,
            mr2 * (c * (be * c - al * s) - half * be),
            mr2 * (c * (al * c + be * s) - half * al),
            ball_phi,
        ],
        "jeffcott_rotor": [-M * y, M * (x + EPS)],
        "jeffcott_ball": [*ball_xy, ball_phi],
    }


def compact_forms() -> dict[str, sp.Expr]:
    """T₂ (rotor, one ball), p_θ = ∂T₂/∂ω and the φ row's dropped δ² part c₂_φ, compactly."""
    (x, y, al, be, ph), (xd, yd, ald, bed, phd), (_, _, aldd, _, _) = D._coordinates("regular")
    s, c = sp.sin(ph), sp.cos(ph)
    half = sp.Rational(1, 2)
    vg = (xd - W * y, yd + W * (x + EPS))
    ox, oy = ald - W * be, bed + W * al  # tilt rates in the body frame, to first order
    oz = W * (1 - (al**2 + be**2) / 2) + ald * be  # Ω_z of the Euler frame, to second order
    polar = ald * be - bed * al  # the rotation-invariant polar product (form (B))
    t_rot = half * M * (vg[0] ** 2 + vg[1] ** 2) + half * J * (ox**2 + oy**2) + half * Jz * (
        W**2 * (1 - al**2 - be**2) + W * polar
    )
    vb = (xd - W * (y + R * s) - R * phd * s, yd + W * (x + R * c) + R * phd * c)
    wz = R * (ox * s - oy * c)  # the ball's out-of-plane velocity
    t_ball = (
        half * m * (vb[0] ** 2 + vb[1] ** 2)
        + half * m * wz**2
        + m * R**2 * (W + phd) * (oz - W)
        - half * m * R**2 * W * (ald * be + al * bed)  # its spin part made invariant, form (B)
    )
    defect = m * R**2 * (
        aldd * be + ald * bed - half * WD * (al**2 + be**2) - W * (al * ald + be * bed)
    ) - m * R**2 * (ox * s - oy * c) * (ox * c + oy * s)
    return {
        "T_rot": t_rot,
        "T_ball": t_ball,
        "p_rot": sp.diff(t_rot, W),
        "p_ball": sp.diff(t_ball, W),
        "defect": defect,
    }


# ---------------------------------------------------------------------------------------------
# symbolic checks


def test_cross_method_spin_equations_reduce_to_today_at_zero_omega_dot() -> None:
    """With θ(t) in place of ωt every row is today's row plus ω̇ × (a function of q alone):
    linear in ω̇, and at ω̇ = 0 identical (symbolically) to the derivation of
    ``test_sympy_derivation`` (Stodola–Green) and to the exact ωt Lagrangian (Jeffcott)."""
    for model in (stodola_green(), jeffcott()):
        for rows, today in ((model.rotor, model.today_rotor), (model.ball, model.today_ball)):
            assert len(rows) == len(today)
            for k, (row, old) in enumerate(zip(rows, today)):
                assert _zero(row.subs(WD, 0) - old), k
                assert _zero(sp.diff(row, WD, 2)), k
                free = sp.diff(row, WD).free_symbols
                assert not free & {*model.qd, *model.qdd, TH, W}, (k, free)


def test_cross_method_euler_terms_are_the_documented_ones() -> None:
    terms = euler_terms()
    sg, jf = stodola_green(), jeffcott()
    pairs = (
        (sg.rotor, terms["rotor"]),
        (sg.ball, terms["ball"]),
        (jf.rotor, terms["jeffcott_rotor"]),
        (jf.ball, terms["jeffcott_ball"]),
    )
    for rows, expected in pairs:
        for k, (row, e) in enumerate(zip(rows, expected, strict=True)):
            assert _zero(sp.diff(row, WD) - e), (k, sp.factor(sp.expand(sp.diff(row, WD))))


@functools.cache
def stodola_green_euler_rows() -> tuple[list[sp.Expr], list[sp.Expr]]:
    """The rotor rows and one ball's rows of form (A): the literal θ(t) substitution in the
    paper's Lagrangian (:func:`spin_energies_euler`), truncated and normalised the same way."""
    q, qd, qdd = D._coordinates("regular")
    e = spin_energies_euler(2)
    raw_rot = lagrange_spin(e["T_rot"] - e["V"], e["F_rot"], q[:4], qd[:4], qdd[:4])
    raw_ball = lagrange_spin(e["T_ball"], e["F_ball"], q, qd, qdd)
    rot = D.normalise("regular", q, raw_rot[:4])[0]
    ball = D.normalise("regular", q, raw_ball[:5])[0]
    one = {DELTA: 1}
    return [r.subs(one) for r in rot], [b.subs(one) for b in ball]


def test_cross_method_forms_a_and_b_differ_by_the_symmetric_polar_term_only() -> None:
    """Form (B) minus form (A), row by row: ``−½ ω̇ (J_z β, J_z α)`` in the rotor's (α, β) rows
    and ``−½ ω̇ mR² (β, α)`` in each ball's, nothing in any other row and nothing at ω̇ = 0:
    (A) − (B) is the symmetric (J_z/2)[[0, 1], [1, 0]] ω̇ of docs/spin-euler-terms.md (with
    J_z + n mR² when the balls are counted)."""
    sg = stodola_green()
    rot_a, ball_a = stodola_green_euler_rows()
    x, y, al, be, _ = sg.q
    half = sp.Rational(1, 2)
    want_rot = [0, 0, -half * Jz * WD * be, -half * Jz * WD * al]
    want_ball = [0, 0, -half * m * R**2 * WD * be, -half * m * R**2 * WD * al, 0]
    for rows_b, rows_a, want in ((sg.rotor, rot_a, want_rot), (sg.ball, ball_a, want_ball)):
        for k, (b, a, w) in enumerate(zip(rows_b, rows_a, want, strict=True)):
            assert _zero(b - a - w), (k, sp.factor(sp.expand(b - a)))
            assert _zero((b - a).subs(WD, 0)), k


def _rotation(gamma: sp.Symbol) -> dict[sp.Symbol, sp.Expr]:
    """Turning the configuration about the spin axis by γ: (x, y), (α, β) and their rates
    rotated, φ → φ + γ (its rates unchanged)."""
    (x, y, al, be, ph), (xd, yd, ald, bed, _), _ = D._coordinates("regular")
    c, s = sp.cos(gamma), sp.sin(gamma)
    out: dict[sp.Symbol, sp.Expr] = {ph: ph + gamma}
    for u, v in ((x, y), (al, be), (xd, yd), (ald, bed)):
        out[u] = c * u - s * v
        out[v] = s * u + c * v
    return out


def test_analytic_form_b_is_rotation_invariant_but_for_the_printed_ball_term() -> None:
    """The Lagrangian of form (B), turned by γ about the spin axis (ε = 0: the imbalance turns
    with the configuration by its phase): the rotor's T₂ and V₂, F and every ω-dependent term
    are invariant, so are p_θ = ∂T₂/∂ω and the Euler terms; the only term that is not is the
    balls' relative m R² φ̇ α̇β of the paper's Euler sequence, whose symmetric part
    ½mR²φ̇ d(αβ)/dt changes (it is what gives eq. (20)'s mR² β Σφ̈ without a β-row partner, a
    constant-spin term that stays as printed). Form (A) is not invariant in its spin terms
    either: ½J_z ω d(αβ)/dt (rotor) and ½mR² ω d(αβ)/dt (ball) on top."""
    cf = compact_forms()
    g = sp.Symbol("gamma", real=True)
    rot = _rotation(g)
    (x, y, al, be, ph), (xd, yd, ald, bed, phd), _ = D._coordinates("regular")
    no_eps = {EPS: 0}
    half = sp.Rational(1, 2)
    sym = ald * be + al * bed  # d(αβ)/dt

    def change(e: sp.Expr) -> sp.Expr:
        e = e.subs(no_eps)
        return sp.expand_trig(e.subs(rot, simultaneous=True)) - e

    ball_rel = half * m * R**2 * phd * sym  # the non-invariant part of the printed term
    assert _zero(change(cf["T_rot"]))
    assert _zero(change(cf["T_ball"] - ball_rel))
    assert not _zero(change(cf["T_ball"]))
    for e in (cf["p_rot"], cf["p_ball"]):
        assert _zero(change(e))
    k, kc, kr = 12 * EI / L**3, 6 * EI / L**2, 4 * EI / L
    v2 = k * (x**2 + y**2) / 2 + kc * (al * y - be * x) + kr * (al**2 + be**2) / 2
    assert _zero(change(v2))
    e = {kk: vv.subs(DELTA, 1) for kk, vv in spin_energies(2).items()}
    for f in (e["F_rot"], e["F_ball"]):
        assert _zero(change(f))
    # form (A): the rotor's and the balls' spin terms are not invariant, by J_z ω α̇β's and
    # mR² ω α̇β's symmetric parts
    t_rot_a = cf["T_rot"] + half * Jz * W * sym
    t_ball_a = cf["T_ball"] + half * m * R**2 * W * sym
    assert not _zero(change(t_rot_a))
    assert not _zero(change(t_ball_a - ball_rel))
    ea = {kk: vv.subs(DELTA, 1) for kk, vv in spin_energies_euler(2).items()}
    assert _zero(ea["T_rot"] - t_rot_a)
    assert _zero(ea["T_ball"] - t_ball_a)


def test_cross_method_energies_torque_and_defect_are_the_documented_ones() -> None:
    """T₂ + V₂ and 2F are free of θ; T₂, p_θ (so τ = dp_θ/dt + ∂F/∂ω) and c₂_φ equal the compact
    forms of the note; Jeffcott's are the same at α = β = 0 (J_z ω²/2 and no defect)."""
    cf = compact_forms()
    sg = stodola_green()
    q, qd, qdd = sg.q, sg.qd, sg.qdd
    e = {k: v.subs(DELTA, 1) for k, v in spin_energies(2).items()}
    for v in (e["V"], e["F_rot"]):
        assert sp.simplify(sp.diff(v, TH)) == 0
    x, y, al, be, ph = q
    k, kc, kr = 12 * EI / L**3, 6 * EI / L**2, 4 * EI / L
    v2 = k * (x**2 + y**2) / 2 + kc * (al * y - be * x) + kr * (al**2 + be**2) / 2
    assert _zero(e["V"] - v2)
    i_rot = Jz * (1 - al**2 - be**2) + J * (al**2 + be**2) + M * ((x + EPS) ** 2 + y**2)
    sn, cs = sp.sin(ph), sp.cos(ph)
    i_ball = m * ((x + R * cs) ** 2 + (y + R * sn) ** 2) + m * R**2 * (
        (be * sn + al * cs) ** 2 - al**2 - be**2
    )
    assert _zero(sp.diff(cf["p_rot"], W) - i_rot) and _zero(sp.diff(cf["p_ball"], W) - i_ball)
    assert _zero(e["T_rot"] - cf["T_rot"])
    assert _zero(e["T_ball"] - cf["T_ball"])
    assert _zero(sp.diff(sp.expand(sg.defect), DELTA))  # it is a coefficient
    assert _zero(sg.defect - cf["defect"])
    f_rot, f_ball = e["F_rot"], e["F_ball"]
    for f in (f_rot, f_ball):  # homogeneous of degree 2 in the rates (q̇, ω): P = 2F
        work = sum((v * sp.diff(f, v) for v in (*qd, W)), sp.Integer(0))
        assert sp.simplify(work - 2 * f) == 0
    tau_rot = ddt(cf["p_rot"], q, qd, qdd) + sp.diff(f_rot, W)
    tau_ball = ddt(cf["p_ball"], q, qd, qdd) + sp.diff(f_ball, W)
    assert sp.simplify(sp.expand(sg.torque_rotor - tau_rot)) == 0
    assert _zero(sg.torque_ball - tau_ball)
    jf = jeffcott()
    flat = {v: 0 for v in (q[2], q[3], qd[2], qd[3], qdd[2], qdd[3])}
    assert sp.simplify(jf.energy_rotor - (cf["T_rot"] + v2).subs(flat)) == 0
    assert _zero(jf.energy_ball - cf["T_ball"].subs(flat))
    assert sp.simplify(jf.torque_rotor - tau_rot.subs(flat)) == 0
    assert _zero(jf.torque_ball - tau_ball.subs(flat))


def test_analytic_energy_balance_identity() -> None:
    """Lagrange's identity Σ q̇ E + ω τ = d(T + V)/dt + P for the rows of L₂ (exact algebra);
    with the truncated φ row (which drops c₂_φ) it becomes
    ``τ ω = d(T + V)/dt + P − φ̇ c₂_φ`` per ball (Stodola–Green) and ``τ ω = d(T + V)/dt + P``
    exactly (Jeffcott, whose rows are untruncated)."""
    sg = stodola_green()
    assert _zero(sg.identity_rotor)
    assert _zero(sg.identity_ball)
    # the truncated rows: rotor rows are L₂'s; the φ row is L₂'s minus c₂_φ
    q, qd, qdd = sg.q, sg.qd, sg.qdd
    e = spin_energies(2)
    raw = lagrange_spin(e["T_ball"], e["F_ball"], q, qd, qdd)
    for k in range(4):
        assert _zero(raw[k].subs(DELTA, 1) - sg.ball[k])
    assert _zero(raw[4].subs(DELTA, 1) - sg.ball[4] - sg.defect)
    assert not _zero(sg.defect)
    jf = jeffcott()
    assert _zero(jf.identity_rotor) and _zero(jf.identity_ball)


# ---------------------------------------------------------------------------------------------
# numerical comparison with today's Rust equations


def _lambdify(model: SpinModel, exprs: list[sp.Expr]) -> Callable[..., list[Array]]:
    args = [*_P, WD, TH, *model.q, *model.qd, *model.qdd]
    return cast(Callable[..., list[Array]], sp.lambdify(args, exprs, modules="numpy", cse=True))


def assembled(model: SpinModel, s: "D.Sample", omega_dot: Array, theta: Array, tilt: bool) -> Array:
    """Rows of the spin equations at the sample for n balls: (ndof, npts); ``tilt`` False drops
    the α, β columns of the sample (Jeffcott)."""
    n, npts = s.balls.shape[1], s.balls.shape[2]
    rot, ball = _lambdify(model, model.rotor), _lambdify(model, model.ball)
    cols = slice(None) if tilt else slice(0, 2)
    rows = 4 if tilt else 2
    out = np.zeros((rows + n, npts))
    for i in range(n):
        vals = []
        for k in range(3):  # q, q̇, q̈
            vals.extend([*s.regular[k, cols], s.balls[k, i]])
        b = ball(*s.pvals[:11], s.pvals[11], omega_dot, theta, *vals)
        b = np.array([np.broadcast_to(np.asarray(v, dtype=float), (npts,)) for v in b])
        out[:rows] += b[:rows]
        out[rows + i] = b[rows]
        if i == 0:
            r = rot(*s.pvals[:11], s.pvals[11], omega_dot, theta, *vals)
            r = [np.broadcast_to(np.asarray(v, dtype=float), (npts,)) for v in r]
            out[:rows] += np.array(r)
    return out


def test_cross_method_spin_equations_at_zero_omega_dot_equal_rust() -> None:
    """At ω̇ = 0 the θ(t) equations, assembled for n = 3, equal ``abbsim.eom`` (today's Rust) at
    random points, and do not depend on θ."""
    sg = stodola_green()
    s = D.random_sample(3, 200, seed=41)
    theta = s.pvals[D.PARAM_NAMES.index("omega")] * s.t
    zero = np.zeros(s.t.size)
    spin = assembled(sg, s, zero, theta, tilt=True)
    scale = D.evaluate(D.derive("regular"), s.regular, s, scale=True)
    D.assert_close(D.rust_residual(s), spin, scale, "spin equations at omega_dot = 0 vs Rust")
    D.assert_close(assembled(sg, s, zero, theta + 1.3, tilt=True), spin, scale, "autonomy in theta")
    # the Euler terms are not negligible at a spin acceleration of ω²/10
    w = s.pvals[D.PARAM_NAMES.index("omega")]
    accel = assembled(sg, s, 0.1 * w**2, theta, tilt=True)
    assert np.median(np.abs(accel - spin) / scale) > 1e3 * D.REL_TOL


def test_cross_method_jeffcott_equals_paper_rows_without_tilt() -> None:
    """The untruncated Jeffcott rows at ω̇ = 0 equal the x, y, φ rows of ``abbsim.eom`` with
    α = β ≡ 0 (the paper's truncation is exact for the planar rotor)."""
    s = D.random_sample(2, 100, seed=43)
    s.regular[:, 2:4] = 0.0
    jf = jeffcott()
    theta = s.pvals[D.PARAM_NAMES.index("omega")] * s.t
    spin = assembled(jf, s, np.zeros(s.t.size), theta, tilt=False)
    rust = D.rust_residual(s)[[0, 1, 4, 5]]
    scale = D.evaluate(D.derive("regular"), s.regular, s, scale=True)[[0, 1, 4, 5]]
    D.assert_close(rust, spin, scale, "Jeffcott vs Rust without tilt")
