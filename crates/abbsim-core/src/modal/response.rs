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
    /// where the amplitude is 0 (at ω = 0).
    pub phase: Vec<Vec<f64>>,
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
    let mut out = UnbalanceResponse {
        omega: omegas.to_vec(),
        q: Vec::with_capacity(omegas.len()),
        amplitude: vec![Vec::with_capacity(omegas.len()); bare.rotor().nodes.len()],
        phase: vec![Vec::with_capacity(omegas.len()); bare.rotor().nodes.len()],
    };
    for (k, &w) in omegas.iter().enumerate() {
        if k % 256 == 255 && cancel() {
            return Err(AbbError::Cancelled);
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
        }
        out.q.push(q);
    }
    Ok(out)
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
