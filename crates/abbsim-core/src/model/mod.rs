//! One model description for every analysis: a rotor (its linear part in the spinning frame,
//! [`LinearRotor`]), ball races on its nodes ([`Race`]), an imbalance ([`Imbalance`]) and the
//! spin state ([`SpinState`]: ω and ω̇). [`Model`] evaluates the equations
//! `M(q) q̈ + N(q, q̇; ω, ω̇) = 0` and their analytic tangents for any rotor and any number of
//! races and balls; it is the [`MechanicalSystem`] the integrators, the linearization, the
//! equilibria and the stability analyses use.
//!
//! # Coordinates
//!
//! `q = (q_r, φ_1 … φ_n)`: the rotor coordinates (for `"stodola-green"` (x, y, α, β), for
//! `"jeffcott"` (x, y)) followed by the ball angles of race 0, then race 1, …
//!
//! # The equations, written once
//!
//! Rotor rows: `M (q̈ + a0) + C_s v + (C0 + ωC1) q̇ + (K0 + ωK1 + ω²K2 + ω̇E) q` (see
//! [`rotor`]) plus, per race on node (u, v[, a, b]) with race centre `X = u + z b`, `Y = v − z a`
//! and its acceleration without second derivatives `a0X = −2ωẎ − ω²X − ω̇Y`,
//! `a0Y = 2ωẊ − ω²Y + ω̇X`:
//!
//! ```text
//! X, Y rows:  n m (Ẍ + a0X, Ÿ + a0Y) + m R Σ[ −(φ̈_i+ω̇) s_i − (ω+φ̇_i)² c_i ,  (φ̈_i+ω̇) c_i − (ω+φ̇_i)² s_i ]
//! φ_i row:    m R² (φ̈_i + ω̇) + D φ̇_i + m R [ −s_i (Ẍ + a0X) + c_i (Ÿ + a0Y) ]
//! a, b rows (tilt_terms): the m R² terms of eqs. (20)–(21) and their ω̇ terms (docs/spin-euler-terms.md
//!             of the spin derivation): mass mR²[[Σs², −Σcs], [−Σcs, Σc²]] and mR² b under each φ̈_i
//!             in row a; rates 2mR²[Σφ̇cs, Σφ̇s²; −Σφ̇c², −Σφ̇cs]; displacements
//!             mR²[Σus², −Σucs; −Σucs, Σuc²] with u = 2ωφ̇ + ω²; ω̇ mR²(b Σ(c² − ½) − a Σcs,
//!             a Σ(c² − ½) + b Σcs) (the balls' spin term in the rotation-invariant form (B))
//! ```
//!
//! where the X, Y forces reach the rows through `(u, v, b, a) ← (X, Y, zX, −zY)`, and the imbalance
//! adds `−(ω² f2 + ω̇ f1)`. The balls' translational mass `n m` is added to the rotor's mass
//! matrix; when the node's translation is a frame pair it also rides on the frame kinematics
//! (for z = 0 this *is* the paper's `M_t = M + n m`), otherwise the race adds its kinematic terms.
//!
//! # Floating point
//!
//! The assembly sums, per row, the non-zero terms in a fixed order (frame kinematics, `C_s`,
//! rate coefficients with the race contributions merged into them, displacement coefficients
//! likewise, Euler terms, race forces, imbalance). For the paper's rotor this performs exactly
//! the floating-point operations of the hand-written equations of the previous `eom::Abb`, so
//! every number (including the never-settling ω = ω0 response, which amplifies one ulp to O(1)
//! in 20 s) is bit-identical; `tests/python/test_golden_paper.py` guards it.

mod fused;
pub mod jeffcott;
pub mod matrices;
pub mod races;
pub mod rigid_two_plane;
pub mod rotor;
pub mod stodola_green;

pub use races::{Imbalance, Race};
pub use rotor::{LinearRotor, Node, RotorKind};

use crate::error::{AbbError, Result};
use crate::params::{MAX_BALLS, Param, Params};

/// Largest number of races in one model (the assembly keeps per-race sums on the stack).
pub const MAX_RACES: usize = 8;

/// The spin state at one instant: ω (rad/s) and ω̇ (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinState {
    /// Spin speed ω, rad/s.
    pub omega: f64,
    /// Spin acceleration ω̇, rad/s².
    pub omega_dot: f64,
}

impl SpinState {
    /// Constant spin ω (ω̇ = 0).
    pub fn constant(omega: f64) -> Self {
        SpinState {
            omega,
            omega_dot: 0.0,
        }
    }
}

/// A second-order mechanical system `M(t, q) q̈ + N(t, q, q̇) = 0`: the seam between a model and
/// the integrators and linearization. Time enters only through the spin schedule.
///
/// All matrices are row-major `ndof × ndof` slices; nothing allocates.
pub trait MechanicalSystem {
    /// Number of generalized coordinates.
    fn ndof(&self) -> usize;
    /// Fill the mass matrix `mass` and the force vector `force` at (t, q, q̇).
    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]);
    /// Fill the tangents of the residual `M(q) q̈ + N(q, q̇)`: `dq` = ∂/∂q (at the given q̈)
    /// and `dqd` = ∂/∂q̇.
    fn tangents(&self, t: f64, q: &[f64], qd: &[f64], qdd: &[f64], dq: &mut [f64], dqd: &mut [f64]);
    /// Times (s, increasing) where the time dependence is not smooth, e.g. the kinks of a spin
    /// schedule: the integrators end a step exactly on each and restart there. None by default.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }
    /// The integrator is about to take steps from `t` up to at most the next breakpoint:
    /// a piecewise time dependence selects the piece that starts at `t` (so the end of a step
    /// that lands on a breakpoint still sees the piece of the step). Nothing by default.
    fn begin_step(&self, _t: f64) {}
    /// Number of ball angles at the end of q (for the output helpers); by default the paper's
    /// layout, ndof − 4.
    fn n_balls(&self) -> usize {
        self.ndof().saturating_sub(4)
    }
}

/// One rate or displacement coefficient of a rotor row: the rotor's polynomial in ω and the
/// races whose tilt terms merge into it.
#[derive(Debug, Clone)]
struct Coef {
    col: usize,
    rotor: bool,
    c0: f64,
    c1: f64,
    c2: f64,
    /// (race, slot): for rates slot 0..4 = (a,a) (a,b) (b,a) (b,b); for displacements the
    /// diagonal slots 0 (a,a), 3 (b,b) merge and 1 (a,b), 2 (b,a) are the separate `−mR² q ucs`.
    races: Vec<(usize, u8)>,
}

