//! The Floquet path of [`Problem`] (anisotropic supports: the spinning-frame equations are
//! periodic; [`crate::stability::floquet`]): the harmonic state matrices, the monodromy, the
//! multipliers and the report.

use nalgebra::{Complex, DMatrix};

use super::{Prepared, PreparedAt, Problem, Spectrum};
use crate::error::{AbbError, Result};
use crate::linalg::eigen::{eigen_checked, eigen_faer};
use crate::stability::StabilityReport;
use crate::stability::floquet::Harmonic;
use crate::stability::general::FAER_MIN_DIM;
use crate::stability::structural::{Structural, verdict_from};

impl Problem {
    /// Whether the analysis at the scaled spin `w` is a Floquet problem: anisotropic supports
    /// and w ≠ 0 (at w = 0 the spinning frame is the stationary one and the equations are
    /// autonomous, with the supports at θ = 0).
    pub(super) fn is_periodic(&self, w: f64) -> bool {
        w != 0.0 && self.scaled.model.rotor().is_anisotropic()
    }

    /// The harmonic state matrix of the linearization about the balanced state at the scaled
    /// spin `w` ([`super::floquet`]), from the tangents at θ = 0, π/4, π/2.
    fn harmonic(&self, p: &Prepared, w: f64) -> Result<Harmonic> {
        let model = &self.scaled.model;
        let d = model.ndof();
        let at = |theta: f64| -> Result<Vec<f64>> {
            let a = crate::linearize::linearize_spin(
                model,
                &p.q,
                crate::model::SpinState::new(w, 0.0, theta),
            )?
            .a;
            Ok(a.transpose().as_slice().to_vec())
        };
        let q = std::f64::consts::FRAC_PI_4;
        Ok(Harmonic::from_samples(&at(0.0)?, &at(q)?, &at(2.0 * q)?, d))
    }

    /// The monodromy matrix of the linearization about the balanced state over one period at
    /// the spin speed `omega` (rad/s), in the scaled units of [`Problem::scaled`] (2·ndof square,
    /// state (δq, δq̇)), and the number of steps it took. For isotropic supports it is
    /// `exp(A T)` of the autonomous state matrix (a cross-check of the method).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for ω = 0 or a speed too low
    /// ([`super::floquet::FLOQUET_MAX_STEPS`]); [`AbbError::NoEquilibrium`] without a balanced
    /// state; [`AbbError::Cancelled`].
    pub fn monodromy_at(
        &self,
        omega: f64,
        cancel: &mut dyn FnMut() -> bool,
    ) -> Result<(DMatrix<f64>, usize)> {
        let (w, p) = self.balanced_at(omega, "the monodromy matrix")?;
        let h = self.harmonic(&p, w)?;
        let n = 2 * h.d;
        let steps = h.steps(self.rho0(&h)?, w)?;
        let phi = h.monodromy(w, steps, cancel)?;
        Ok((DMatrix::from_row_slice(n, n, &phi), steps))
    }

    /// The harmonic state matrices `(A0, Ac, As)` of the linearization about the balanced state
    /// at the spin speed `omega` (rad/s), `A(t) = A0 + cos(2Ωt) Ac + sin(2Ωt) As` in the scaled
    /// units of [`Problem::scaled`] (time in 1/ω0; the period is π/(ω/ω0)), 2·ndof square: the
    /// linear periodic system whose monodromy [`Problem::monodromy_at`] integrates (for
    /// benchmarks and independent cross-checks).
    ///
    /// # Errors
    /// As [`Problem::monodromy_at`].
    pub fn harmonic_at(&self, omega: f64) -> Result<[DMatrix<f64>; 3]> {
        let (w, p) = self.balanced_at(omega, "the periodic state matrix")?;
        let h = self.harmonic(&p, w)?;
        let (d, n) = (h.d, 2 * h.d);
        let full = |b: &[f64], identity: bool| {
            let mut a = DMatrix::<f64>::zeros(n, n);
            for i in 0..d {
                if identity {
                    a[(i, d + i)] = 1.0;
                }
                for j in 0..n {
                    a[(d + i, j)] = b[i * n + j];
                }
            }
            a
        };
        Ok([full(&h.b0, true), full(&h.bc, false), full(&h.bs, false)])
    }

    /// The scaled spin of `omega` (rad/s) for a periodic analysis (`what`, for the error).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `omega` unless it is finite and nonzero.
    fn periodic_speed(&self, omega: f64, what: &str) -> Result<f64> {
        let w = omega / self.omega0();
        if !(w != 0.0 && w.is_finite()) {
            return Err(AbbError::option(
                "omega",
                omega,
                format!("{what} needs a finite nonzero spin speed (period pi/omega)"),
            ));
        }
        Ok(w)
    }

    /// [`Problem::periodic_speed`] and the balanced state there.
    ///
    /// # Errors
    /// The balanced state's error; [`AbbError::InvalidOption`] naming `omega` for a speed that
    /// is not finite and nonzero or without a balanced state.
    fn balanced_at(&self, omega: f64, what: &str) -> Result<(f64, PreparedAt<'_>)> {
        if let Err(e) = &self.balance {
            return Err(e.clone());
        }
        let w = self.periodic_speed(omega, what)?;
        let Some(p) = self.prepared_at(w)? else {
            return Err(AbbError::option(
                "omega",
                omega,
                "there is no balanced state at this spin speed",
            ));
        };
        Ok((w, p))
    }

