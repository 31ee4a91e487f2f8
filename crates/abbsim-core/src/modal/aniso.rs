//! Modes of the rotor alone on anisotropic supports: the eigenvalues of its real stationary-frame
//! matrices, exact for the rotor without balls (issue 23, deliverable 4).
//!
//! # The stationary-frame matrices
//!
//! With supports that differ in the two directions the circular coordinates of [`super::frames`]
//! do not decouple, but the rotor without balls is still time-invariant in the stationary
//! frame: `M ẍ + D ẋ + E x = 0` (real, `nr × nr`). The model's spinning-frame rows are these
//! rotated, `Rᵀ(θ)` times them with `x = R(θ) q`, so at θ = 0, where the frames coincide
//! (`ẋ = q̇ + ωSq`, `ẍ = q̈ + 2ωSq̇ + ω²S²q`), the spinning-frame tangents at θ = 0 give
//!
//! ```text
//! D = C(θ=0) − 2ω M S,      E = K(θ=0) − ω D S − ω² M S²
//! ```
//!
//! (S the rotation generator of the nodes' pairs). The modes are the eigenpairs of the real
//! first-order matrix `[[0, I], [−M⁻¹E, −M⁻¹D]]` (2·nr), one mode per complex-conjugate pair
//! (and per real eigenvalue).
//!
//! # Whirl
//!
//! A mode's orbit at each node is an ellipse: the sum of a forward circle `|X_u + iX_v|` and a
//! backward circle `|X_u − iX_v|` of its translation (eigenvector X of the eigenvalue with
//! Im s > 0; ROSS's criterion, as in the module docs of [`super`], on the nodes' translations
//! as ROSS's whirl is: with anisotropic supports a tilt pair can turn the other way). The node
//! whirls forward where the forward circle is larger, and its orbit counts as a line where
//! the two circles agree to [`LINE_ORBIT_REL`] of their size. A mode whose translations do not
//! move (below 1e-6 of its largest circle: a conical mode of a rotor without translation–tilt
//! coupling) is judged by its tilt pairs. The mode's eigenvalue is reported as `s` when the forward circles carry
//! more (sum of squares over the pairs), else as `s̄` (so Im s < 0 is backward whirl, as for the
//! isotropic rotor), and its whirl is `Forward`, `Backward` or `Mixed` by [`super::whirl_of`]. A
//! mode whose orbits are lines (equal circles: e.g. the anisotropic Jeffcott rotor without
//! damping, which vibrates along x or along y) is `Mixed`; on the anisotropic rotor the whirl
//! of a mode changes with speed, forward below the lower of two split criticals, backward
//! between them. There is no rotating-frame eigenvalue (the spinning-frame equations are
//! periodic): `eigenvalue_rotating` is NaN.

use nalgebra::{Complex, DMatrix};

use super::{Mode, STABLE_REL, Whirl, damping_of, whirl_of};
use crate::error::{AbbError, Result};
use crate::linalg::eigenpairs::eigenpairs_real;
use crate::linearize::linearize_spin;
use crate::model::{Model, SpinState};

/// Relative difference of a node's forward and backward circles (against their sum) below
/// which its orbit counts as a line (neither direction).
pub const LINE_ORBIT_REL: f64 = 1e-9;

/// The real stationary-frame matrices (M, D, E) of the rotor without balls `bare` at ω (module
/// docs).
///
/// # Errors
/// As [`linearize_spin`].
pub fn stationary_matrices(
    bare: &Model,
    omega: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let nr = bare.ndof();
    let lin = linearize_spin(
        &bare.with_omega(omega),
        &vec![0.0; nr],
        SpinState::new(omega, 0.0, 0.0),
    )?;
    let mut s = DMatrix::<f64>::zeros(nr, nr);
    for (i, e) in bare.rotor().rotation_generator().iter().enumerate() {
        if let Some((j, c)) = e {
            s[(i, *j)] = *c;
        }
    }
    let d = &lin.c - &lin.m * &s * (2.0 * omega);
    let e = &lin.k - &d * &s * omega - &lin.m * &s * &s * (omega * omega);
    Ok((lin.m, d, e))
}

