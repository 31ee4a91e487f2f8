//! The unbalance response of the rotor without its balls: the steady synchronous whirl that the
//! imbalance drives at each spin speed (issue 23, deliverable 5, for the isotropic supports of
//! today's rotors).
//!
//! # The model solved
//!
//! The model's rotor and imbalance with no races (the balls removed, their mass too), at
//! constant spin ω. With supports that are isotropic (every rotor abbsim builds today) the
//! equations in the frame spinning with the shaft are autonomous, and the synchronous whirl is an
//! equilibrium there: q̇ = q̈ = 0 in the model's own rows, which are linear in q for the rotor
//! without balls, `A(ω) q = ω² f₂ (+ the couple terms)`. One Newton step from q = 0 with the
//! model's tangent solves it exactly (to rounding). The amplitude at a node is the distance of
//! its centre from the axis, `|(u, v)|`, the same in the stationary frame (a circular
//! synchronous whirl); the phase is the angle of (u, v) from the spinning frame's x axis (the
//! direction of the paper's mass centre, phase 0 of an imbalance), positive ahead in the
//! direction of spin, so a response that lags the imbalance has a negative phase.
//!
//! For the Jeffcott rotor (mass M, stiffness k, stationary damping c) this is
//! `z = ω² M ε / (k − M ω² + i c ω)`, which the tests check.
//!
//! # Anisotropic supports
//!
//! With supports that differ in the two directions the stationary-frame equations of the rotor
//! without balls are still time-invariant and the imbalance force turns at Ω, so each node's
//! centre moves on an ellipse: `x + i y = A e^{iΩt} + B e^{−iΩt}`, a forward circle of radius
//! |A| and a backward one of radius |B|. In the spinning frame that is `A + B e^{−2iθ}`: a
//! constant plus a harmonic at 2θ, exactly, so the steady whirl solves the harmonic balance on
//! {1, cos 2θ, sin 2θ} of the model's own rows, which is exact here (the rows are linear in q
//! with coefficients in cos 2θ and sin 2θ; their 4θ part vanishes for the exact solution). The
//! tangents at θ = 0, π/4, π/2 give the coefficients; one linear solve of 3·nr unknowns per
//! speed. Then:
//! * `amplitude` is the ellipse's major semi-axis |A| + |B| (the largest distance from the
//!   axis; for isotropic supports |(u, v)|, as above), `forward` |A| and `backward` |B| (the
//!   whirl is forward where |A| > |B|, backward where |B| > |A|: between the split criticals);
//! * `amplitude_x`, `amplitude_y` the amplitudes of the stationary x and y displacements
//!   (|A + B̄| and |A − B̄|: the per-direction Bode plot of two probes), with their phases
//!   `phase_x`, `phase_y` against the imbalance (stationary x of the imbalance: cos Ωt);
//! * `phase` the phase of the forward component, arg A (for isotropic supports the phase
//!   above).
//!
//! The stationary frame's x axis is the spinning frame's at t = 0, where the imbalance points
//! along x (phase 0).

use nalgebra::Complex;

use crate::error::{AbbError, Result};
use crate::linalg::{lu_factor, lu_solve};
use crate::model::{Imbalance, Model};