    /// The spectral radius of A0 (the mean state matrix over a period).
    fn rho0(&self, h: &Harmonic) -> Result<f64> {
        let (d, n) = (h.d, 2 * h.d);
        let mut a = vec![0.0; n * n];
        for i in 0..d {
            a[i * n + d + i] = 1.0;
        }
        a[d * n..].copy_from_slice(&h.b0);
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        eigen_dim(&mut a, n, &mut re, &mut im)?;
        Ok(re
            .iter()
            .zip(&im)
            .fold(0.0f64, |m, (r, i)| m.max(r.hypot(*i))))
    }

    /// The Floquet analysis at the scaled spin `w` ([`super::floquet`]): multipliers with the
    /// `s.total` structural ones (closest to 1) set to exactly 1, exponents, and the spectrum
    /// (abscissa = largest ln|ρ|/T of the others, radius = largest |μ|), scaled units.
    pub(super) fn floquet(
        &self,
        p: &Prepared,
        w: f64,
        s: &Structural,
        cancel: &mut dyn FnMut() -> bool,
    ) -> Result<FloquetOut> {
        let h = self.harmonic(p, w)?;
        let n = 2 * h.d;
        let steps = h.steps(self.rho0(&h)?, w)?;
        let mut phi = h.monodromy(w, steps, cancel)?;
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        eigen_dim(&mut phi, n, &mut re, &mut im)?;
        let mut rho: Vec<Complex<f64>> = (0..n).map(|i| Complex::new(re[i], im[i])).collect();
        let mut keep = vec![true; n];
        for _ in 0..s.total.min(n) {
            let best = (0..n)
                .filter(|&i| keep[i])
                .min_by(|&a, &b| (rho[a] - 1.0).norm().total_cmp(&(rho[b] - 1.0).norm()));
            if let Some(i) = best {
                rho[i] = Complex::new(1.0, 0.0);
                keep[i] = false;
            }
        }
        let period = std::f64::consts::PI / w.abs();
        let mu: Vec<Complex<f64>> = rho
            .iter()
            .zip(&keep)
            .map(|(r, k)| {
                if !k {
                    Complex::new(0.0, 0.0)
                } else {
                    Complex::new(r.norm().ln(), r.im.atan2(r.re)) / period
                }
            })
            .collect();
        let mut abscissa = f64::NEG_INFINITY;
        let mut radius = 0.0f64;
        for (m, k) in mu.iter().zip(&keep) {
            if *k {
                abscissa = abscissa.max(m.re);
            }
            if m.norm().is_finite() {
                radius = radius.max(m.norm());
            }
        }
        Ok(FloquetOut {
            spectrum: Spectrum { abscissa, radius },
            multipliers: rho,
            exponents: mu,
            period,
        })
    }

    /// The Floquet analysis at the spin speed `omega` (rad/s) whatever the supports: for
    /// anisotropic ones it is [`Problem::analyze`]; for isotropic ones it is the cross-check of
    /// the autonomous analysis (multipliers `exp(λT)`, T = π/Ω).
    ///
    /// # Errors
    /// As [`Problem::monodromy_at`], and [`AbbError::Eigen`].
    pub fn analyze_floquet(&self, omega: f64) -> Result<StabilityReport> {
        let w = self.periodic_speed(omega, "the Floquet analysis")?;
        let Some(p) = self.prepared_at(w)? else {
            return Ok(StabilityReport::no_equilibrium());
        };
        let s = self.structural(&p, w);
        self.floquet_report(&p, w, &s)
    }

    /// [`Problem::analyze`] for a Floquet problem.
    pub(super) fn floquet_report(
        &self,
        p: &Prepared,
        w: f64,
        s: &Structural,
    ) -> Result<StabilityReport> {
        let f = self.floquet(p, w, s, &mut || false)?;
        let verdict = verdict_from(f.spectrum.abscissa, f.spectrum.radius, s);
        let w0 = self.omega0();
        let mut exponents: Vec<Complex<f64>> = f.exponents.iter().map(|z| z * w0).collect();
        exponents.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        let mut multipliers = f.multipliers;
        multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        let equilibrium =
            p.q.iter()
                .enumerate()
                .map(|(i, v)| self.scaled.to_si(i, *v))
                .collect();
        Ok(StabilityReport {
            verdict,
            eigen_verdict: verdict,
            abscissa: f.spectrum.abscissa * w0,
            eigenvalues: exponents,
            routh_hurwitz: None,
            char_poly: Vec::new(),
            equilibrium,
            structural_zeros: s.total,
            multipliers,
            period: Some(f.period / w0),
        })
    }
}

/// The Floquet analysis at one speed (scaled units).
pub(super) struct FloquetOut {
    pub(super) spectrum: Spectrum,
    pub(super) multipliers: Vec<Complex<f64>>,
    pub(super) exponents: Vec<Complex<f64>>,
    pub(super) period: f64,
}

/// Eigenvalues of a row-major `dim × dim` matrix (consumed) by the solver of its size.
fn eigen_dim(a: &mut [f64], dim: usize, re: &mut [f64], im: &mut [f64]) -> Result<()> {
    if dim >= FAER_MIN_DIM {
        eigen_faer(a, dim, re, im)
    } else {
        eigen_checked(a, dim, re, im)
    }
}