#[derive(Debug, Clone, Default)]
struct RowPlan {
    /// (col, M_ij, partner, sign): frame kinematics of the mass; col is a frame coordinate.
    mk: Vec<(usize, f64, usize, bool)>,
    /// (col, C_s_ij, partner, is_u, in_pair)
    cs: Vec<(usize, f64, usize, bool, bool)>,
    rates: Vec<Coef>,
    disp: Vec<Coef>,
    euler: Vec<(usize, f64)>,
    /// (race, which): tilt Euler terms of race tilt rows (0 = row a, 1 = row b)
    race_euler: Vec<(usize, u8)>,
    /// (race, factor kind): 0: F_X, 1: F_Y, 2: z F_X, 3: −z F_Y
    race_force: Vec<(usize, u8)>,
    f2: f64,
    f1: f64,
}

/// One step of the rotor-row assembly. The rows' terms are compiled once into a flat tape
/// (in the fixed order of `RowPlan`) that `Model::apply_force` and `Model::apply_tangents`
/// both walk: one loop instead of nested per-row lists.
#[derive(Debug, Clone, Copy)]
enum Op {
    /// Start of rotor row `i`.
    Row(usize),
    /// End of rotor row `i` (force: store the accumulator).
    End(usize),
    /// `m · a0_j`, a0 of the frame coordinate j with its partner.
    MassKin {
        j: usize,
        partner: usize,
        is_u: bool,
        m: f64,
    },
    /// `c · v_j`: mode 0 plain q̇_j, 1 u̇ − ω v, 2 v̇ + ω u.
    Damp {
        j: usize,
        partner: usize,
        mode: u8,
        c: f64,
    },
    /// coefficient := c0 + ω c1 (rates) or c0 + ω c1 + ω² c2 (displacements).
    Coef {
        c0: f64,
        c1: f64,
        c2: f64,
        disp: bool,
    },
    /// coefficient := 0.
    CoefZero,
    /// coefficient += race k's tilted-plane term of `slot` (rates or displacement diagonals).
    CoefRace { k: usize, slot: u8, disp: bool },
    /// acc += coefficient · q̇_col.
    ApplyRate(usize),
    /// acc += coefficient · q_col.
    ApplyDisp(usize),
    /// acc −= m_r2 q_col Σucs of race k (slots 1, 2).
    OffDiag { k: usize, col: usize, slot: u8 },
    /// acc += ω̇ e q_j.
    Euler { j: usize, e: f64 },
    /// acc += ω̇ × race k's tilted-plane Euler term (row a: which 0, row b: 1).
    RaceEuler { k: usize, which: u8 },
    /// acc += race k's centre force mapped by `which` (0 F_X, 1 F_Y, 2 z F_X, 3 −z F_Y).
    RaceForce { k: usize, which: u8 },
    /// acc −= f ω².
    Imb2(f64),
    /// acc −= f ω̇.
    Imb1(f64),
}

fn compile(rows: &[RowPlan]) -> Vec<Op> {
    let mut ops = Vec::new();
    for (i, plan) in rows.iter().enumerate() {
        ops.push(Op::Row(i));
        for &(j, m, partner, is_u) in &plan.mk {
            ops.push(Op::MassKin {
                j,
                partner,
                is_u,
                m,
            });
        }
        for &(j, c, partner, is_u, in_pair) in &plan.cs {
            let mode = if !in_pair {
                0
            } else if is_u {
                1
            } else {
                2
            };
            ops.push(Op::Damp {
                j,
                partner,
                mode,
                c,
            });
        }
        for cf in &plan.rates {
            ops.push(if cf.rotor {
                Op::Coef {
                    c0: cf.c0,
                    c1: cf.c1,
                    c2: 0.0,
                    disp: false,
                }
            } else {
                Op::CoefZero
            });
            for &(k, slot) in &cf.races {
                ops.push(Op::CoefRace {
                    k,
                    slot,
                    disp: false,
                });
            }
            ops.push(Op::ApplyRate(cf.col));
        }
        for cf in &plan.disp {
            ops.push(if cf.rotor {
                Op::Coef {
                    c0: cf.c0,
                    c1: cf.c1,
                    c2: cf.c2,
                    disp: true,
                }
            } else {
                Op::CoefZero
            });
            let mut merged = cf.rotor;
            for &(k, slot) in &cf.races {
                if slot == 0 || slot == 3 {
                    ops.push(Op::CoefRace {
                        k,
                        slot,
                        disp: true,
                    });
                    merged = true;
                }
            }
            if merged {
                ops.push(Op::ApplyDisp(cf.col));
            }
            for &(k, slot) in &cf.races {
                if slot == 1 || slot == 2 {
                    ops.push(Op::OffDiag {
                        k,
                        col: cf.col,
                        slot,
                    });
                }
            }
        }
        for &(j, e) in &plan.euler {
            ops.push(Op::Euler { j, e });
        }
        for &(k, which) in &plan.race_euler {
            ops.push(Op::RaceEuler { k, which });
        }
        for &(k, which) in &plan.race_force {
            ops.push(Op::RaceForce { k, which });
        }
        if plan.f2 != 0.0 {
            ops.push(Op::Imb2(plan.f2));
        }
        if plan.f1 != 0.0 {
            ops.push(Op::Imb1(plan.f1));
        }
        ops.push(Op::End(i));
    }
    ops
}

/// Precomputed data of one race.
#[derive(Debug, Clone)]
struct RaceEval {
    first: usize,
    n: usize,
    u: usize,
    v: usize,
    tilt: Option<[usize; 2]>,
    tilt_terms: bool,
    z: f64,
    /// the race's kinematic terms: 0 none (lumped, z = 0), 1 the z part only, 2 all
    kin: u8,
    m_r: f64,
    m_r2: f64,
    nm: f64,
    drag: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    s: f64,
    c: f64,
    s2: f64,
    c2: f64,
    cs: f64,
    pcs: f64,
    ps2: f64,
    pc2: f64,
    us2: f64,
    uc2: f64,
    ucs: f64,
    fx: f64,
    fy: f64,
    pdd: f64,
}