/// The unbalance response over speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct UnbalanceResponse {
    /// Spin speeds, rad/s.
    pub omega: Vec<f64>,
    /// The rotor coordinates of the steady whirl at each speed (spinning frame, SI units and
    /// radians), `omega.len()` rows of `rotor_ndof` values.
    pub q: Vec<Vec<f64>>,
    /// Per node of the rotor: its amplitude `|(u, v)|` at each speed, m.
    pub amplitude: Vec<Vec<f64>>,
    /// Per node: the phase `atan2(v, u)` at each speed, rad, unwrapped along the speeds; NaN
    /// where the amplitude is 0 (at ω = 0). For anisotropic supports the phase of the forward
    /// component (module docs).
    pub phase: Vec<Vec<f64>>,
    /// Per node: the radius |A| of the forward whirl component at each speed, m (the amplitude
    /// for isotropic supports).
    pub forward: Vec<Vec<f64>>,
    /// Per node: the radius |B| of the backward whirl component at each speed, m (0 for
    /// isotropic supports).
    pub backward: Vec<Vec<f64>>,
    /// Per node: the amplitude of the stationary-frame x displacement at each speed, m.
    pub amplitude_x: Vec<Vec<f64>>,
    /// Per node: the amplitude of the stationary-frame y displacement at each speed, m.
    pub amplitude_y: Vec<Vec<f64>>,
    /// Per node: the phase of the stationary x displacement against the imbalance's
    /// (cos Ωt), rad, unwrapped; NaN where its amplitude is 0.
    pub phase_x: Vec<Vec<f64>>,
    /// Per node: the phase of the stationary y displacement against the imbalance's x
    /// (cos Ωt; an isotropic rotor's y lags its x by π/2), rad, unwrapped; NaN where its
    /// amplitude is 0.
    pub phase_y: Vec<Vec<f64>>,
    /// Per speed, per rotor coordinate: its complex amplitude `X` in the stationary frame,
    /// `x_i(t) = Re(X_i e^{iΩt})` (SI units and radians; a tilt pair (a, b) as a translation
    /// pair: a point at axial distance z of the node's plane moves by (x + z b, y − z a), so
    /// its amplitudes are `X_u + z X_b` and `X_v − z X_a`).
    pub stationary: Vec<Vec<Complex<f64>>>,
}

/// The stationary complex amplitudes of every coordinate from each pair's forward and
/// backward circles (A, B): `X_u = A + B̄`, `X_v = −i (A − B̄)` (module docs).
fn stationary_of(
    rotor: &crate::model::LinearRotor,
    circles: &[(usize, usize, Complex<f64>, Complex<f64>)],
) -> Vec<Complex<f64>> {
    let mut x = vec![Complex::new(0.0, 0.0); rotor.ndof()];
    let i1 = Complex::new(0.0, 1.0);
    for &(u, v, a, b) in circles {
        x[u] = a + b.conj();
        x[v] = -i1 * (a - b.conj());
    }
    x
}

/// The pairs (u, v) of every node: translation and tilt.
fn all_pairs(rotor: &crate::model::LinearRotor) -> Vec<[usize; 2]> {
    rotor
        .nodes
        .iter()
        .flat_map(|n| std::iter::once(n.translation).chain(n.tilt))
        .collect()
}

/// `ph` unwrapped against the last finite value of `prev`.
fn unwrap(prev: &[f64], mut ph: f64) -> f64 {
    if let Some(&last) = prev.iter().rev().find(|x| x.is_finite())
        && ph.is_finite()
    {
        let two_pi = std::f64::consts::TAU;
        ph -= two_pi * ((ph - last) / two_pi).round();
    }
    ph
}

/// The angle of (re, im), NaN at 0.
fn angle(re: f64, im: f64) -> f64 {
    if re == 0.0 && im == 0.0 {
        f64::NAN
    } else {
        im.atan2(re)
    }
}

/// A pivot of the steady-whirl matrix at most this fraction of its largest entry makes the
/// speed singular (an undamped critical speed to working precision).
pub const SINGULAR_PIVOT: f64 = 1e-13;

/// Largest number of speeds of one unbalance response.
pub const MAX_RESPONSE_SPEEDS: usize = 1_000_000;

/// The unbalance response of `model`'s rotor without its balls at each speed of `omegas`
/// (rad/s, finite, ≥ 0; module docs).
///
/// # Errors
/// [`AbbError::InvalidOption`] for an empty or too long list, a speed that is not finite or is
/// negative, or a speed at which the rotor's steady whirl is singular (an undamped critical
/// speed), named with the speed.
pub fn unbalance_response(model: &Model, omegas: &[f64]) -> Result<UnbalanceResponse> {
    unbalance_response_with_cancel(model, omegas, &mut || false)
}

