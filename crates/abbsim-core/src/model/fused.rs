//! A fused evaluation of the generic assembly for one common *structure*: four rotor
//! coordinates (a translation frame pair and a tilt pair on one node), one race on that node
//! at z = 0 with its tilted-plane terms, and the rotor's non-zero pattern within that of the
//! paper's rotor. It is not a second statement of the equations: every coefficient is read from
//! the [`LinearRotor`](super::LinearRotor) matrices, and it performs exactly the operations of
//! the generic tape in the same order (bit-identical; `tests/model.rs`,
//! `cross_version_fused_path_is_bit_identical_to_the_generic_assembly`, checks it at random
//! rotors of this pattern, states and spin accelerations). It exists because the generic
//! tape costs about 3× the hand-written arithmetic per call (interpreter dispatch; measured
//! with perf on the generalized-α run), which is +40 % on a whole time integration.

use super::system::SpinState;
use super::tape::Parts;

/// Coefficients of the fused path, extracted from a model that has the pattern.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fused {
    mt: f64,
    ct: f64,
    k_x: f64,
    k_xb: f64,
    k_y: f64,
    k_ya: f64,
    k_ay: f64,
    k_bx: f64,
    ja: f64,
    jb: f64,
    c_a: f64,
    c_b: f64,
    g_ab: f64,
    g_ba: f64,
    kr_a: f64,
    kr_b: f64,
    k2_a: f64,
    k2_b: f64,
    e_ab: f64,
    e_ba: f64,
    f2x: f64,
    f1y: f64,
    n: usize,
    m_r: f64,
    m_r2: f64,
    drag: f64,
}

impl Fused {
    /// The fused coefficients if `m` has the pattern (see the module docs), else `None`.
    pub(crate) fn detect(m: &Parts<'_>) -> Option<Fused> {
        let r = m.rotor;
        if r.ndof() != 4 || m.ev.len() != 1 || r.frame_pairs != [[0, 1]] {
            return None;
        }
        let e = &m.ev[0];
        if (e.u, e.v, e.tilt, e.z, e.kin, e.tilt_terms) != (0, 1, Some([2, 3]), 0.0, 0, true) {
            return None;
        }
        let at = |v: &[f64], i: usize, j: usize| v[i * 4 + j];
        // every entry outside the pattern must be exactly zero
        let only = |v: &[f64], allowed: &[(usize, usize)]| {
            (0..4).all(|i| (0..4).all(|j| allowed.contains(&(i, j)) || at(v, i, j) == 0.0))
        };
        let diag = [(0, 0), (1, 1), (2, 2), (3, 3)];
        let ok = only(m.mass_r, &diag)
            && m.mass_r[0] == m.mass_r[5]
            && only(&r.damping_stationary, &[(0, 0), (1, 1)])
            && r.damping_stationary[0] == r.damping_stationary[5]
            && r.damping_stationary[0] != 0.0
            && m.mass_r[0] != 0.0
            && only(&r.damping, &[(2, 2), (3, 3)])
            && only(&r.gyroscopic, &[(2, 3), (3, 2)])
            && only(
                &r.stiffness,
                &[
                    (0, 0),
                    (0, 3),
                    (1, 1),
                    (1, 2),
                    (2, 1),
                    (2, 2),
                    (3, 0),
                    (3, 3),
                ],
            )
            && only(&r.stiffness_omega, &[])
            && only(&r.stiffness_omega2, &[(2, 2), (3, 3)])
            && only(&r.euler, &[(2, 3), (3, 2)])
            && m.imbalance.omega2[1..].iter().all(|v| *v == 0.0)
            && m.imbalance.omega_dot[0] == 0.0
            && m.imbalance.omega_dot[2..].iter().all(|v| *v == 0.0);
        // the generic tape applies a displacement coefficient only where the rotor or a race
        // has one; the fused arithmetic assumes the rotor's (x, x), (y, y), (a, a), (b, b) and
        // its couplings are all present (non-zero), as for the paper's rotor
        let k = &r.stiffness;
        let present = [0, 3, 5, 6, 9, 12].iter().all(|&i| k[i] != 0.0)
            && r.damping[10] != 0.0
            && r.damping[15] != 0.0
            && k[10] != 0.0
            && k[15] != 0.0;
        (ok && present).then(|| Fused {
            mt: m.mass_r[0],
            ct: r.damping_stationary[0],
            k_x: k[0],
            k_xb: k[3],
            k_y: k[5],
            k_ya: k[6],
            k_ay: k[9],
            k_bx: k[12],
            ja: m.mass_r[10],
            jb: m.mass_r[15],
            c_a: r.damping[10],
            c_b: r.damping[15],
            g_ab: r.gyroscopic[11],
            g_ba: r.gyroscopic[14],
            kr_a: k[10],
            kr_b: k[15],
            k2_a: r.stiffness_omega2[10],
            k2_b: r.stiffness_omega2[15],
            e_ab: r.euler[11],
            e_ba: r.euler[14],
            f2x: m.imbalance.omega2[0],
            f1y: m.imbalance.omega_dot[1],
            n: e.n,
            m_r: e.m_r,
            m_r2: e.m_r2,
            drag: e.drag,
        })
    }