/// A rotor with its races, imbalance and nominal spin, ready to evaluate (see the module docs).
#[derive(Debug, Clone)]
pub struct Model {
    rotor: LinearRotor,
    races: Vec<Race>,
    imbalance: Imbalance,
    omega: f64,
    kind: Option<RotorKind>,
    nr: usize,
    d: usize,
    n_balls: usize,
    mass_r: Vec<f64>,
    ops: Vec<Op>,
    fused: Option<fused::Fused>,
    ev: Vec<RaceEval>,
}

impl Model {
    /// The model of `p`: its built-in rotor ([`Params::rotor`]) with the race, imbalance and
    /// spin of `p`. Alias of the previous `eom::Abb::new`.
    pub fn new(p: &Params) -> Self {
        let built = match p.rotor() {
            RotorKind::StodolaGreen => stodola_green::model(p),
            RotorKind::Jeffcott => jeffcott::model(p),
            RotorKind::RigidTwoPlane => rigid_two_plane::model(p),
        };
        match built {
            Ok(m) => m,
            // The built-in constructors only combine valid Params; checked by the unit tests.
            Err(e) => unreachable!("built-in rotor of valid parameters: {e}"),
        }
    }

    /// A model from its parts: any [`LinearRotor`] (built-in or given as matrices), races on its
    /// nodes, an imbalance and the nominal spin speed `omega` (rad/s).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] / [`AbbError::Parameter`] naming the part that is invalid.
    pub fn from_parts(
        rotor: LinearRotor,
        races: Vec<Race>,
        imbalance: Imbalance,
        omega: f64,
    ) -> Result<Self> {
        Self::build(rotor, races, imbalance, omega, None)
    }