/// [`unbalance_response`] with a cancellation hook, polled every 256 speeds.
///
/// # Errors
/// As [`unbalance_response`], plus [`AbbError::Cancelled`].
pub fn unbalance_response_with_cancel(
    model: &Model,
    omegas: &[f64],
    cancel: &mut dyn FnMut() -> bool,
) -> Result<UnbalanceResponse> {
    if omegas.is_empty() || omegas.len() > MAX_RESPONSE_SPEEDS {
        return Err(AbbError::option(
            "omega",
            format!("{} speeds", omegas.len()),
            format!("must have 1 to {MAX_RESPONSE_SPEEDS} speeds"),
        ));
    }
    if let Some(w) = omegas.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(AbbError::option(
            "omega",
            w,
            "must be finite and >= 0 rad/s",
        ));
    }
    let rotor = model.rotor().clone();
    let nr = rotor.ndof();
    let imb = model.imbalance();
    let imbalance = Imbalance {
        omega2: imb.omega2[..nr].to_vec(),
        omega_dot: imb.omega_dot[..nr].to_vec(),
        polar_inertia: imb.polar_inertia,
    };
    let bare = Model::from_parts(rotor, vec![], imbalance, 0.0)?;
    let zero = vec![0.0; nr];
    let (mut work, mut res) = (vec![0.0; nr * nr], vec![0.0; nr]);
    let (mut dq, mut dqd) = (vec![0.0; nr * nr], vec![0.0; nr * nr]);
    let mut piv = vec![0usize; nr];
    let per_node = || vec![Vec::with_capacity(omegas.len()); bare.rotor().nodes.len()];
    let mut out = UnbalanceResponse {
        omega: omegas.to_vec(),
        q: Vec::with_capacity(omegas.len()),
        amplitude: per_node(),
        phase: per_node(),
        forward: per_node(),
        backward: per_node(),
        amplitude_x: per_node(),
        amplitude_y: per_node(),
        phase_x: per_node(),
        phase_y: per_node(),
        stationary: Vec::with_capacity(omegas.len()),
    };
    let pairs = all_pairs(bare.rotor());
    let aniso = bare.rotor().is_anisotropic();
    for (k, &w) in omegas.iter().enumerate() {
        if k % 256 == 255 && cancel() {
            return Err(AbbError::Cancelled);
        }
        if aniso {
            let (a, c, s) = harmonic_whirl(&bare, w)?;
            push_elliptic(&mut out, bare.rotor(), &a, &c, &s);
            let circles: Vec<_> = pairs
                .iter()
                .map(|&[u, v]| {
                    let (ca, cb) = circles_of(&a, &c, &s, u, v);
                    (u, v, ca, cb)
                })
                .collect();
            out.stationary.push(stationary_of(bare.rotor(), &circles));
            out.q.push(a);
            continue;
        }
        let m = bare.with_omega(w);
        m.residual(&zero, &zero, &zero, &mut work, &mut res);
        m.tangents(&zero, &zero, &zero, &mut dq, &mut dqd);
        // the size of the terms that cancel at a critical speed: stiffness and ω² mass
        let r = bare.rotor();
        let amax = |m: &[f64]| m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let big = amax(&dq).max(amax(&r.stiffness)).max(w * w * amax(&r.mass));
        // a pivot at rounding level of the matrix: singular to working precision (an undamped
        // critical speed hit to rounding), not a finite response
        if !lu_factor(&mut dq, nr, &mut piv)
            || (0..nr).any(|i| dq[i * nr + i].abs() <= SINGULAR_PIVOT * big)
        {
            return Err(AbbError::option(
                "omega",
                w,
                "the rotor's steady whirl is singular at this speed (an undamped critical speed)",
            ));
        }
        let mut q: Vec<f64> = res.iter().map(|r| -r).collect();
        lu_solve(&dq, nr, &piv, &mut q);
        if q.iter().any(|x| !x.is_finite()) {
            return Err(AbbError::option(
                "omega",
                w,
                "the rotor's steady whirl is not finite at this speed",
            ));
        }
        for (j, node) in bare.rotor().nodes.iter().enumerate() {
            let [u, v] = node.translation;
            let amp = q[u].hypot(q[v]);
            out.amplitude[j].push(amp);
            // no whirl (ω = 0, or a node the imbalance does not move): no phase
            let mut ph = if amp > 0.0 {
                q[v].atan2(q[u])
            } else {
                f64::NAN
            };
            if let Some(&prev) = out.phase[j].iter().rev().find(|x| x.is_finite())
                && ph.is_finite()
            {
                // unwrap along the speeds
                let two_pi = std::f64::consts::TAU;
                ph -= two_pi * ((ph - prev) / two_pi).round();
            }
            out.phase[j].push(ph);
            // a circular forward whirl: x = Re(z e^{iΩt}), y = Re(−i z e^{iΩt}), z = u + iv
            out.forward[j].push(amp);
            out.backward[j].push(0.0);
            out.amplitude_x[j].push(amp);
            out.amplitude_y[j].push(amp);
            let px = unwrap(&out.phase_x[j], angle(q[u], q[v]));
            out.phase_x[j].push(px);
            let py = unwrap(&out.phase_y[j], angle(q[v], -q[u]));
            out.phase_y[j].push(py);
        }
        let circles: Vec<_> = pairs
            .iter()
            .map(|&[u, v]| (u, v, Complex::new(q[u], q[v]), Complex::new(0.0, 0.0)))
            .collect();
        out.stationary.push(stationary_of(bare.rotor(), &circles));
        out.q.push(q);
    }
    Ok(out)
}