    /// `Model::mass_force_spin` for the pattern.
    pub(crate) fn mass_force(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        let d = self.n + 4;
        let (w, wd) = (spin.omega, spin.omega_dot);
        let accel = wd != 0.0;
        let w2 = w * w;
        mass.fill(0.0);
        let (x, y, al, be) = (q[0], q[1], q[2], q[3]);
        let (xd, yd, ald, bed) = (qd[0], qd[1], qd[2], qd[3]);
        let (mr, mr2) = (self.m_r, self.m_r2);
        let (mut ss, mut sc) = (0.0, 0.0);
        let (mut s2, mut c2, mut cs) = (0.0, 0.0, 0.0);
        let (mut pcs, mut ps2, mut pc2) = (0.0, 0.0, 0.0);
        let (mut us2, mut uc2, mut ucs) = (0.0, 0.0, 0.0);
        let (mut fx, mut fy) = (0.0, 0.0);
        let (a0x, a0y) = if accel {
            (
                -2.0 * w * yd - w2 * x - wd * y,
                2.0 * w * xd - w2 * y + wd * x,
            )
        } else {
            (-2.0 * w * yd - w2 * x, 2.0 * w * xd - w2 * y)
        };
        for i in 0..self.n {
            let row = 4 + i;
            let (s, c) = q[row].sin_cos();
            let pd = qd[row];
            let u = 2.0 * w * pd + w2;
            let wi = w + pd;
            ss += s;
            sc += c;
            s2 += s * s;
            c2 += c * c;
            cs += c * s;
            pcs += pd * c * s;
            ps2 += pd * s * s;
            pc2 += pd * c * c;
            us2 += u * s * s;
            uc2 += u * c * c;
            ucs += u * c * s;
            fx += wi * wi * c;
            fy += wi * wi * s;
            mass[row * d] = -mr * s;
            mass[row * d + 1] = mr * c;
            mass[row * d + row] = mr2;
            force[row] = self.drag * pd + mr * (-s * a0x + c * a0y);
            if accel {
                force[row] += mr2 * wd;
            }
            mass[row] = -mr * s;
            mass[d + row] = mr * c;
            mass[2 * d + row] = mr2 * be;
        }
        let mt = self.mt;
        mass[0] = mt;
        mass[d + 1] = mt;
        mass[2 * d + 2] = self.ja;
        mass[3 * d + 3] = self.jb;
        if self.n > 0 {
            mass[2 * d + 2] += mr2 * s2;
            mass[2 * d + 3] -= mr2 * cs;
            mass[3 * d + 2] -= mr2 * cs;
            mass[3 * d + 3] += mr2 * c2;
        }
        // race centre forces (generic `race_force`)
        let (mut rfx, mut rfy) = (-mr * fx, -mr * fy);
        if accel {
            rfx -= mr * wd * ss;
            rfy += mr * wd * sc;
        }
        let has = self.n > 0;
        // row x: m a0 + c_s v + K q + race − imbalance
        let mut acc = 0.0;
        acc += mt * a0x;
        acc += self.ct * (xd - w * y);
        acc += self.k_x * x;
        acc += self.k_xb * be;
        if has {
            acc += rfx;
        }
        if self.f2x != 0.0 {
            acc -= self.f2x * w2;
        }
        force[0] = acc;
        // row y
        let mut acc = 0.0;
        acc += mt * a0y;
        acc += self.ct * (yd + w * x);
        acc += self.k_y * y;
        acc += self.k_ya * al;
        if has {
            acc += rfy;
        }
        if accel && self.f1y != 0.0 {
            acc -= self.f1y * wd;
        }
        force[1] = acc;
        // row a: rates (a, b), displacements (y, a, b), Euler
        let mut acc = 0.0;
        let mut coef = self.c_a + w * 0.0;
        if has {
            coef += 2.0 * mr2 * pcs;
        }
        acc += coef * ald;
        if self.g_ab != 0.0 || has {
            let mut coef = if self.g_ab != 0.0 {
                0.0 + w * self.g_ab
            } else {
                0.0
            };
            if has {
                coef += 2.0 * mr2 * ps2;
            }
            acc += coef * bed;
        }
        acc += (self.k_ay + w * 0.0 + w2 * 0.0) * y;
        let mut coef = self.kr_a + w * 0.0 + w2 * self.k2_a;
        if has {
            coef += mr2 * us2;
        }
        acc += coef * al;
        if has {
            acc -= mr2 * be * ucs;
        }
        if accel {
            if self.e_ab != 0.0 {
                acc += wd * self.e_ab * be;
            }
            if has {
                let c2h = c2 - 0.5 * self.n as f64;
                acc += wd * mr2 * (c2h * be - cs * al);
            }
        }
        force[2] = acc;
        // row b
        let mut acc = 0.0;
        if self.g_ba != 0.0 || has {
            let mut coef = if self.g_ba != 0.0 {
                0.0 + w * self.g_ba
            } else {
                0.0
            };
            if has {
                coef -= 2.0 * mr2 * pc2;
            }
            acc += coef * ald;
        }
        let mut coef = self.c_b + w * 0.0;
        if has {
            coef -= 2.0 * mr2 * pcs;
        }
        acc += coef * bed;
        acc += (self.k_bx + w * 0.0 + w2 * 0.0) * x;
        if has {
            acc -= mr2 * al * ucs;
        }
        let mut coef = self.kr_b + w * 0.0 + w2 * self.k2_b;
        if has {
            coef += mr2 * uc2;
        }
        acc += coef * be;
        if accel {
            if self.e_ba != 0.0 {
                acc += wd * self.e_ba * al;
            }
            if has {
                let c2h = c2 - 0.5 * self.n as f64;
                acc += wd * mr2 * (c2h * al + cs * be);
            }
        }
        force[3] = acc;
    }