    pub(crate) fn build(
        rotor: LinearRotor,
        races: Vec<Race>,
        imbalance: Imbalance,
        omega: f64,
        kind: Option<RotorKind>,
    ) -> Result<Self> {
        rotor.validate()?;
        let nr = rotor.ndof();
        if races.len() > MAX_RACES {
            return Err(AbbError::option(
                "races",
                races.len(),
                format!("at most {MAX_RACES} races"),
            ));
        }
        for (k, r) in races.iter().enumerate() {
            r.validate(&rotor, k)?;
        }
        let n_balls: usize = races.iter().map(|r| r.n_balls).sum();
        if n_balls > MAX_BALLS {
            return Err(AbbError::parameter(
                "n_balls",
                n_balls as f64,
                format!("at most {MAX_BALLS} balls in all"),
            ));
        }
        if imbalance.omega2.len() != nr || imbalance.omega_dot.len() != nr {
            return Err(AbbError::option(
                "imbalance",
                "(vectors)",
                format!("must have {nr} entries"),
            ));
        }
        if !omega.is_finite() {
            return Err(AbbError::parameter("omega", omega, "must be finite"));
        }
        let d = nr + n_balls;
        // mass matrix with the balls' translational mass: n m Jᵀ J
        let mut mass_r = rotor.mass.clone();
        let mut ev = Vec::with_capacity(races.len());
        let mut first = nr;
        for r in &races {
            let node = &rotor.nodes[r.node];
            let [u, v] = node.translation;
            let nm = r.n_balls as f64 * r.ball_mass;
            let z = r.axial;
            if r.n_balls > 0 {
                mass_r[u * nr + u] += nm;
                mass_r[v * nr + v] += nm;
                if let (true, Some([a, b])) = (z != 0.0, node.tilt) {
                    mass_r[u * nr + b] += z * nm;
                    mass_r[b * nr + u] += z * nm;
                    mass_r[b * nr + b] += z * z * nm;
                    mass_r[v * nr + a] -= z * nm;
                    mass_r[a * nr + v] -= z * nm;
                    mass_r[a * nr + a] += z * z * nm;
                }
            }
            let lumped = rotor.is_frame_pair(node.translation);
            let m = r.ball_mass;
            let rr = r.radius;
            ev.push(RaceEval {
                first,
                n: r.n_balls,
                u,
                v,
                tilt: node.tilt,
                tilt_terms: r.tilt_terms,
                z,
                kin: if !lumped {
                    2
                } else if z != 0.0 {
                    1
                } else {
                    0
                },
                m_r: m * rr,
                m_r2: m * rr * rr,
                nm,
                drag: r.drag,
            });
            first += r.n_balls;
        }
        let frame_of = |j: usize| -> Option<(usize, bool)> {
            rotor.frame_pairs.iter().find_map(|p| {
                if p[0] == j {
                    Some((p[1], true))
                } else if p[1] == j {
                    Some((p[0], false))
                } else {
                    None
                }
            })
        };
        let mut rows = Vec::with_capacity(nr);
        for i in 0..nr {
            let mut plan = RowPlan::default();
            for j in 0..nr {
                let mij = mass_r[i * nr + j];
                if let (Some((partner, is_u)), true) = (frame_of(j), mij != 0.0) {
                    plan.mk.push((j, mij, partner, is_u));
                }
                let c = rotor.damping_stationary[i * nr + j];
                if c != 0.0 {
                    let (partner, is_u, in_pair) = match frame_of(j) {
                        Some((p, u)) => (p, u, true),
                        None => (j, true, false),
                    };
                    plan.cs.push((j, c, partner, is_u, in_pair));
                }
            }
            for j in 0..nr {
                let (c0, c1) = (rotor.damping[i * nr + j], rotor.gyroscopic[i * nr + j]);
                let (k0, k1, k2) = (
                    rotor.stiffness[i * nr + j],
                    rotor.stiffness_omega[i * nr + j],
                    rotor.stiffness_omega2[i * nr + j],
                );
                let mut rr_ = Vec::new();
                for (k, e) in ev.iter().enumerate() {
                    if let (true, Some([a, b])) = (e.tilt_terms && e.n > 0, e.tilt) {
                        let slot = match (i == a, i == b, j == a, j == b) {
                            (true, _, true, _) => Some(0u8),
                            (true, _, _, true) => Some(1),
                            (_, true, true, _) => Some(2),
                            (_, true, _, true) => Some(3),
                            _ => None,
                        };
                        if let Some(s) = slot {
                            rr_.push((k, s));
                        }
                    }
                }
                let rotor_c = c0 != 0.0 || c1 != 0.0;
                if rotor_c || !rr_.is_empty() {
                    plan.rates.push(Coef {
                        col: j,
                        rotor: rotor_c,
                        c0,
                        c1,
                        c2: 0.0,
                        races: rr_.clone(),
                    });
                }
                let rotor_k = k0 != 0.0 || k1 != 0.0 || k2 != 0.0;
                if rotor_k || !rr_.is_empty() {
                    plan.disp.push(Coef {
                        col: j,
                        rotor: rotor_k,
                        c0: k0,
                        c1: k1,
                        c2: k2,
                        races: rr_,
                    });
                }
                let e = rotor.euler[i * nr + j];
                if e != 0.0 {
                    plan.euler.push((j, e));
                }
            }
            for (k, e) in ev.iter().enumerate() {
                if e.n == 0 {
                    continue;
                }
                if let (true, Some([a, b])) = (e.tilt_terms, e.tilt) {
                    if i == a {
                        plan.race_euler.push((k, 0));
                    } else if i == b {
                        plan.race_euler.push((k, 1));
                    }
                }
                if i == e.u {
                    plan.race_force.push((k, 0));
                }
                if i == e.v {
                    plan.race_force.push((k, 1));
                }
                if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                    if i == b {
                        plan.race_force.push((k, 2));
                    }
                    if i == a {
                        plan.race_force.push((k, 3));
                    }
                }
            }
            plan.f2 = imbalance.omega2[i];
            plan.f1 = imbalance.omega_dot[i];
            rows.push(plan);
        }
        Ok(Model {
            rotor,
            races,
            imbalance,
            omega,
            kind,
            nr,
            d,
            n_balls,
            mass_r,
            ops: compile(&rows),
            ev,
            fused: None,
        })
        .map(|mut m| {
            m.fused = fused::Fused::detect(&m);
            m
        })
    }

    /// Number of generalized coordinates (rotor coordinates + all balls).
    pub fn ndof(&self) -> usize {
        self.d
    }
    /// Number of rotor coordinates.
    pub fn rotor_ndof(&self) -> usize {
        self.nr
    }
    /// Number of balls in all races.
    pub fn n_balls(&self) -> usize {
        self.n_balls
    }
    /// Nominal (constant) spin speed ω, rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// The rotor description.
    pub fn rotor(&self) -> &LinearRotor {
        &self.rotor
    }
    /// The built-in rotor this model was made from, if any.
    pub fn kind(&self) -> Option<RotorKind> {
        self.kind
    }
    /// The races.
    pub fn races(&self) -> &[Race] {
        &self.races
    }
    /// The imbalance.
    pub fn imbalance(&self) -> &Imbalance {
        &self.imbalance
    }
    /// Index of the first ball angle of race `k` in q.
    pub fn first_ball(&self, k: usize) -> Option<usize> {
        self.ev.get(k).map(|e| e.first)
    }
    /// Whether evaluations take the fused path for the paper's structure (see `model/fused.rs`;
    /// bit-identical to the generic tape).
    pub fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// The same model evaluated by the generic tape only (for verification and benchmarks).
    pub fn generic(&self) -> Model {
        Model {
            fused: None,
            ..self.clone()
        }
    }

    /// A copy at another nominal spin speed.
    pub fn with_omega(&self, omega: f64) -> Model {
        Model {
            omega,
            ..self.clone()
        }
    }

    /// Mass matrix and force vector at (q, q̇) for the constant spin ω.
    ///
    /// `mass` is row-major `ndof × ndof`, `force` has ndof entries; both are overwritten.
    pub fn mass_force(&self, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.mass_force_spin(SpinState::constant(self.omega), q, qd, mass, force);
    }

    /// [`Model::mass_force`] at an explicit constant spin speed `w`.
    pub fn mass_force_at(
        &self,
        w: f64,
        q: &[f64],
        qd: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        self.mass_force_spin(SpinState::constant(w), q, qd, mass, force);
    }

    /// Mass matrix and force vector at (q, q̇) for the spin state `spin` (ω and ω̇).
    pub fn mass_force_spin(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        if let Some(f) = &self.fused {
            return f.mass_force(spin, q, qd, mass, force);
        }
        let (d, nr) = (self.d, self.nr);
        debug_assert!(q.len() == d && qd.len() == d && mass.len() == d * d && force.len() == d);
        let w = spin.omega;
        let wd = spin.omega_dot;
        let w2 = w * w;
        mass.fill(0.0);
        for i in 0..nr {
            mass[i * d..i * d + nr].copy_from_slice(&self.mass_r[i * nr..(i + 1) * nr]);
        }
        let mut sums = [Sums::default(); MAX_RACES];
        for (k, e) in self.ev.iter().enumerate() {
            let sm = &mut sums[k];
            let (u, v) = (e.u, e.v);
            let (mr, mr2) = (e.m_r, e.m_r2);
            let (x, y, xd, yd) = centre(e, q, qd);
            // race centre acceleration terms without second derivatives
            let (a0x, a0y) = if wd != 0.0 {
                (
                    -2.0 * w * yd - w2 * x - wd * y,
                    2.0 * w * xd - w2 * y + wd * x,
                )
            } else {
                (-2.0 * w * yd - w2 * x, 2.0 * w * xd - w2 * y)
            };
            let tb = e.tilt.filter(|_| e.tilt_terms).map(|[_, b]| q[b]);
            for i in 0..e.n {
                let row = e.first + i;
                let (s, c) = q[row].sin_cos();
                let pd = qd[row];
                let uu = 2.0 * w * pd + w2;
                let wi = w + pd;
                sm.s += s;
                sm.c += c;
                sm.s2 += s * s;
                sm.c2 += c * c;
                sm.cs += c * s;
                sm.pcs += pd * c * s;
                sm.ps2 += pd * s * s;
                sm.pc2 += pd * c * c;
                sm.us2 += uu * s * s;
                sm.uc2 += uu * c * c;
                sm.ucs += uu * c * s;
                sm.fx += wi * wi * c;
                sm.fy += wi * wi * s;
                // φ_i row
                mass[row * d + u] = -mr * s;
                mass[row * d + v] = mr * c;
                mass[row * d + row] = mr2;
                force[row] = e.drag * pd + mr * (-s * a0x + c * a0y);
                if wd != 0.0 {
                    force[row] += mr2 * wd;
                }
                // rotor columns of φ_i
                mass[u * d + row] = -mr * s;
                mass[v * d + row] = mr * c;
                if let (Some(be), Some([a, _])) = (tb, e.tilt) {
                    mass[a * d + row] = mr2 * be;
                }
                if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                    let z = e.z;
                    mass[row * d + b] += z * (-mr * s);
                    mass[row * d + a] -= z * (mr * c);
                    mass[b * d + row] += z * (-mr * s);
                    mass[a * d + row] -= z * (mr * c);
                }
            }
            if let (true, Some([a, b])) = (e.tilt_terms && e.n > 0, e.tilt) {
                mass[a * d + a] += mr2 * sm.s2;
                mass[a * d + b] -= mr2 * sm.cs;
                mass[b * d + a] -= mr2 * sm.cs;
                mass[b * d + b] += mr2 * sm.c2;
            }
        }
        let mut race_f = [(0.0, 0.0); MAX_RACES];
        for (k, e) in self.ev.iter().enumerate() {
            race_f[k] = race_force(e, &sums[k], spin, q, qd);
        }
        self.apply_force(spin, q, qd, &sums, &race_f, force);
    }

    /// The rotor rows of the force vector: walk the tape.
    fn apply_force(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        sums: &[Sums; MAX_RACES],
        race_f: &[(f64, f64); MAX_RACES],
        force: &mut [f64],
    ) {
        let (w, wd) = (spin.omega, spin.omega_dot);
        let w2 = w * w;
        let accel = wd != 0.0;
        let mut acc = 0.0;
        let mut coef = 0.0;
        for op in &self.ops {
            match *op {
                Op::Row(_) => acc = 0.0,
                Op::End(i) => force[i] = acc,
                Op::MassKin {
                    j,
                    partner,
                    is_u,
                    m,
                } => {
                    let a0 = match (is_u, accel) {
                        (true, false) => -2.0 * w * qd[partner] - w2 * q[j],
                        (false, false) => 2.0 * w * qd[partner] - w2 * q[j],
                        (true, true) => -2.0 * w * qd[partner] - w2 * q[j] - wd * q[partner],
                        (false, true) => 2.0 * w * qd[partner] - w2 * q[j] + wd * q[partner],
                    };
                    acc += m * a0;
                }
                Op::Damp {
                    j,
                    partner,
                    mode,
                    c,
                } => {
                    let v = match mode {
                        0 => qd[j],
                        1 => qd[j] - w * q[partner],
                        _ => qd[j] + w * q[partner],
                    };
                    acc += c * v;
                }
                Op::Coef { c0, c1, c2, disp } => {
                    coef = if disp {
                        c0 + w * c1 + w2 * c2
                    } else {
                        c0 + w * c1
                    };
                }
                Op::CoefZero => coef = 0.0,
                Op::CoefRace { k, slot, disp } => {
                    let (mr2, sm) = (self.ev[k].m_r2, &sums[k]);
                    match (disp, slot) {
                        (false, 0) => coef += 2.0 * mr2 * sm.pcs,
                        (false, 1) => coef += 2.0 * mr2 * sm.ps2,
                        (false, 2) => coef -= 2.0 * mr2 * sm.pc2,
                        (false, _) => coef -= 2.0 * mr2 * sm.pcs,
                        (true, 0) => coef += mr2 * sm.us2,
                        (true, _) => coef += mr2 * sm.uc2,
                    }
                }
                Op::ApplyRate(col) => acc += coef * qd[col],
                Op::ApplyDisp(col) => acc += coef * q[col],
                Op::OffDiag { k, col, .. } => acc -= self.ev[k].m_r2 * q[col] * sums[k].ucs,
                Op::Euler { j, e } => {
                    if accel {
                        acc += wd * e * q[j];
                    }
                }
                Op::RaceEuler { k, which } => {
                    let e = &self.ev[k];
                    if let (true, Some([a, b])) = (accel, e.tilt) {
                        let sm = &sums[k];
                        // Σ(c² − ½): form (B), mR² ω ½(α̇β − β̇α) per ball (docs/spin-euler-terms.md)
                        let c2h = sm.c2 - 0.5 * e.n as f64;
                        let t = if which == 0 {
                            c2h * q[b] - sm.cs * q[a]
                        } else {
                            c2h * q[a] + sm.cs * q[b]
                        };
                        acc += wd * e.m_r2 * t;
                    }
                }
                Op::RaceForce { k, which } => {
                    let (fx, fy) = race_f[k];
                    let z = self.ev[k].z;
                    acc += match which {
                        0 => fx,
                        1 => fy,
                        2 => z * fx,
                        _ => -z * fy,
                    };
                }
                Op::Imb2(f) => acc -= f * w2,
                Op::Imb1(f) => {
                    if accel {
                        acc -= f * wd;
                    }
                }
            }
        }
    }

    /// The rotor rows of the tangents: walk the same tape.
    fn apply_tangents(
        &self,
        spin: SpinState,
        sums: &[Sums; MAX_RACES],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let d = self.d;
        let (w, wd) = (spin.omega, spin.omega_dot);
        let w2 = w * w;
        let accel = wd != 0.0;
        let mut r = 0;
        let mut coef = 0.0;
        for op in &self.ops {
            match *op {
                Op::Row(i) => r = i * d,
                Op::End(_) | Op::RaceForce { .. } | Op::Imb2(_) | Op::Imb1(_) => {}
                Op::MassKin {
                    j,
                    partner,
                    is_u,
                    m,
                } => {
                    dq[r + j] += m * -w2;
                    if is_u {
                        if accel {
                            dq[r + partner] += m * -wd;
                        }
                        dqd[r + partner] += m * -(2.0 * w);
                    } else {
                        if accel {
                            dq[r + partner] += m * wd;
                        }
                        dqd[r + partner] += m * (2.0 * w);
                    }
                }
                Op::Damp {
                    j,
                    partner,
                    mode,
                    c,
                } => {
                    dqd[r + j] += c;
                    match mode {
                        0 => {}
                        1 => dq[r + partner] += c * -w,
                        _ => dq[r + partner] += c * w,
                    }
                }
                Op::Coef { c0, c1, c2, disp } => {
                    coef = if disp {
                        c0 + w * c1 + w2 * c2
                    } else {
                        c0 + w * c1
                    };
                }
                Op::CoefZero => coef = 0.0,
                Op::CoefRace { k, slot, disp } => {
                    let (mr2, sm) = (self.ev[k].m_r2, &sums[k]);
                    match (disp, slot) {
                        (false, 0) => coef += 2.0 * mr2 * sm.pcs,
                        (false, 1) => coef += 2.0 * mr2 * sm.ps2,
                        (false, 2) => coef -= 2.0 * mr2 * sm.pc2,
                        (false, _) => coef -= 2.0 * mr2 * sm.pcs,
                        (true, 0) => coef += mr2 * sm.us2,
                        (true, _) => coef += mr2 * sm.uc2,
                    }
                }
                Op::ApplyRate(col) => dqd[r + col] += coef,
                Op::ApplyDisp(col) => dq[r + col] += coef,
                Op::OffDiag { k, col, slot } => {
                    dq[r + col] += -self.ev[k].m_r2 * sums[k].ucs;
                    if slot == 1 {
                        // row a carries m R² b Σ φ̈ (mass matrix): ∂/∂b
                        dq[r + col] += self.ev[k].m_r2 * sums[k].pdd;
                    }
                }
                Op::Euler { j, e } => {
                    if accel {
                        dq[r + j] += wd * e;
                    }
                }
                Op::RaceEuler { k, which } => {
                    let e = &self.ev[k];
                    if let (true, Some([a, b])) = (accel, e.tilt) {
                        let sm = &sums[k];
                        let f = wd * e.m_r2;
                        let c2h = sm.c2 - 0.5 * e.n as f64;
                        if which == 0 {
                            dq[r + b] += f * c2h;
                            dq[r + a] -= f * sm.cs;
                        } else {
                            dq[r + a] += f * c2h;
                            dq[r + b] += f * sm.cs;
                        }
                    }
                }
            }
        }
    }

    /// Tangents of the residual at the constant spin ω; see [`MechanicalSystem::tangents`].
    pub fn tangents(&self, q: &[f64], qd: &[f64], qdd: &[f64], dq: &mut [f64], dqd: &mut [f64]) {
        self.tangents_spin(SpinState::constant(self.omega), q, qd, qdd, dq, dqd);
    }

    /// [`Model::tangents`] at an explicit constant spin speed `w`.
    pub fn tangents_at(
        &self,
        w: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        self.tangents_spin(SpinState::constant(w), q, qd, qdd, dq, dqd);
    }

    /// Tangents ∂R/∂q (at the given q̈) and ∂R/∂q̇ of the residual `R = M(q) q̈ + N(q, q̇; ω, ω̇)`
    /// at the spin state `spin`.
    pub fn tangents_spin(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        if let Some(f) = &self.fused {
            return f.tangents(spin, q, qd, qdd, dq, dqd);
        }
        let d = self.d;
        debug_assert!(dq.len() == d * d && dqd.len() == d * d);
        dq.fill(0.0);
        dqd.fill(0.0);
        let w = spin.omega;
        let wd = spin.omega_dot;
        let w2 = w * w;
        let mut sums = [Sums::default(); MAX_RACES];
        for (k, e) in self.ev.iter().enumerate() {
            let sm = &mut sums[k];
            let (u, v) = (e.u, e.v);
            let (mr, mr2) = (e.m_r, e.m_r2);
            let (x, y, xd, yd) = centre(e, q, qd);
            let (mut xdd, mut ydd) = (qdd[u], qdd[v]);
            if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                xdd += e.z * qdd[b];
                ydd -= e.z * qdd[a];
            }
            let (a0x, a0y) = if wd != 0.0 {
                (
                    -2.0 * w * yd - w2 * x - wd * y,
                    2.0 * w * xd - w2 * y + wd * x,
                )
            } else {
                (-2.0 * w * yd - w2 * x, 2.0 * w * xd - w2 * y)
            };
            let tilt = e.tilt.filter(|_| e.tilt_terms);
            for i in 0..e.n {
                let col = e.first + i;
                let (s, c) = q[col].sin_cos();
                let (s2a, c2a) = (2.0 * s * c, c * c - s * s); // sin 2φ, cos 2φ
                let pd = qd[col];
                let pdd = qdd[col];
                let pa = pdd + wd;
                let uu = 2.0 * w * pd + w2;
                let wi = w + pd;
                sm.c2 += c * c;
                sm.cs += c * s;
                sm.pcs += pd * c * s;
                sm.ps2 += pd * s * s;
                sm.pc2 += pd * c * c;
                sm.us2 += uu * s * s;
                sm.uc2 += uu * c * c;
                sm.ucs += uu * c * s;
                sm.pdd += pdd;
                // race-centre X row: −mR (φ̈+ω̇) s − mR (ω+φ̇)² c ; Y row: mR (φ̈+ω̇) c − mR (ω+φ̇)² s
                let gx = -mr * c * pa + mr * wi * wi * s;
                let gxd = -2.0 * mr * wi * c;
                let gy = -mr * s * pa - mr * wi * wi * c;
                let gyd = -2.0 * mr * wi * s;
                dq[u * d + col] = gx;
                dqd[u * d + col] = gxd;
                dq[v * d + col] = gy;
                dqd[v * d + col] = gyd;
                if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                    dq[b * d + col] += e.z * gx;
                    dqd[b * d + col] += e.z * gxd;
                    dq[a * d + col] -= e.z * gy;
                    dqd[a * d + col] -= e.z * gyd;
                }
                if let Some([a, b]) = tilt {
                    let (al, be) = (q[a], q[b]);
                    let (ald, bed) = (qd[a], qd[b]);
                    let (aldd, bedd) = (qdd[a], qdd[b]);
                    dq[a * d + col] += mr2 * (s2a * aldd - c2a * bedd)
                        + 2.0 * mr2 * pd * (c2a * ald + s2a * bed)
                        + mr2 * uu * (s2a * al - c2a * be);
                    if wd != 0.0 {
                        dq[a * d + col] += wd * mr2 * (-be * s2a - al * c2a);
                    }
                    dqd[a * d + col] += 2.0 * mr2 * (c * s * ald + s * s * bed)
                        + 2.0 * w * mr2 * (s * s * al - c * s * be);
                    dq[b * d + col] += mr2 * (-c2a * aldd - s2a * bedd)
                        + 2.0 * mr2 * pd * (s2a * ald - c2a * bed)
                        - mr2 * uu * (c2a * al + s2a * be);
                    if wd != 0.0 {
                        dq[b * d + col] += wd * mr2 * (-al * s2a + be * c2a);
                    }
                    dqd[b * d + col] += -2.0 * mr2 * (c * c * ald + c * s * bed)
                        + 2.0 * w * mr2 * (c * c * be - c * s * al);
                }
                // row φ_i: mR[−s (Ẍ + a0X) + c (Ÿ + a0Y)]
                let row = col * d;
                let (mut kx, mut ky) = (mr * s * w2, -mr * c * w2);
                if wd != 0.0 {
                    kx += mr * c * wd;
                    ky += mr * s * wd;
                }
                let cx = 2.0 * mr * w * c;
                let cy = 2.0 * mr * w * s;
                dq[row + u] = kx;
                dq[row + v] = ky;
                dq[row + col] = -mr * c * xdd - mr * s * ydd - mr * (c * a0x + s * a0y);
                dqd[row + u] = cx;
                dqd[row + v] = cy;
                dqd[row + col] = e.drag;
                if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
                    dq[row + b] += e.z * kx;
                    dq[row + a] -= e.z * ky;
                    dqd[row + b] += e.z * cx;
                    dqd[row + a] -= e.z * cy;
                }
            }
            if e.kin > 0 && e.n > 0 {
                // the race's own kinematic terms n m (a0X, a0Y) (all of them, or the part the
                // frame kinematics of the lumped mass do not produce)
                race_kin_tangents(e, spin, d, dq, dqd, 1.0, true);
                if e.kin == 1 {
                    race_kin_tangents(e, spin, d, dq, dqd, -1.0, false);
                }
            }
        }
        self.apply_tangents(spin, &sums, dq, dqd);
    }

    /// Accelerations q̈ = −M(q)⁻¹ N(q, q̇) into `out`, by an LU factorization with partial
    /// pivoting in `work` (ndof² entries) and `piv` (ndof entries). Returns `false` if the
    /// mass matrix is singular to working precision.
    pub fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        work: &mut [f64],
        piv: &mut [usize],
        out: &mut [f64],
    ) -> bool {
        let d = self.ndof();
        self.mass_force(q, qd, work, out);
        for v in out.iter_mut() {
            *v = -*v;
        }
        if !crate::linalg::lu_factor(work, d, piv) {
            return false;
        }
        crate::linalg::lu_solve(work, d, piv, out);
        true
    }

    /// Residual `M(q) q̈ + N(q, q̇)` into `out` (ndof entries); `work` needs ndof² entries.
    pub fn residual(&self, q: &[f64], qd: &[f64], qdd: &[f64], work: &mut [f64], out: &mut [f64]) {
        self.residual_spin(SpinState::constant(self.omega), q, qd, qdd, work, out);
    }

    /// Residual at the spin state `spin`.
    pub fn residual_spin(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        work: &mut [f64],
        out: &mut [f64],
    ) {
        let d = self.ndof();
        self.mass_force_spin(spin, q, qd, work, out);
        for i in 0..d {
            let mut s = 0.0;
            for j in 0..d {
                s += work[i * d + j] * qdd[j];
            }
            out[i] += s;
        }
    }
}

