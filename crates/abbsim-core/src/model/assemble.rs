//! Evaluation of a model: the mass matrix and force vector, the residual, the accelerations and
//! the analytic tangents, for any rotor, races and spin state (the generic tape, or the fused path
//! where the model has its pattern).

use super::core::{MAX_RACES, Model};
use super::races::CentreMap;
use super::system::{MechanicalSystem, SpinState};
use super::tape::{Op, RaceEval, Sums};

impl Model {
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
        if let Some(f) = &self.compiled().fused {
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
                if let Some(([a, b], z)) = e.map.offset {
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
        self.add_aniso_force(spin, q, qd, force);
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
        for op in &self.compiled().ops {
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
        for op in &self.compiled().ops {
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
        if let Some(f) = &self.compiled().fused {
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
            if let Some(([a, b], z)) = e.map.offset {
                xdd += z * qdd[b];
                ydd -= z * qdd[a];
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
                if let Some(([a, b], z)) = e.map.offset {
                    dq[b * d + col] += z * gx;
                    dqd[b * d + col] += z * gxd;
                    dq[a * d + col] -= z * gy;
                    dqd[a * d + col] -= z * gyd;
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
                if let Some(([a, b], z)) = e.map.offset {
                    dq[row + b] += z * kx;
                    dq[row + a] -= z * ky;
                    dqd[row + b] += z * cx;
                    dqd[row + a] -= z * cy;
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
        self.add_aniso_tangents(spin, d, dq, dqd);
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
            ..spin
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
    let (x, y) = e.map.centre(|i| q[i]);
    let (xd, yd) = e.map.centre(|i| qd[i]);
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
    let (rx, ry) = e.map.terms();
    let (jx, jy) = if full {
        (rx, ry)
    } else {
        CentreMap {
            offset: None,
            ..e.map
        }
        .terms()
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
    /// At the constant spin ω from θ = 0 at t = 0 (θ = ω t: only anisotropic supports read it).
    fn mass_force(&self, t: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.mass_force_spin(SpinState::constant_at(self.omega, t), q, qd, mass, force);
    }
    fn tangents(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        self.tangents_spin(SpinState::constant_at(self.omega, t), q, qd, qdd, dq, dqd);
    }
}