    /// `Model::tangents_spin` for the pattern.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn tangents(
        &self,
        spin: SpinState,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        dq: &mut [f64],
        dqd: &mut [f64],
    ) {
        let d = self.n + 4;
        dq.fill(0.0);
        dqd.fill(0.0);
        let (w, wd) = (spin.omega, spin.omega_dot);
        let accel = wd != 0.0;
        let w2 = w * w;
        let (mr, mr2) = (self.m_r, self.m_r2);
        let (x, y, xd, yd) = (q[0], q[1], qd[0], qd[1]);
        let (xdd, ydd) = (qdd[0], qdd[1]);
        let (al, be, ald, bed, aldd, bedd) = (q[2], q[3], qd[2], qd[3], qdd[2], qdd[3]);
        let (a0x, a0y) = if accel {
            (
                -2.0 * w * yd - w2 * x - wd * y,
                2.0 * w * xd - w2 * y + wd * x,
            )
        } else {
            (-2.0 * w * yd - w2 * x, 2.0 * w * xd - w2 * y)
        };
        let (mut c2, mut cs) = (0.0, 0.0);
        let (mut pcs, mut ps2, mut pc2) = (0.0, 0.0, 0.0);
        let (mut us2, mut uc2, mut ucs) = (0.0, 0.0, 0.0);
        let mut sum_pdd = 0.0;
        for i in 0..self.n {
            let col = 4 + i;
            let (s, c) = q[col].sin_cos();
            let (s2a, c2a) = (2.0 * s * c, c * c - s * s);
            let pd = qd[col];
            let pdd = qdd[col];
            let pa = pdd + wd;
            let uu = 2.0 * w * pd + w2;
            let wi = w + pd;
            c2 += c * c;
            cs += c * s;
            pcs += pd * c * s;
            ps2 += pd * s * s;
            pc2 += pd * c * c;
            us2 += uu * s * s;
            uc2 += uu * c * c;
            ucs += uu * c * s;
            sum_pdd += pdd;
            dq[col] = -mr * c * pa + mr * wi * wi * s;
            dqd[col] = -2.0 * mr * wi * c;
            dq[d + col] = -mr * s * pa - mr * wi * wi * c;
            dqd[d + col] = -2.0 * mr * wi * s;
            dq[2 * d + col] += mr2 * (s2a * aldd - c2a * bedd)
                + 2.0 * mr2 * pd * (c2a * ald + s2a * bed)
                + mr2 * uu * (s2a * al - c2a * be);
            if accel {
                dq[2 * d + col] += wd * mr2 * (-be * s2a - al * c2a);
            }
            dqd[2 * d + col] +=
                2.0 * mr2 * (c * s * ald + s * s * bed) + 2.0 * w * mr2 * (s * s * al - c * s * be);
            dq[3 * d + col] += mr2 * (-c2a * aldd - s2a * bedd)
                + 2.0 * mr2 * pd * (s2a * ald - c2a * bed)
                - mr2 * uu * (c2a * al + s2a * be);
            if accel {
                dq[3 * d + col] += wd * mr2 * (-al * s2a + be * c2a);
            }
            dqd[3 * d + col] += -2.0 * mr2 * (c * c * ald + c * s * bed)
                + 2.0 * w * mr2 * (c * c * be - c * s * al);
            let row = col * d;
            let (mut kx, mut ky) = (mr * s * w2, -mr * c * w2);
            if accel {
                kx += mr * c * wd;
                ky += mr * s * wd;
            }
            dq[row] = kx;
            dq[row + 1] = ky;
            dq[row + col] = -mr * c * xdd - mr * s * ydd - mr * (c * a0x + s * a0y);
            dqd[row] = 2.0 * mr * w * c;
            dqd[row + 1] = 2.0 * mr * w * s;
            dqd[row + col] = self.drag;
        }
        let has = self.n > 0;
        let mt = self.mt;
        // row x
        dq[0] += mt * -w2;
        if accel {
            dq[1] += mt * -wd;
        }
        dqd[1] += mt * -(2.0 * w);
        dqd[0] += self.ct;
        dq[1] += self.ct * -w;
        dq[0] += self.k_x + w * 0.0 + w2 * 0.0;
        dq[3] += self.k_xb + w * 0.0 + w2 * 0.0;
        // row y
        dq[d + 1] += mt * -w2;
        if accel {
            dq[d] += mt * wd;
        }
        dqd[d] += mt * (2.0 * w);
        dqd[d + 1] += self.ct;
        dq[d] += self.ct * w;
        dq[d + 1] += self.k_y + w * 0.0 + w2 * 0.0;
        dq[d + 2] += self.k_ya + w * 0.0 + w2 * 0.0;
        // row a
        let r = 2 * d;
        let mut coef = self.c_a + w * 0.0;
        if has {
            coef += 2.0 * mr2 * pcs;
        }
        dqd[r + 2] += coef;
        if self.g_ab != 0.0 || has {
            let mut coef = if self.g_ab != 0.0 {
                0.0 + w * self.g_ab
            } else {
                0.0
            };
            if has {
                coef += 2.0 * mr2 * ps2;
            }
            dqd[r + 3] += coef;
        }
        dq[r + 1] += self.k_ay + w * 0.0 + w2 * 0.0;
        let mut coef = self.kr_a + w * 0.0 + w2 * self.k2_a;
        if has {
            coef += mr2 * us2;
        }
        dq[r + 2] += coef;
        if has {
            dq[r + 3] += -mr2 * ucs;
            dq[r + 3] += mr2 * sum_pdd;
        }
        if accel {
            if self.e_ab != 0.0 {
                dq[r + 3] += wd * self.e_ab;
            }
            if has {
                let f = wd * mr2;
                let c2h = c2 - 0.5 * self.n as f64;
                dq[r + 3] += f * c2h;
                dq[r + 2] -= f * cs;
            }
        }
        // row b
        let r = 3 * d;
        if self.g_ba != 0.0 || has {
            let mut coef = if self.g_ba != 0.0 {
                0.0 + w * self.g_ba
            } else {
                0.0
            };
            if has {
                coef -= 2.0 * mr2 * pc2;
            }
            dqd[r + 2] += coef;
        }
        let mut coef = self.c_b + w * 0.0;
        if has {
            coef -= 2.0 * mr2 * pcs;
        }
        dqd[r + 3] += coef;
        dq[r] += self.k_bx + w * 0.0 + w2 * 0.0;
        if has {
            dq[r + 2] += -mr2 * ucs;
        }
        let mut coef = self.kr_b + w * 0.0 + w2 * self.k2_b;
        if has {
            coef += mr2 * uc2;
        }
        dq[r + 3] += coef;
        if accel {
            if self.e_ba != 0.0 {
                dq[r + 2] += wd * self.e_ba;
            }
            if has {
                let f = wd * mr2;
                let c2h = c2 - 0.5 * self.n as f64;
                dq[r + 2] += f * c2h;
                dq[r + 3] += f * cs;
            }
        }
    }
}