impl Model {
    /// The derivatives of the residual `R = M(q) q̈ + N(q, q̇; ω, ω̇)` with respect to the spin
    /// speed and acceleration at `spin`, into `d_omega` = ∂R/∂ω and `d_omega_dot` = ∂R/∂ω̇
    /// (ndof entries each; `work`: ndof² and `tmp`: ndof entries of scratch).
    ///
    /// Exact, not a finite-difference approximation: every term of the model's residual is a
    /// polynomial of degree ≤ 2 in ω (frame kinematics ω, ω²; `C_s v`, `C1`, `K1` ω; `K2`,
    /// imbalance, ball forces (ω + φ̇)², tilted-plane u = 2ωφ̇ + ω²) and of degree 1 in ω̇, with no
    /// ω·ω̇ products, so `(R(ω + h) − R(ω − h)) / 2h` is ∂R/∂ω for every h and
    /// `(R(ω̇ + s) − R(ω̇)) / s` is ∂R/∂ω̇ for every s; they are taken with h = max(|ω|, 1) and
    /// s = max(|ω̇|, 1) · 2²⁰, where only the rounding of R remains (relative ~1e-16 · |R| / (h |∂R|)).
    /// Three extra residual evaluations (cost ≈ 3 [`Model::residual_spin`]).
    #[allow(clippy::too_many_arguments)]
    pub fn residual_spin_derivatives(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        work: &mut [f64],
        tmp: &mut [f64],
        d_omega: &mut [f64],
        d_omega_dot: &mut [f64],
    ) {
        let h = spin.omega.abs().max(1.0);
        let at = |w: f64, wd: f64| SpinState {
            omega: w,
            omega_dot: wd,
        };
        self.residual_spin(
            at(spin.omega + h, spin.omega_dot),
            q,
            qd,
            qdd,
            work,
            d_omega,
        );
        self.residual_spin(at(spin.omega - h, spin.omega_dot), q, qd, qdd, work, tmp);
        for (o, m) in d_omega.iter_mut().zip(tmp.iter()) {
            *o = (*o - m) / (2.0 * h);
        }
        let s = spin.omega_dot.abs().max(1.0) * (1u64 << 20) as f64;
        self.residual_spin(
            at(spin.omega, spin.omega_dot + s),
            q,
            qd,
            qdd,
            work,
            d_omega_dot,
        );
        self.residual_spin(spin, q, qd, qdd, work, tmp);
        for (o, m) in d_omega_dot.iter_mut().zip(tmp.iter()) {
            *o = (*o - m) / s;
        }
    }
}