/// The modes of the rotor alone on anisotropic supports at ω (module docs), unsorted.
///
/// # Errors
/// [`AbbError::InvalidOption`] if the mass matrix is singular; [`AbbError::Eigen`].
pub fn modes(bare: &Model, omega: f64) -> Result<Vec<Mode>> {
    let translations: Vec<[usize; 2]> = bare.rotor().nodes.iter().map(|n| n.translation).collect();
    let all: Vec<[usize; 2]> = bare
        .rotor()
        .nodes
        .iter()
        .flat_map(|n| std::iter::once(n.translation).chain(n.tilt))
        .collect();
    let nr = bare.ndof();
    let (m, d, e) = stationary_matrices(bare, omega)?;
    let lu = m.lu();
    let (Some(mk), Some(md)) = (lu.solve(&e), lu.solve(&d)) else {
        return Err(AbbError::option(
            "M",
            "(matrix)",
            "the rotor's mass matrix is singular",
        ));
    };
    let mut a = DMatrix::<f64>::zeros(2 * nr, 2 * nr);
    for i in 0..nr {
        a[(i, nr + i)] = 1.0;
        for j in 0..nr {
            a[(nr + i, j)] = -mk[(i, j)];
            a[(nr + i, nr + j)] = -md[(i, j)];
        }
    }
    let ep = eigenpairs_real(&a)?;
    let radius = ep.values.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let i1 = Complex::new(0.0, 1.0);
    let mut out = Vec::with_capacity(nr);
    for (lam, v) in ep.values.iter().zip(&ep.vectors) {
        if lam.im < 0.0 {
            continue; // the conjugate of a mode already counted
        }
        let x = &v[..nr];
        let circles_of = |pairs: &[[usize; 2]]| -> Vec<(f64, f64)> {
            pairs
                .iter()
                .map(|&[u, w]| ((x[u] + i1 * x[w]).norm(), (x[u] - i1 * x[w]).norm()))
                .collect()
        };
        // the translations' orbits, as ROSS; a mode whose translations do not move (a pure
        // conical mode of a rotor without translation–tilt coupling) by its tilt pairs
        let big = |c: &[(f64, f64)]| c.iter().map(|c| c.0.max(c.1)).fold(0.0, f64::max);
        let circles = {
            let t = circles_of(&translations);
            let a = circles_of(&all);
            if big(&t) <= 1e-6 * big(&a) { a } else { t }
        };
        let (fa, fb) = circles
            .iter()
            .fold((0.0, 0.0), |acc, c| (acc.0 + c.0 * c.0, acc.1 + c.1 * c.1));
        let zero_freq = lam.im.abs() <= 1e-12 * lam.norm();
        let forward = fa >= fb;
        let s = if forward { *lam } else { lam.conj() };
        let whirl = if zero_freq {
            Whirl::Mixed
        } else {
            let big = circles.iter().map(|c| c.0.max(c.1)).fold(0.0, f64::max);
            let dirs: Vec<(f64, i8)> = circles
                .iter()
                .map(|&(f, b)| {
                    let dir = if (f - b).abs() <= LINE_ORBIT_REL * (f + b) {
                        0
                    } else if f > b {
                        1
                    } else {
                        -1
                    };
                    (f.hypot(b), dir)
                })
                .collect();
            if dirs.iter().any(|d| d.1 == 0 && d.0 > 1e-6 * big) {
                Whirl::Mixed
            } else {
                whirl_of(&dirs)
            }
        };
        let norm = x.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        let shape: Vec<Complex<f64>> = x
            .iter()
            .map(|c| {
                let c = c / norm.max(f64::MIN_POSITIVE);
                if forward { c } else { c.conj() }
            })
            .collect();
        let (log_dec, damping_ratio) = damping_of(s);
        out.push(Mode {
            eigenvalue: s,
            eigenvalue_rotating: Complex::new(f64::NAN, f64::NAN),
            frequency: s.im.abs(),
            whirl,
            log_dec,
            damping_ratio,
            rotor_share: 1.0,
            ball_share: 0.0,
            stable: s.re < -STABLE_REL * radius,
            shape,
        });
    }
    Ok(out)
}
