//! The one stability engine: [`Problem`], the balanced state of one model prepared once —
//! scaled model, balanced shape, structured characteristic polynomial where the model offers the
//! structure, reduction of many-ball races — and evaluated at any spin speed (a map row varies
//! only ω). See the module docs of [`crate::stability`] for the method and the verdict rules.

use nalgebra::{Complex, DMatrix};

use super::detq::DetQRow;
use super::general::{FAER_MIN_DIM, General, check_problem_size};
use super::structural::{Structural, race_structural_zeros, routh_verdict, verdict_from};
use super::{DECISIVE_REL, FastVerdict, StabilityReport, Verdict, VerdictAbscissa};
use crate::error::{AbbError, Result};
use crate::linalg::eigen::{SMALL, eigen_checked, eigen_faer};
use crate::linalg::{charpoly, lu_factor};
use crate::model::{Balance, Model, Scaled};

mod periodic;

/// Largest matrix on the stack: 2·ndof ≤ 12.
const EIG_MAX: usize = SMALL;

/// Largest state matrix whose characteristic polynomial is formed for the Routh–Hurwitz test
/// (where the model has no structured one). Above it the polynomial is not formed: the
/// coefficients of a degree-2·ndof polynomial of a finite-element spectrum leave the
/// floating-point range (NaN at 100 rotor coordinates, measured) and the test was a tie in every
/// case measured from 20 coordinates on; the verdict is then the eigenvalue verdict.
pub const POLY_MAX_DIM: usize = 24;

/// A model's balanced state prepared for stability analyses at any spin speed (module docs).
///
/// Prepared once, at the model's ω: when the balls cancel the imbalance in every rotor row, the
/// balanced state of an axisymmetric model does not depend on the spin speed (the imbalance and
/// the balls' forces are both ∝ ω²), nor do the model's matrices (ω enters the evaluation
/// explicitly). A balanced state with a residual whirl (a balancer off the imbalance's plane,
/// imbalance at several nodes) does depend on ω (the rotor's receptance): it is solved again at
/// every other speed asked (a map row or onset scan of such a system pays one balanced-state
/// solve per speed). [`Problem::verdict_fast`],
/// [`Problem::abscissa_and_verdict`] and [`Problem::analyze`] take the spin speed.
#[derive(Debug, Clone)]
pub struct Problem {
    scaled: Scaled,
    /// The balanced state (scaled), or why there is none.
    balance: std::result::Result<Prepared, AbbError>,
}

#[derive(Debug, Clone)]
struct Prepared {
    /// The balanced state has a residual whirl (a balancer off the imbalance's plane): it depends
    /// on ω (the receptance of the rotor rows the balls cannot reach), so it is solved again at
    /// every other spin speed ([`Problem::prepared_at`]).
    whirl: bool,
    balance: Balance,
    /// The balanced state q* of the scaled model.
    q: Vec<f64>,
    /// The structured det Q (one race of n ≥ 2 balls on a disk-on-shaft model).
    detq: Option<DetQRow>,
    /// For models with a race of n ≥ 3 balls: the projection T (ndof × nt) on the rotor
    /// coordinates and, per such race, its two ball combinations (per other race its balls).
    reduction: Option<DMatrix<f64>>,
    /// Per race with n ≥ 3 balls: (n − 2, −D/(mR²)): its analytic family roots (scaled).
    families: Vec<(usize, f64)>,
    conservative: bool,
    /// The general path's first-order form, polynomial in ω (state dimension > 12).
    general: Option<General>,
}

impl Problem {
    /// The problem of `model` (scaled with [`Model::scaled`]).
    ///
    /// A model too large for the memory budget ([`MAX_PROBLEM_BYTES`], [`general_path_bytes`])
    /// is not scaled: every evaluation of its problem returns [`AbbError::InvalidOption`] naming
    /// its size.
    pub fn new(model: &Model) -> Problem {
        let d = model.ndof();
        if let Err(err) = check_problem_size(d) {
            return Problem {
                scaled: Scaled {
                    model: model.clone(),
                    scales: crate::model::Scales::SI,
                    coord_units: vec![1.0; d],
                },
                balance: Err(err),
            };
        }
        Problem::from_scaled(model.scaled())
    }

    /// The problem of a model already in scaled units (e.g. [`Model::scaled_preset`], which
    /// does not build the SI model).
    pub fn from_scaled(scaled: Scaled) -> Problem {
        let balance = check_problem_size(scaled.model.ndof())
            .and_then(|()| {
                scaled
                    .model
                    .refuse_friction("the stability of the balanced state")
            })
            .and_then(|()| prepare(&scaled.model));
        Problem { scaled, balance }
    }

    /// The frequency unit ω0 of the scaled problem, rad/s.
    pub fn omega0(&self) -> f64 {
        self.scaled.scales.omega0
    }