/// Race centre (X, Y) and its rates.
fn centre(e: &RaceEval, q: &[f64], qd: &[f64]) -> (f64, f64, f64, f64) {
    let (mut x, mut y, mut xd, mut yd) = (q[e.u], q[e.v], qd[e.u], qd[e.v]);
    if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
        x += e.z * q[b];
        y -= e.z * q[a];
        xd += e.z * qd[b];
        yd -= e.z * qd[a];
    }
    (x, y, xd, yd)
}

/// Forces of race `e` on its centre (X, Y): the balls' in-plane terms and, where the frame
/// kinematics do not produce them, the kinematic terms of the balls' translational mass.
fn race_force(e: &RaceEval, sm: &Sums, spin: SpinState, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let (mr, wd) = (e.m_r, spin.omega_dot);
    let mut fx = -mr * sm.fx;
    let mut fy = -mr * sm.fy;
    if wd != 0.0 {
        fx -= mr * wd * sm.s;
        fy += mr * wd * sm.c;
    }
    if e.kin > 0 {
        let (w, w2) = (spin.omega, spin.omega * spin.omega);
        let (x, y, xd, yd) = centre(e, q, qd);
        let (mut ax, mut ay) = (
            -2.0 * w * yd - w2 * x - wd * y,
            2.0 * w * xd - w2 * y + wd * x,
        );
        if e.kin == 1 {
            let (x0, y0, xd0, yd0) = (q[e.u], q[e.v], qd[e.u], qd[e.v]);
            ax -= -2.0 * w * yd0 - w2 * x0 - wd * y0;
            ay -= 2.0 * w * xd0 - w2 * y0 + wd * x0;
        }
        fx += e.nm * ax;
        fy += e.nm * ay;
    }
    (fx, fy)
}

