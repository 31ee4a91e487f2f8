//! The compiled form of a model's rotor rows: per row its terms in a fixed order ([`RowPlan`]),
//! compiled once into a flat tape of [`Op`]s that the force and tangent assemblies walk, and the
//! per-race data ([`RaceEval`]) and ball sums ([`Sums`]) they read.

/// One rate or displacement coefficient of a rotor row: the rotor's polynomial in ω and the
/// races whose tilt terms merge into it.
#[derive(Debug, Clone)]
pub(crate) struct Coef {
    pub(crate) col: usize,
    pub(crate) rotor: bool,
    pub(crate) c0: f64,
    pub(crate) c1: f64,
    pub(crate) c2: f64,
    /// (race, slot): for rates slot 0..4 = (a,a) (a,b) (b,a) (b,b); for displacements the
    /// diagonal slots 0 (a,a), 3 (b,b) merge and 1 (a,b), 2 (b,a) are the separate `−mR² q ucs`.
    pub(crate) races: Vec<(usize, u8)>,
}

#[derive(Debug, Clone, Default)]
pub(crate) struct RowPlan {
    /// (col, M_ij, partner, sign): frame kinematics of the mass; col is a frame coordinate.
    pub(crate) mk: Vec<(usize, f64, usize, bool)>,
    /// (col, C_s_ij, partner, is_u, in_pair)
    pub(crate) cs: Vec<(usize, f64, usize, bool, bool)>,
    pub(crate) rates: Vec<Coef>,
    pub(crate) disp: Vec<Coef>,
    pub(crate) euler: Vec<(usize, f64)>,
    /// (race, which): tilt Euler terms of race tilt rows (0 = row a, 1 = row b)
    pub(crate) race_euler: Vec<(usize, u8)>,
    /// (race, factor kind): 0: F_X, 1: F_Y, 2: z F_X, 3: −z F_Y
    pub(crate) race_force: Vec<(usize, u8)>,
    pub(crate) f2: f64,
    pub(crate) f1: f64,
}

/// One step of the rotor-row assembly. The rows' terms are compiled once into a flat tape
/// (in the fixed order of `RowPlan`) that `Model::apply_force` and `Model::apply_tangents`
/// both walk: one loop instead of nested per-row lists.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Op {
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

pub(crate) fn compile(rows: &[RowPlan]) -> Vec<Op> {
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
pub(crate) struct RaceEval {
    pub(crate) first: usize,
    /// Where the race centre is in the rotor coordinates.
    pub(crate) map: super::races::CentreMap,
    pub(crate) n: usize,
    pub(crate) u: usize,
    pub(crate) v: usize,
    pub(crate) tilt: Option<[usize; 2]>,
    pub(crate) tilt_terms: bool,
    pub(crate) z: f64,
    /// the race's kinematic terms: 0 none (lumped, z = 0), 1 the z part only, 2 all
    pub(crate) kin: u8,
    pub(crate) m_r: f64,
    pub(crate) m_r2: f64,
    pub(crate) nm: f64,
    pub(crate) drag: f64,
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sums {
    pub(crate) s: f64,
    pub(crate) c: f64,
    pub(crate) s2: f64,
    pub(crate) c2: f64,
    pub(crate) cs: f64,
    pub(crate) pcs: f64,
    pub(crate) ps2: f64,
    pub(crate) pc2: f64,
    pub(crate) us2: f64,
    pub(crate) uc2: f64,
    pub(crate) ucs: f64,
    pub(crate) fx: f64,
    pub(crate) fy: f64,
    pub(crate) pdd: f64,
}

/// The parts of a model under construction that the structure detectors read
/// ([`super::fused`], [`super::structure`]): the rotor, races and imbalance as given, the rotor's
/// mass matrix with the balls' translational mass, and the per-race evaluation data.
pub(crate) struct Parts<'a> {
    pub(crate) rotor: &'a super::rotor::LinearRotor,
    pub(crate) races: &'a [super::races::Race],
    pub(crate) imbalance: &'a super::races::Imbalance,
    pub(crate) mass_r: &'a [f64],
    pub(crate) ev: &'a [RaceEval],
}

/// The row plans of the rotor rows of a model (its parts, `nr` rotor coordinates), in the fixed
/// order of [`RowPlan`].
pub(crate) fn plan(p: &Parts<'_>, nr: usize) -> Vec<RowPlan> {
    let frame_of = |j: usize| -> Option<(usize, bool)> {
        p.rotor.frame_pairs.iter().find_map(|p| {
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
            let mij = p.mass_r[i * nr + j];
            if let (Some((partner, is_u)), true) = (frame_of(j), mij != 0.0) {
                plan.mk.push((j, mij, partner, is_u));
            }
            let c = p.rotor.damping_stationary[i * nr + j];
            if c != 0.0 {
                let (partner, is_u, in_pair) = match frame_of(j) {
                    Some((p, u)) => (p, u, true),
                    None => (j, true, false),
                };
                plan.cs.push((j, c, partner, is_u, in_pair));
            }
        }
        for j in 0..nr {
            let (c0, c1) = (p.rotor.damping[i * nr + j], p.rotor.gyroscopic[i * nr + j]);
            let (k0, k1, k2) = (
                p.rotor.stiffness[i * nr + j],
                p.rotor.stiffness_omega[i * nr + j],
                p.rotor.stiffness_omega2[i * nr + j],
            );
            let mut rr_ = Vec::new();
            for (k, e) in p.ev.iter().enumerate() {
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
            let e = p.rotor.euler[i * nr + j];
            if e != 0.0 {
                plan.euler.push((j, e));
            }
        }
        for (k, e) in p.ev.iter().enumerate() {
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
            if let Some(([a, b], _)) = e.map.offset {
                if i == b {
                    plan.race_force.push((k, 2));
                }
                if i == a {
                    plan.race_force.push((k, 3));
                }
            }
        }
        plan.f2 = p.imbalance.omega2[i];
        plan.f1 = p.imbalance.omega_dot[i];
        rows.push(plan);
    }
    rows
}