/// The forward and backward circles (A, B) of pair (u, v) of the whirl
/// `a + c cos 2θ + s sin 2θ` ([`push_elliptic`]).
fn circles_of(a: &[f64], c: &[f64], s: &[f64], u: usize, v: usize) -> (Complex<f64>, Complex<f64>) {
    (
        Complex::new(a[u], a[v]),
        Complex::new(0.5 * (c[u] - s[v]), 0.5 * (c[v] + s[u])),
    )
}

/// The steady whirl of the rotor without balls `bare` on anisotropic supports at ω (module
/// docs): `q = a + c cos 2θ + s sin 2θ` by the exact harmonic balance, (a, c, s).
fn harmonic_whirl(bare: &Model, w: f64) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    use crate::model::SpinState;
    let nr = bare.ndof();
    let zero = vec![0.0; nr];
    let (mut mass, mut res) = (vec![0.0; nr * nr], vec![0.0; nr]);
    bare.mass_force_spin(SpinState::constant(w), &zero, &zero, &mut mass, &mut res);
    let tangents = |theta: f64| {
        let (mut k, mut c) = (vec![0.0; nr * nr], vec![0.0; nr * nr]);
        bare.tangents_spin(
            SpinState::new(w, 0.0, theta),
            &zero,
            &zero,
            &zero,
            &mut k,
            &mut c,
        );
        (k, c)
    };
    let q4 = std::f64::consts::FRAC_PI_4;
    let ((k0, c0), (k45, c45), (k90, c90)) = (tangents(0.0), tangents(q4), tangents(2.0 * q4));
    let [km, kc, ks] = crate::model::harmonics_of_samples(&k0, &k45, &k90);
    let [cm, cc, cs] = crate::model::harmonics_of_samples(&c0, &c45, &c90);
    // unknowns (a, c, s); rows: constant, cos 2θ, sin 2θ (module docs)
    let n3 = 3 * nr;
    let mut big = vec![0.0; n3 * n3];
    let mut rhs = vec![0.0; n3];
    let w2 = 2.0 * w;
    let w4 = 4.0 * w * w;
    for i in 0..nr {
        rhs[i] = -res[i];
        for j in 0..nr {
            let ij = i * nr + j;
            let mut put = |r: usize, c: usize, v: f64| big[(r * nr + i) * n3 + c * nr + j] += v;
            // constant: K a + ½Kc c + ½Ks s + ½Cc (2ω s) − ½Cs (2ω c)
            put(0, 0, km[ij]);
            put(0, 1, 0.5 * kc[ij] - 0.5 * cs[ij] * w2);
            put(0, 2, 0.5 * ks[ij] + 0.5 * cc[ij] * w2);
            // cos 2θ: Kc a + (K − 4ω² M) c + C (2ω s)
            put(1, 0, kc[ij]);
            put(1, 1, km[ij] - w4 * mass[ij]);
            put(1, 2, cm[ij] * w2);
            // sin 2θ: Ks a − C (2ω c) + (K − 4ω² M) s
            put(2, 0, ks[ij]);
            put(2, 1, -cm[ij] * w2);
            put(2, 2, km[ij] - w4 * mass[ij]);
        }
    }
    let amax = |m: &[f64]| m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let scale = amax(&big);
    let mut piv = vec![0usize; n3];
    if !lu_factor(&mut big, n3, &mut piv)
        || (0..n3).any(|i| big[i * n3 + i].abs() <= SINGULAR_PIVOT * scale)
    {
        return Err(AbbError::option(
            "omega",
            w,
            "the rotor's steady whirl is singular at this speed (an undamped critical speed)",
        ));
    }
    lu_solve(&big, n3, &piv, &mut rhs);
    if rhs.iter().any(|x| !x.is_finite()) {
        return Err(AbbError::option(
            "omega",
            w,
            "the rotor's steady whirl is not finite at this speed",
        ));
    }
    Ok((
        rhs[..nr].to_vec(),
        rhs[nr..2 * nr].to_vec(),
        rhs[2 * nr..].to_vec(),
    ))
}