/// Adds `sign ×` the tangents of `n m (a0X, a0Y)` distributed to the rows (u, v, b, a) with
/// (1, 1, z, −z), where (X, Y) = (u + z b, v − z a) if `full`, else (u, v) (the part the
/// frame kinematics of the lumped mass already produce).
fn race_kin_tangents(
    e: &RaceEval,
    spin: SpinState,
    d: usize,
    dq: &mut [f64],
    dqd: &mut [f64],
    sign: f64,
    full: bool,
) {
    let (w, wd) = (spin.omega, spin.omega_dot);
    let w2 = w * w;
    let nm = sign * e.nm;
    // rows: Jᵀ with the offset; columns: X = Σ jx_k q_k, Y = Σ jy_k q_k
    let mut rx: [(usize, f64); 2] = [(e.u, 1.0), (e.u, 0.0)];
    let mut ry: [(usize, f64); 2] = [(e.v, 1.0), (e.v, 0.0)];
    if let (true, Some([a, b])) = (e.z != 0.0, e.tilt) {
        rx[1] = (b, e.z);
        ry[1] = (a, -e.z);
    }
    let (jx, jy) = if full {
        (rx, ry)
    } else {
        ([(e.u, 1.0), (e.u, 0.0)], [(e.v, 1.0), (e.v, 0.0)])
    };
    // ∂(a0X)/∂(X, Y, Ẋ, Ẏ) = (−ω², −ω̇, 0, −2ω); ∂(a0Y)/∂(...) = (ω̇, −ω², 2ω, 0)
    for &(ri, fi) in &rx {
        for &(cj, gj) in &jx {
            dq[ri * d + cj] += nm * fi * gj * -w2;
        }
        for &(cj, gj) in &jy {
            dq[ri * d + cj] += nm * fi * gj * -wd;
            dqd[ri * d + cj] += nm * fi * gj * -(2.0 * w);
        }
    }
    for &(ri, fi) in &ry {
        for &(cj, gj) in &jx {
            dq[ri * d + cj] += nm * fi * gj * wd;
            dqd[ri * d + cj] += nm * fi * gj * (2.0 * w);
        }
        for &(cj, gj) in &jy {
            dq[ri * d + cj] += nm * fi * gj * -w2;
        }
    }
}