    /// The scaled model.
    pub fn scaled(&self) -> &Scaled {
        &self.scaled
    }

    /// The balanced state of the scaled model, or the error that says why there is none.
    ///
    /// # Errors
    /// [`AbbError::NoEquilibrium`] and the other errors of [`Model::balance`].
    pub fn balance(&self) -> Result<&Balance> {
        self.balance
            .as_ref()
            .map(|p| &p.balance)
            .map_err(Clone::clone)
    }

    fn structural(&self, p: &Prepared, w: f64) -> Structural {
        let mut s = Structural {
            total: 0,
            in_matrix: 0,
            degenerate: false,
            conservative: p.conservative,
        };
        for (race, rb) in self.scaled.model.races().iter().zip(&p.balance.races) {
            if rb.n == 0 {
                continue;
            }
            let (total, in_two, degenerate) =
                race_structural_zeros(rb.n, w != 0.0, rb.collinear, race.drag > 0.0);
            s.total += total;
            s.in_matrix += if rb.n >= 3 { in_two } else { total };
            s.degenerate |= degenerate;
        }
        s
    }

    /// Whether the Routh–Hurwitz test has a polynomial: the structured det Q, or the generic
    /// polynomial of a state matrix up to [`POLY_MAX_DIM`].
    fn has_polynomial(&self, p: &Prepared) -> bool {
        p.detq.is_some() || self.state_dim(p) <= POLY_MAX_DIM
    }

    /// The dimension of the state matrix whose eigenvalues are computed.
    fn state_dim(&self, p: &Prepared) -> usize {
        2 * p
            .reduction
            .as_ref()
            .map_or(self.scaled.model.ndof(), DMatrix::ncols)
    }

    fn prepared(&self) -> Result<Option<&Prepared>> {
        match &self.balance {
            Ok(p) => Ok(Some(p)),
            Err(AbbError::NoEquilibrium { .. }) => Ok(None),
            Err(e) => Err(e.clone()),
        }
    }