/// The per-node outputs of an elliptic whirl `q = a + c cos 2θ + s sin 2θ` (spinning frame):
/// with complex pair values, `a + c cos 2θ + s sin 2θ = A + B e^{−2iθ}` has B = (c + i s)/2
/// (its e^{2iθ} part (c − i s)/2 vanishes for the exact whirl), so the stationary
/// `x + i y = A e^{iθ} + B e^{−iθ}`.
fn push_elliptic(
    out: &mut UnbalanceResponse,
    rotor: &crate::model::LinearRotor,
    a: &[f64],
    c: &[f64],
    s: &[f64],
) {
    for (j, node) in rotor.nodes.iter().enumerate() {
        let [u, v] = node.translation;
        let (ar, ai) = (a[u], a[v]);
        // B = (c + i s)/2 with c = c_u + i c_v, s = s_u + i s_v
        let (br, bi) = (0.5 * (c[u] - s[v]), 0.5 * (c[v] + s[u]));
        let (fa, fb) = (ar.hypot(ai), br.hypot(bi));
        out.forward[j].push(fa);
        out.backward[j].push(fb);
        out.amplitude[j].push(fa + fb);
        let ph = unwrap(&out.phase[j], angle(ar, ai));
        out.phase[j].push(ph);
        // X = A + B̄, Y = −i (A − B̄)
        let (xr, xi) = (ar + br, ai - bi);
        let (dr, di) = (ar - br, ai + bi);
        let (yr, yi) = (di, -dr);
        out.amplitude_x[j].push(xr.hypot(xi));
        out.amplitude_y[j].push(yr.hypot(yi));
        let px = unwrap(&out.phase_x[j], angle(xr, xi));
        out.phase_x[j].push(px);
        let py = unwrap(&out.phase_y[j], angle(yr, yi));
        out.phase_y[j].push(py);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Param, Params, RotorKind};

    #[test]
    fn jeffcott_closed_form() {
        let p = Params::paper()
            .with_rotor(RotorKind::Jeffcott)
            .with(Param::ZetaT, 0.05)
            .expect("valid");
        let model = Model::new(&p);
        let w0 = p.omega0();
        let ws: Vec<f64> = (0..41).map(|k| w0 * 0.1 * k as f64).collect();
        let r = unbalance_response(&model, &ws).expect("response");
        let (mm, k, c, me) = (
            p.mass_rotor(),
            12.0 * p.ei() / p.length().powi(3),
            p.c_t(),
            p.mass_rotor() * p.eccentricity(),
        );
        for (i, &w) in ws.iter().enumerate() {
            let (re, im) = (k - mm * w * w, c * w);
            let amp = w * w * me / re.hypot(im);
            let ph = (-im).atan2(re);
            assert!(
                (r.amplitude[0][i] - amp).abs() <= 1e-12 * amp.max(1e-300),
                "{w}: {} vs {amp}",
                r.amplitude[0][i]
            );
            if w == 0.0 {
                assert!(r.phase[0][i].is_nan());
            } else {
                let d = r.phase[0][i] - ph;
                let d = d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
                assert!(d.abs() <= 1e-12, "{w}: phase {} vs {ph}", r.phase[0][i]);
            }
        }
    }

    #[test]
    fn bad_speeds_are_refused() {
        let m = Model::new(&Params::paper());
        assert!(unbalance_response(&m, &[]).is_err());
        assert!(unbalance_response(&m, &[f64::NAN]).is_err());
        assert!(unbalance_response(&m, &[-1.0]).is_err());
    }
}