impl MechanicalSystem for Model {
    fn ndof(&self) -> usize {
        self.d
    }
    fn n_balls(&self) -> usize {
        self.n_balls
    }
    fn mass_force(&self, _t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.mass_force_spin(SpinState::constant(self.omega), q, qd, mass, force);
    }
    fn tangents(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        self.tangents_spin(SpinState::constant(self.omega), q, qd, qdd, dq, dqd);
    }
}

/// Derivative of the residual `R = M(q) q̈ + N(q, q̇)` of `p`'s model with respect to the table
/// parameter `param` (holding the other parameters as [`Params::with`] does: dimensional fields
/// keep the other dimensional fields, ratios keep the other ratios), at (q, q̇, q̈), in residual
/// units per unit of the parameter.
///
/// For `omega` and `omega_ratio` the derivative is exact ([`Model::residual_spin_derivatives`];
/// ∂ω/∂omega_ratio = ω0). Other parameters, method: central difference `(R(v + h) − R(v − h)) / 2h` with `h = 1e-6 · max(|v|, 1e-3·s)`,
/// `s` the parameter's scale (1 for ratios, its value at `Params::paper()` otherwise); a
/// one-sided difference where `v − h` leaves the domain. Truncation error O(h²) ≈ 1e-12 relative
/// for these smooth (polynomial and trigonometric) dependencies, rounding ≈ 1e-10 relative;
/// checked in the tests against the exact derivative for parameters that enter linearly.
///
/// # Errors
/// [`AbbError::InvalidOption`] for `n_balls` (not continuous) or vectors of the wrong length;
/// [`AbbError::Parameter`] if neither `v ± h` is a valid parameter set.
pub fn residual_param_derivative(
    p: &Params,
    param: Param,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>> {
    if param == Param::NBalls {
        return Err(AbbError::option(
            "param",
            param.name(),
            "n_balls is not a continuous parameter",
        ));
    }
    let d = p.ndof();
    for (name, v) in [("q", q), ("qdot", qd), ("qddot", qdd)] {
        if v.len() != d {
            return Err(AbbError::option(
                name,
                format!("length {}", v.len()),
                format!("must have {d} entries"),
            ));
        }
    }
    if matches!(param, Param::Omega | Param::OmegaRatio) {
        // exact: the residual is a quadratic polynomial in ω (Model::residual_spin_derivatives)
        let m = Model::new(p);
        let (mut work, mut tmp) = (vec![0.0; d * d], vec![0.0; d]);
        let (mut dw, mut dwd) = (vec![0.0; d], vec![0.0; d]);
        m.residual_spin_derivatives(
            SpinState::constant(p.omega()),
            q,
            qd,
            qdd,
            &mut work,
            &mut tmp,
            &mut dw,
            &mut dwd,
        );
        let f = if param == Param::OmegaRatio {
            p.omega0()
        } else {
            1.0
        };
        return Ok(dw.iter().map(|x| x * f).collect());
    }
    let v = p.get(param);
    let scale = if param.is_ratio() {
        1.0
    } else {
        Params::paper().get(param).abs()
    };
    let h = 1e-6 * v.abs().max(1e-3 * scale).max(f64::MIN_POSITIVE);
    let eval = |pv: &Params| {
        let m = Model::new(pv);
        let mut work = vec![0.0; d * d];
        let mut out = vec![0.0; d];
        m.residual(q, qd, qdd, &mut work, &mut out);
        out
    };
    let plus = p.with(param, v + h);
    let minus = p.with(param, v - h);
    let (a, b, span) = match (plus, minus) {
        (Ok(pp), Ok(pm)) => (eval(&pp), eval(&pm), 2.0 * h),
        (Ok(pp), Err(_)) => (eval(&pp), eval(p), h),
        (Err(_), Ok(pm)) => (eval(p), eval(&pm), h),
        (Err(e), Err(_)) => return Err(e),
    };
    Ok(a.iter().zip(&b).map(|(x, y)| (x - y) / span).collect())
}