    /// The prepared balanced state at the scaled spin speed `w`: the one prepared at the
    /// model's ω, except for a balanced state with a residual whirl (ω-dependent), which is
    /// solved again at `w` (`None` where there is none at `w`).
    #[inline(always)]
    fn prepared_at(&self, w: f64) -> Result<Option<PreparedAt<'_>>> {
        match &self.balance {
            Ok(p) if !p.whirl || w == self.scaled.model.omega() => {
                Ok(Some(PreparedAt::Borrowed(p)))
            }
            _ => self.prepared_at_again(w),
        }
    }

    /// [`Problem::prepared_at`] off its fast path: no balanced state, or one with a residual
    /// whirl solved again at `w`.
    #[cold]
    #[inline(never)]
    fn prepared_at_again(&self, w: f64) -> Result<Option<PreparedAt<'_>>> {
        if self.prepared()?.is_none() {
            return Ok(None);
        }
        match prepare(&self.scaled.model.with_omega(w)) {
            Ok(q) => Ok(Some(PreparedAt::Owned(Box::new(q)))),
            Err(AbbError::NoEquilibrium { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The fast verdict at the spin speed `omega` (rad/s): Routh–Hurwitz on the structured
    /// polynomial where the model has it, else on the polynomial of the (reduced) state matrix,
    /// falling back to eigenvalues when the test is a tie; for a model whose balls are all in
    /// one-ball races, eigenvalues first. Allocation-free on the structured path.
    ///
    /// # Errors
    /// [`AbbError::Eigen`] if the fallback's eigenvalue iteration does not converge; errors of
    /// the balanced-state solver other than [`AbbError::NoEquilibrium`].
    pub fn verdict_fast(&self, omega: f64) -> Result<FastVerdict> {
        self.verdict_fast_scaled(omega / self.omega0())
    }

    /// [`Problem::verdict_fast`] at the scaled spin speed `w` = ω/ω0.
    ///
    /// # Errors
    /// As [`Problem::verdict_fast`].
    pub fn verdict_fast_scaled(&self, w: f64) -> Result<FastVerdict> {
        let Some(p) = self.prepared_at(w)? else {
            return Ok(FastVerdict {
                verdict: Verdict::NoEquilibrium,
                abscissa: None,
                fell_back: false,
            });
        };
        let p: &Prepared = &p;
        let s = self.structural(p, w);
        if self.is_periodic(w) {
            let f = self.floquet(p, w, &s, &mut || false)?;
            return Ok(FastVerdict {
                verdict: verdict_from(f.spectrum.abscissa, f.spectrum.radius, &s),
                abscissa: Some(f.spectrum.abscissa * self.omega0()),
                fell_back: true,
            });
        }
        let many = p.balance.races.iter().any(|r| r.n >= 2);
        if let Some(dq) = &p.detq {
            let (c, e) = dq.at(w);
            if let Some(v) = routh_verdict(&c, &e, s.in_matrix, &s) {
                return Ok(FastVerdict {
                    verdict: v,
                    abscissa: None,
                    fell_back: false,
                });
            }
        } else if many && self.has_polynomial(p) {
            let (c, e) = charpoly::generic(&self.state_matrix(p, w)?);
            if let Some(v) = routh_verdict(&c, &e, s.in_matrix, &s) {
                return Ok(FastVerdict {
                    verdict: v,
                    abscissa: None,
                    fell_back: false,
                });
            }
        }
        let sp = self.spectrum(p, w, &s, None)?;
        let eigen_verdict = verdict_from(sp.abscissa, sp.radius, &s);
        // one-ball races only: the generic polynomial's test where the eigenvalues are not
        // decisive, as in `analyze` (it can certify instability in the conservative case)
        let verdict = if !many && !eigen_decisive(&sp, &s) && self.has_polynomial(p) {
            self.routh(p, w, &s)?.unwrap_or(eigen_verdict)
        } else {
            eigen_verdict
        };
        Ok(FastVerdict {
            verdict,
            abscissa: Some(sp.abscissa * self.omega0()),
            fell_back: true,
        })
    }

    /// The verdict and spectral abscissa (rad/s) at the spin speed `omega` (rad/s): bit for bit
    /// [`Problem::analyze`]'s, without the eigenvalue list, the characteristic polynomial or the
    /// equilibrium. Allocation-free for state matrices up to 12 × 12.
    ///
    /// # Errors
    /// As [`Problem::verdict_fast`].
    pub fn abscissa_and_verdict(&self, omega: f64) -> Result<VerdictAbscissa> {
        let w = omega / self.omega0();
        let Some(p) = self.prepared_at(w)? else {
            return Ok(VerdictAbscissa {
                verdict: Verdict::NoEquilibrium,
                abscissa: f64::NAN,
            });
        };
        let p: &Prepared = &p;
        let s = self.structural(p, w);
        if self.is_periodic(w) {
            let f = self.floquet(p, w, &s, &mut || false)?;
            return Ok(VerdictAbscissa {
                verdict: verdict_from(f.spectrum.abscissa, f.spectrum.radius, &s),
                abscissa: f.spectrum.abscissa * self.omega0(),
            });
        }
        let sp = self.spectrum(p, w, &s, None)?;
        let eigen_verdict = verdict_from(sp.abscissa, sp.radius, &s);
        let verdict = if eigen_decisive(&sp, &s) {
            eigen_verdict
        } else {
            self.routh(p, w, &s)?.unwrap_or(eigen_verdict)
        };
        Ok(VerdictAbscissa {
            verdict,
            abscissa: sp.abscissa * self.omega0(),
        })
    }

    /// The full analysis at the spin speed `omega` (rad/s): eigenvalues, abscissa,
    /// characteristic polynomial and Routh–Hurwitz (module docs of [`crate::stability`]).
    ///
    /// # Errors
    /// As [`Problem::verdict_fast`].
    pub fn analyze(&self, omega: f64) -> Result<StabilityReport> {
        let w = omega / self.omega0();
        let Some(p) = self.prepared_at(w)? else {
            return Ok(StabilityReport::no_equilibrium());
        };
        let p: &Prepared = &p;
        let s = self.structural(p, w);
        if self.is_periodic(w) {
            return self.floquet_report(p, w, &s);
        }
        let mut computed = Vec::new();
        let sp = self.spectrum(p, w, &s, Some(&mut computed))?;
        let (abscissa, radius) = (sp.abscissa, sp.radius);
        let ev = all_eigenvalues(p, computed);
        let eigen_verdict = verdict_from(abscissa, radius, &s);
        let (char_poly, routh_hurwitz) = if self.has_polynomial(p) {
            self.char_poly(p, w, &s)?
        } else {
            (Vec::new(), None)
        };
        let verdict = if eigen_decisive(&sp, &s) {
            eigen_verdict
        } else {
            routh_hurwitz.unwrap_or(eigen_verdict)
        };
        let w0 = self.omega0();
        let equilibrium =
            p.q.iter()
                .enumerate()
                .map(|(i, v)| self.scaled.to_si(i, *v))
                .collect();
        Ok(StabilityReport {
            verdict,
            eigen_verdict,
            abscissa: abscissa * w0,
            eigenvalues: ev.into_iter().map(|z| z * w0).collect(),
            routh_hurwitz,
            char_poly,
            equilibrium,
            structural_zeros: s.total,
            multipliers: Vec::new(),
            period: None,
        })
    }

    /// The monic characteristic polynomial of the report (structural-zero coefficients exactly
    /// 0, the family roots' factors included) and the Routh–Hurwitz verdict at `w` (scaled).
    fn char_poly(
        &self,
        p: &Prepared,
        w: f64,
        s: &Structural,
    ) -> Result<(Vec<f64>, Option<Verdict>)> {
        let (c, e) = self.polynomial(p, w)?;
        let routh_hurwitz = routh_verdict(&c, &e, s.in_matrix, s);
        // monic factors: the computed polynomial / lead and, per family root, λ² + (D/mR²) λ
        // (d^(n−2) itself would underflow for large n)
        let lead = c[c.len() - 1];
        let mut char_poly: Vec<f64> = c.iter().map(|v| v / lead).collect();
        for v in char_poly.iter_mut().take(s.in_matrix) {
            *v = 0.0;
        }
        for &(count, root) in &p.families {
            let d = [0.0, -root, 1.0];
            for _ in 0..count {
                char_poly = poly_mul(&char_poly, &d);
            }
        }
        let lead = char_poly.last().copied().unwrap_or(1.0);
        for v in &mut char_poly {
            *v /= lead;
        }
        for v in char_poly.iter_mut().take(s.total) {
            *v = 0.0;
        }
        Ok((char_poly, routh_hurwitz))
    }

    /// The state matrix whose eigenvalues [`Problem::analyze`] computes at the spin speed
    /// `omega` (rad/s), in the scaled units of [`Problem::scaled`] (its eigenvalues × ω0 are the
    /// report's, before the structural zeros are set): `[[0, I], [−M⁻¹K, −M⁻¹C]]` of the
    /// (reduced) pencil at the balanced state, before balancing. For benchmarks and
    /// cross-checks.
    ///
    /// # Errors
    /// As [`Problem::verdict_fast`]; [`AbbError::NoEquilibrium`] where there is no balanced
    /// state.
    pub fn state_matrix_at(&self, omega: f64) -> Result<DMatrix<f64>> {
        if let Err(e) = &self.balance {
            return Err(e.clone());
        }
        let w = omega / self.omega0();
        let Some(p) = self.prepared_at(w)? else {
            return Err(AbbError::option(
                "omega",
                omega,
                "there is no balanced state at this spin speed",
            ));
        };
        let p: &Prepared = &p;
        if let Some(g) = &p.general {
            let mut a = vec![0.0; 4 * g.nt * g.nt];
            let dim = g.fill(&self.scaled.model, &p.q, p.reduction.as_ref(), w, &mut a)?;
            return Ok(DMatrix::from_row_slice(dim, dim, &a));
        }
        self.state_matrix(p, w)
    }

    /// The polynomial the Routh–Hurwitz test examines at `w` (scaled): the structured det Q, or
    /// the generic polynomial of the (reduced) state matrix.
    fn polynomial(&self, p: &Prepared, w: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        Ok(match &p.detq {
            Some(dq) => {
                let (c, e) = dq.at(w);
                (c.to_vec(), e.to_vec())
            }
            None => charpoly::generic(&self.state_matrix(p, w)?),
        })
    }

    fn routh(&self, p: &Prepared, w: f64, s: &Structural) -> Result<Option<Verdict>> {
        if !self.has_polynomial(p) {
            return Ok(None);
        }
        Ok(match &p.detq {
            Some(dq) => {
                let (c, e) = dq.at(w);
                routh_verdict(&c, &e, s.in_matrix, s)
            }
            None => {
                let (c, e) = charpoly::generic(&self.state_matrix(p, w)?);
                routh_verdict(&c, &e, s.in_matrix, s)
            }
        })
    }

    /// The state matrix whose eigenvalues are computed, as a matrix (for the polynomial).
    fn state_matrix(&self, p: &Prepared, w: f64) -> Result<DMatrix<f64>> {
        if let Some(t) = &p.reduction {
            return reduced_state_matrix(&self.scaled.model, &p.q, t, w);
        }
        let d = self.scaled.model.ndof();
        if 2 * d <= EIG_MAX {
            let mut a = [0.0; EIG_MAX * EIG_MAX];
            let dim = state_matrix_small(&self.scaled.model, &p.q, w, &mut a)?;
            return Ok(DMatrix::from_row_slice(dim, dim, &a[..dim * dim]));
        }
        Ok(crate::linearize::linearize_at(&self.scaled.model, &p.q, w)?.a)
    }

    /// The eigenvalues at the balanced state at `w` ([`Spectrum`]).
    fn spectrum(
        &self,
        p: &Prepared,
        w: f64,
        s: &Structural,
        out: Option<&mut Vec<Complex<f64>>>,
    ) -> Result<Spectrum> {
        let model = &self.scaled.model;
        let d = model.ndof();
        let mut stack = [0.0; EIG_MAX * EIG_MAX];
        let mut heap = Vec::new();
        let (a, dim): (&mut [f64], usize) = if let Some(g) = &p.general {
            heap.resize(4 * g.nt * g.nt, 0.0);
            let dim = g.fill(model, &p.q, p.reduction.as_ref(), w, &mut heap)?;
            (&mut heap[..], dim)
        } else if let Some(t) = &p.reduction {
            let r = reduced_state_matrix(model, &p.q, t, w)?;
            let dim = r.nrows();
            let buf: &mut [f64] = if dim <= EIG_MAX {
                &mut stack[..]
            } else {
                heap.resize(dim * dim, 0.0);
                &mut heap[..]
            };
            for i in 0..dim {
                for j in 0..dim {
                    buf[i * dim + j] = r[(i, j)];
                }
            }
            (buf, dim)
        } else if 2 * d <= EIG_MAX {
            let dim = state_matrix_small(model, &p.q, w, &mut stack)?;
            (&mut stack[..], dim)
        } else {
            let r = crate::linearize::linearize_at(model, &p.q, w)?.a;
            let dim = r.nrows();
            heap.resize(dim * dim, 0.0);
            for i in 0..dim {
                for j in 0..dim {
                    heap[i * dim + j] = r[(i, j)];
                }
            }
            (&mut heap[..], dim)
        };
        Spectrum::of(a, dim, s.in_matrix, &p.families, out)
    }
}

/// The prepared balanced state at one speed: the problem's own, or one solved at that speed
/// (boxed: a `Cow<Prepared>` holds a whole `Prepared` and was copied on every fast-map cell,
/// 280 instructions of memcpy per cell, callgrind).
enum PreparedAt<'a> {
    Borrowed(&'a Prepared),
    Owned(Box<Prepared>),
}

impl std::ops::Deref for PreparedAt<'_> {
    type Target = Prepared;
    fn deref(&self) -> &Prepared {
        match self {
            PreparedAt::Borrowed(p) => p,
            PreparedAt::Owned(p) => p,
        }
    }
}

/// The ω-independent preparation of the balanced state of the scaled model.
fn prepare(model: &Model) -> Result<Prepared> {
    let balance = model.balance()?;
    // the rotor part: 0, or the residual whirl where the balls cannot cancel the imbalance in
    // every rotor row (the balanced state of `Model::balance`)
    let whirl = balance.rotor.iter().any(|&v| v != 0.0);
    let aniso = model.rotor().is_anisotropic();
    if aniso && whirl {
        return Err(AbbError::option(
            "supports",
            "anisotropic",
            "the balanced state has a residual whirl (the balls cannot cancel the imbalance in \
             every rotor row); with anisotropic supports it is not an equilibrium but a periodic \
             motion of the supports' period pi/omega, whose stability this analysis does not \
             give: periodic_orbits(p, None, \"omega\", range, start=\"balanced\") follows it with \
             its Floquet multipliers",
        ));
    }
    let mut q = Vec::with_capacity(model.ndof());
    q.extend_from_slice(&balance.rotor);
    q.resize(model.rotor_ndof(), 0.0);
    q.extend_from_slice(&balance.phi);
    let detq = match (model.disk_on_shaft(), balance.races.as_slice()) {
        (Some(disk), [rb]) if rb.n >= 2 && !aniso => Some(DetQRow::new(&disk, rb)),
        _ => None,
    };
    let many = balance.races.iter().any(|r| r.n >= 3);
    let reduction = many.then(|| reduction(model, &q, &balance));
    let nt = reduction.as_ref().map_or(model.ndof(), DMatrix::ncols);
    let general = if 2 * nt > EIG_MAX {
        General::new(model, &q, reduction.as_ref())?
    } else {
        None
    };
    let families = model
        .races()
        .iter()
        .zip(&balance.races)
        .filter(|(_, rb)| rb.n >= 3)
        .map(|(race, rb)| {
            let mr2 = race.ball_mass * race.radius * race.radius;
            (rb.n - 2, -race.drag / mr2)
        })
        .collect();
    Ok(Prepared {
        whirl,
        balance,
        q,
        detq,
        reduction,
        families,
        conservative: model.is_conservative(),
        general,
    })
}

/// The projection of the module docs of [`crate::stability`]: identity on the rotor
/// coordinates; per race of n ≥ 3 balls the orthonormal pair û_s, û_c of its balls (û_c =
/// cos φ/|cos φ|, û_s = Gram–Schmidt of sin φ against û_c, any unit vector ⟂ û_c if that
/// vanishes); per other race its balls. The ball columns of M, C, K at the balanced state are
/// non-zero only in the rotor rows, with entries ∝ sin φ_j, cos φ_j, and each race's ball block
/// is d_k(λ)·I, so the n − 2 motions of a race orthogonal to both decouple exactly (roots 0 and
/// −D/(mR²)). O(n²) work, and no eigen-solve of a matrix with (n − 2)-fold roots.
fn reduction(model: &Model, q: &[f64], balance: &Balance) -> DMatrix<f64> {
    let nr = model.rotor_ndof();
    let d = model.ndof();
    let nt = nr
        + balance
            .races
            .iter()
            .map(|r| if r.n >= 3 { 2 } else { r.n })
            .sum::<usize>();
    let mut t = DMatrix::<f64>::zeros(d, nt);
    for i in 0..nr {
        t[(i, i)] = 1.0;
    }
    let (mut row, mut col) = (nr, nr);
    for rb in &balance.races {
        let n = rb.n;
        if n < 3 {
            for i in 0..n {
                t[(row + i, col + i)] = 1.0;
            }
            row += n;
            col += n;
            continue;
        }
        let phi = &q[row..row + n];
        let sv: Vec<f64> = phi.iter().map(|a| a.sin()).collect();
        let cv: Vec<f64> = phi.iter().map(|a| a.cos()).collect();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let unit = |v: &[f64]| -> Option<Vec<f64>> {
            let l = norm(v);
            (l > 1e-8 * (n as f64).sqrt()).then(|| v.iter().map(|x| x / l).collect())
        };
        let orth = |v: &[f64], u: &[f64]| -> Vec<f64> {
            let dot: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            v.iter().zip(u).map(|(a, b)| a - dot * b).collect()
        };
        let fallback = |u: &[f64]| -> Vec<f64> {
            // the first unit vector e_i with a usable component orthogonal to u
            (0..n)
                .find_map(|i| {
                    let mut e = vec![0.0; n];
                    e[i] = 1.0;
                    unit(&orth(&e, u))
                })
                .unwrap_or_else(|| vec![0.0; n])
        };
        let uc = unit(&cv).unwrap_or_else(|| {
            let mut e = vec![0.0; n];
            e[0] = 1.0;
            e
        });
        let us = unit(&orth(&sv, &uc)).unwrap_or_else(|| fallback(&uc));
        for i in 0..n {
            t[(row + i, col)] = us[i];
            t[(row + i, col + 1)] = uc[i];
        }
        row += n;
        col += 2;
    }
    t
}

/// The state matrix of the pencil reduced by `t` (see [`reduction`]) at the balanced state `q`
/// and spin speed `w` of the scaled model.
fn reduced_state_matrix(
    model: &Model,
    q: &[f64],
    t: &DMatrix<f64>,
    w: f64,
) -> Result<DMatrix<f64>> {
    let d = model.ndof();
    let zero = vec![0.0; d];
    let (mut m, mut f) = (vec![0.0; d * d], vec![0.0; d]);
    let (mut k, mut c) = (vec![0.0; d * d], vec![0.0; d * d]);
    model.mass_force_at(w, q, &zero, &mut m, &mut f);
    model.tangents_at(w, q, &zero, &zero, &mut k, &mut c);
    let nt = t.ncols();
    let tt = t.transpose();
    let mr = &tt * DMatrix::from_row_slice(d, d, &m) * t;
    let kr = &tt * DMatrix::from_row_slice(d, d, &k) * t;
    let cr = &tt * DMatrix::from_row_slice(d, d, &c) * t;
    let lu = mr.lu();
    let (Some(mk), Some(mc)) = (lu.solve(&kr), lu.solve(&cr)) else {
        return Err(AbbError::option(
            "q_eq",
            "(balanced state)",
            "reduced mass matrix is singular to working precision",
        ));
    };
    let mut a = DMatrix::<f64>::zeros(2 * nt, 2 * nt);
    for i in 0..nt {
        a[(i, nt + i)] = 1.0;
        for j in 0..nt {
            a[(nt + i, j)] = -mk[(i, j)];
            a[(nt + i, nt + j)] = -mc[(i, j)];
        }
    }
    Ok(a)
}

/// The state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` at the balanced state `q` and spin speed `w` of
/// a model with 2·ndof ≤ 12, into the row-major buffer `a` (length ≥ dim²), without allocating.
/// Returns the dimension.
fn state_matrix_small(model: &Model, q: &[f64], w: f64, a: &mut [f64]) -> Result<usize> {
    const DMAX: usize = EIG_MAX / 2;
    let d = model.ndof();
    debug_assert!(d <= DMAX);
    let zero = [0.0; DMAX];
    let (mut m, mut f) = ([0.0; DMAX * DMAX], [0.0; DMAX]);
    let (mut k, mut c) = ([0.0; DMAX * DMAX], [0.0; DMAX * DMAX]);
    let (m, k, c) = (&mut m[..d * d], &mut k[..d * d], &mut c[..d * d]);
    model.mass_force_at(w, &q[..d], &zero[..d], m, &mut f[..d]);
    model.tangents_at(w, &q[..d], &zero[..d], &zero[..d], k, c);
    let mut piv = [0; DMAX];
    if !lu_factor(m, d, &mut piv[..d]) {
        return Err(AbbError::option(
            "q_eq",
            "(balanced state)",
            "mass matrix is singular to working precision",
        ));
    }
    // [−M⁻¹K, −M⁻¹C] as one d × 2d right-hand side through the LU factors (pivots, unit lower,
    // upper): whole rows at a time
    let n2 = 2 * d;
    let mut b = [0.0; DMAX * 2 * DMAX];
    let b = &mut b[..d * n2];
    for (i, row) in b.chunks_exact_mut(n2).enumerate() {
        for j in 0..d {
            row[j] = -k[i * d + j];
            row[d + j] = -c[i * d + j];
        }
    }
    for (kk, &p) in piv[..d].iter().enumerate() {
        if p != kk {
            for j in 0..n2 {
                b.swap(kk * n2 + j, p * n2 + j);
            }
        }
    }
    for i in 1..d {
        let (done, rest) = b.split_at_mut(i * n2);
        let bi = &mut rest[..n2];
        for (j, bj) in done.chunks_exact(n2).enumerate() {
            let l = m[i * d + j];
            if l != 0.0 {
                for (t, v) in bi.iter_mut().zip(bj) {
                    *t -= l * v;
                }
            }
        }
    }
    for i in (0..d).rev() {
        let (head, tail) = b.split_at_mut((i + 1) * n2);
        let bi = &mut head[i * n2..];
        for (j, bj) in tail.chunks_exact(n2).enumerate() {
            let u = m[i * d + i + 1 + j];
            if u != 0.0 {
                for (t, v) in bi.iter_mut().zip(bj) {
                    *t -= u * v;
                }
            }
        }
        let inv = 1.0 / m[i * d + i];
        for t in bi.iter_mut() {
            *t *= inv;
        }
    }
    let a = &mut a[..n2 * n2];
    a.fill(0.0);
    for i in 0..d {
        a[i * n2 + d + i] = 1.0;
        a[(d + i) * n2..(d + i + 1) * n2].copy_from_slice(&b[i * n2..(i + 1) * n2]);
    }
    Ok(n2)
}

/// The computed eigenvalues at a balanced state: the abscissa of the remaining spectrum and the
/// spectral radius (scaled), both including the analytic family roots of races with n ≥ 3 balls.
/// The one computation behind [`Problem::analyze`], [`Problem::abscissa_and_verdict`] and the
/// fallback of [`Problem::verdict_fast`], so that their abscissas agree bit for bit.
struct Spectrum {
    abscissa: f64,
    radius: f64,
}

impl Spectrum {
    /// The eigenvalues of the row-major `dim × dim` matrix `a` (consumed), with `zeros` of them —
    /// the ones closest to 0, ties to the lower index — set to exactly 0 and left out of the
    /// abscissa, and the family roots `(count, root)` added to the abscissa and the radius; the
    /// eigenvalues (structural zeros exactly 0, in solver order) appended to `out` if given.
    /// Allocation-free for dim ≤ 12 without `out`.
    fn of(
        a: &mut [f64],
        dim: usize,
        zeros: usize,
        families: &[(usize, f64)],
        out: Option<&mut Vec<Complex<f64>>>,
    ) -> Result<Spectrum> {
        if dim <= EIG_MAX {
            let [mut re, mut im, mut norm] = [[0.0; EIG_MAX]; 3];
            let mut keep = [true; EIG_MAX];
            spectrum_in(
                a, dim, zeros, families, &mut re, &mut im, &mut norm, &mut keep, out,
            )
        } else {
            let (mut re, mut im, mut norm) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
            let mut keep = vec![true; dim];
            spectrum_in(
                a, dim, zeros, families, &mut re, &mut im, &mut norm, &mut keep, out,
            )
        }
    }
}

/// [`Spectrum::of`] with its work arrays (length ≥ dim).
fn spectrum_in(
    a: &mut [f64],
    dim: usize,
    zeros: usize,
    families: &[(usize, f64)],
    re: &mut [f64],
    im: &mut [f64],
    norm: &mut [f64],
    keep: &mut [bool],
    out: Option<&mut Vec<Complex<f64>>>,
) -> Result<Spectrum> {
    if dim >= FAER_MIN_DIM {
        eigen_faer(a, dim, re, im)?;
    } else {
        eigen_checked(a, dim, re, im)?;
    }
    for i in 0..dim {
        norm[i] = re[i].hypot(im[i]);
    }
    for _ in 0..zeros.min(dim) {
        let mut best: Option<usize> = None;
        for i in 0..dim {
            if keep[i] && best.is_none_or(|b| norm[i].total_cmp(&norm[b]).is_lt()) {
                best = Some(i);
            }
        }
        if let Some(i) = best {
            re[i] = 0.0;
            im[i] = 0.0;
            norm[i] = 0.0;
            keep[i] = false;
        }
    }
    let (mut abscissa, mut radius) = (f64::NEG_INFINITY, 0.0f64);
    for i in 0..dim {
        if keep[i] {
            abscissa = abscissa.max(re[i]);
        }
        radius = radius.max(norm[i]);
    }
    for &(_, root) in families {
        if root != 0.0 {
            abscissa = abscissa.max(root);
        }
        radius = radius.max(root.abs());
    }
    if let Some(out) = out {
        out.extend((0..dim).map(|i| Complex::new(re[i], im[i])));
    }
    Ok(Spectrum { abscissa, radius })
}

/// Whether the eigenvalues decide alone: not the conservative case, and the abscissa finite
/// and farther from 0 than [`DECISIVE_REL`] × the spectral radius.
fn eigen_decisive(sp: &Spectrum, s: &Structural) -> bool {
    !s.conservative && sp.abscissa.is_finite() && sp.abscissa.abs() > DECISIVE_REL * sp.radius
}

/// All eigenvalues (scaled): the computed ones `ev`, the family roots appended, sorted by
/// decreasing real part then decreasing imaginary part.
fn all_eigenvalues(p: &Prepared, mut ev: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    for &(count, root) in &p.families {
        for _ in 0..count {
            ev.push(Complex::new(0.0, 0.0));
            ev.push(Complex::new(root, 0.0));
        }
    }
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    ev
}

/// Polynomial product (ascending).
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigen;
    use crate::params::{Param, Params};
    use crate::stability::{abscissa_and_verdict, analyze, verdict_fast};

    #[test]
    fn sweeps_on_the_baseline_are_few() {
        let p = Params::paper().with(Param::OmegaRatio, 3.0).expect("valid");
        let m = Model::new(&p.nondimensional());
        let q = m.balanced_state().expect("exists");
        let a = crate::linearize::linearize(&m, &q).expect("ok").a;
        let flat: Vec<f64> = (0..12)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)])
            .collect();
        let s = eigen::sweeps(&flat, 12).expect("converges");
        assert!(s <= 36, "{s} sweeps (3 per eigenvalue pair is typical)");
    }

    /// Cross-method: the lean path of the full map equals `analyze` bit for bit, for one to six
    /// balls, at ω = 0, at the edge of existence, with D = 0 and without dissipation (the
    /// structural and conservative branches), and where verdict_fast falls back its abscissa
    /// is the same number; a problem prepared at one ω and evaluated at another gives the
    /// results of the problem prepared there, bit for bit.
    #[test]
    fn abscissa_and_verdict_is_analyze_bit_for_bit() {
        let mut cases = 0;
        for n in 1..=6 {
            for (w, m, d, ct) in [
                (3.0, 0.01, 0.01, 0.01),
                (0.5, 0.01, 0.01, 0.01),
                (0.0, 0.01, 0.01, 0.01),
                (1.3, 0.02, 0.0, 0.01),
                (2.0, 0.01, 0.0, 0.0),
                (4.0, 0.01 / n as f64, 0.01, 0.01),
                (1.0, 0.001, 0.01, 0.01),
            ] {
                let p = Params::paper()
                    .with(Param::NBalls, n as f64)
                    .and_then(|p| p.with(Param::OmegaRatio, w))
                    .and_then(|p| p.with(Param::MassRatio, m))
                    .and_then(|p| p.with(Param::DragRatio, d))
                    .and_then(|p| p.with(Param::ZetaT, ct))
                    .and_then(|p| p.with(Param::ZetaR, ct))
                    .expect("valid");
                let model = Model::new(&p);
                let full = analyze(&model).expect("analyze");
                let lean = abscissa_and_verdict(&model).expect("lean");
                assert_eq!(lean.verdict, full.verdict, "n={n} w={w} m={m} d={d}");
                assert_eq!(
                    lean.abscissa.to_bits(),
                    full.abscissa.to_bits(),
                    "n={n} w={w}"
                );
                let fast = verdict_fast(&model).expect("fast");
                assert_eq!(fast.verdict, full.verdict, "n={n} w={w} m={m} d={d}");
                if let Some(a) = fast.abscissa {
                    assert_eq!(a.to_bits(), full.abscissa.to_bits(), "n={n} w={w}");
                }
                // prepared at another speed of the same row
                let other =
                    Problem::new(&Model::new(&p.with(Param::OmegaRatio, 0.7).expect("valid")));
                let again = other.abscissa_and_verdict(p.omega()).expect("lean");
                assert_eq!(again.verdict, lean.verdict);
                assert_eq!(again.abscissa.to_bits(), lean.abscissa.to_bits());
                let rep = other.analyze(p.omega()).expect("analyze");
                // every field, NaN and the sign of zero included (Debug prints them all)
                assert_eq!(format!("{rep:?}"), format!("{full:?}"), "n={n} w={w}");
                cases += usize::from(full.verdict != Verdict::NoEquilibrium);
            }
        }
        assert!(cases >= 30, "{cases} cases with an equilibrium");
    }
}
