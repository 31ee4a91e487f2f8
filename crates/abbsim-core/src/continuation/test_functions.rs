//! Spectra, test functions and the location of special points between two branch points.

use nalgebra::{Complex, DVector};

use super::error::ContinuationError;
use super::extended::Extended;
use super::hopf;
use super::spectrum::{spectrum, unstable_counts};
use super::system::System;
use super::{Options, SpecialKind, SpecialPoint, validate_point};

/// One accepted point with everything the test functions need.
#[derive(Debug, Clone)]
pub(crate) struct Node {
    /// (y, μ, λ).
    pub z: DVector<f64>,
    /// Unit tangent, oriented along the direction of travel.
    pub t: DVector<f64>,
    /// det [DG; t_prevᵀ] (sign-consistent along the branch).
    pub det: f64,
    /// Eigenvalues of F_y, by decreasing real part.
    pub eig: Vec<Complex<f64>>,
    /// Unstable eigenvalues after deflation: real and complex ones.
    pub unstable_real: usize,
    pub unstable_complex: usize,
    /// `false` at a start that is itself singular (a branch point): no test across the first
    /// interval.
    pub tests_valid: bool,
}

impl Node {
    pub fn unstable(&self) -> usize {
        self.unstable_real + self.unstable_complex
    }
}

/// Builds a node at the corrected point z, orienting the tangent by `border`.
pub(crate) fn node<S: System + ?Sized>(
    ext: &Extended<S>,
    z: DVector<f64>,
    border: &DVector<f64>,
) -> Result<Node, ContinuationError> {
    let (t, det) = ext.tangent(&z, border)?;
    let (eig, deflated) = spectrum(ext, &z)?;
    let (unstable_real, unstable_complex) = unstable_counts(&deflated);
    Ok(Node {
        z,
        t,
        det,
        eig,
        unstable_real,
        unstable_complex,
        tests_valid: true,
    })
}

/// Largest number of halvings of one step when more than one eigenvalue event happens in it.
const MAX_SPLITS: usize = 12;

/// The special points between consecutive nodes `a` → `b`, located.
///
/// When the counts of unstable eigenvalues say that more than one event happened in the step
/// (the complex count changes by 4 or more, i.e. two pairs crossed, or it changes together with
/// the real count), the step is halved (the midpoint corrected onto the branch) and each half is
/// tested, recursively up to [`MAX_SPLITS`] times, so that each crossing is located on its own.
/// Two pairs crossing in opposite directions within one step leave the counts unchanged and
/// are not seen (a smaller `max_step` is the remedy).
pub(crate) fn detect<S: System + ?Sized>(
    ext: &Extended<S>,
    a: &Node,
    b: &Node,
    after: usize,
    opts: &Options,
) -> Result<Vec<SpecialPoint>, ContinuationError> {
    detect_split(ext, a, b, after, opts, 0)
}

fn detect_split<S: System + ?Sized>(
    ext: &Extended<S>,
    a: &Node,
    b: &Node,
    after: usize,
    opts: &Options,
    depth: usize,
) -> Result<Vec<SpecialPoint>, ContinuationError> {
    let mut found = Vec::new();
    if !a.tests_valid || !b.tests_valid {
        return Ok(found);
    }
    let dc = a.unstable_complex.abs_diff(b.unstable_complex);
    let several = dc >= 4 || (dc >= 2 && a.unstable_real != b.unstable_real);
    if opts.detect_hopf && several && depth < MAX_SPLITS {
        let seg = Segment::new(ext, a, b, opts);
        if let Some(z) = seg.at(0.5 * seg.sb)
            && let Ok(mid) = node(ext, z, &a.t)
        {
            let mut left = detect_split(ext, a, &mid, after, opts, depth + 1)?;
            left.extend(detect_split(ext, &mid, b, after, opts, depth + 1)?);
            return Ok(left);
        }
    }
    let li = ext.size() - 1;
    let seg = Segment::new(ext, a, b, opts);
    if opts.detect_folds && a.t[li] * b.t[li] < 0.0 {
        found.push(seg.locate(SpecialKind::Fold, after)?);
    }
    if opts.detect_branch_points && a.det * b.det < 0.0 {
        found.push(seg.locate(SpecialKind::BranchPoint, after)?);
    }
    if opts.detect_hopf
        && a.unstable_real == b.unstable_real
        && a.unstable_complex.abs_diff(b.unstable_complex) == 2
    {
        found.push(seg.locate(SpecialKind::Hopf, after)?);
    }
    found.sort_by(|p, q| {
        let (sp, sq) = (
            seg.arclength_of(&p.y, p.lambda),
            seg.arclength_of(&q.y, q.lambda),
        );
        sp.total_cmp(&sq)
    });
    Ok(found)
}

/// The piece of branch between two nodes, parametrised by the arclength s along `a.t`:
/// z(s) is the branch point on the hyperplane a.tᵀ(z − a.z) = s.
struct Segment<'e, 'a, S: System + ?Sized> {
    ext: &'e Extended<'a, S>,
    a: &'e Node,
    b: &'e Node,
    sb: f64,
    opts: &'e Options,
}

impl<'e, 'a, S: System + ?Sized> Segment<'e, 'a, S> {
    fn new(ext: &'e Extended<'a, S>, a: &'e Node, b: &'e Node, opts: &'e Options) -> Self {
        let sb = a.t.dot(&(&b.z - &a.z));
        Self {
            ext,
            a,
            b,
            sb,
            opts,
        }
    }

    fn arclength_of(&self, y: &DVector<f64>, lambda: f64) -> f64 {
        self.a.t.dot(&(self.ext.pack(y, lambda) - &self.a.z))
    }

    /// The corrected branch point at arclength s.
    fn at(&self, s: f64) -> Option<DVector<f64>> {
        if s == 0.0 {
            return Some(self.a.z.clone());
        }
        if s == self.sb {
            return Some(self.b.z.clone());
        }
        let guess = &self.a.z + (&self.b.z - &self.a.z) * (s / self.sb);
        let off = s - self.a.t.dot(&(&guess - &self.a.z));
        let pred = guess + &self.a.t * off;
        self.ext
            .correct(
                &pred,
                &self.a.t,
                self.opts.tol * 0.1,
                self.opts.max_newton.saturating_mul(2),
            )
            .map(|(z, _)| z)
    }

    /// The test function of `kind` at a corrected point (tangent oriented by a.t).
    fn psi(&self, kind: SpecialKind, z: &DVector<f64>, track: Complex<f64>) -> Option<f64> {
        match kind {
            SpecialKind::Fold => {
                let (t, _) = self.ext.tangent(z, &self.a.t).ok()?;
                Some(t[self.ext.size() - 1])
            }
            SpecialKind::BranchPoint => {
                let m = self.ext.augmented(z, &self.a.t).ok()?;
                Some(m.lu().determinant())
            }
            SpecialKind::Hopf => {
                let (_, deflated) = spectrum(self.ext, z).ok()?;
                nearest_complex(&deflated, track).map(|e| e.re)
            }
        }
    }

    /// Locates the zero of the test function of `kind` on (0, sb) by the Illinois method.
    fn locate(&self, kind: SpecialKind, after: usize) -> Result<SpecialPoint, ContinuationError> {
        // the crossing pair: the complex eigenvalues of a and b, Im > 0, of opposite real
        // signs, closest to each other
        let mut pa = Complex::new(0.0, 0.0);
        let mut pb = Complex::new(0.0, 0.0);
        if kind == SpecialKind::Hopf {
            let (_, da) = spectrum(self.ext, &self.a.z)?;
            let (_, db) = spectrum(self.ext, &self.b.z)?;
            let mut best = f64::INFINITY;
            for ea in da.iter().filter(|e| e.im > 0.0) {
                for eb in db.iter().filter(|e| e.im > 0.0) {
                    if ea.re * eb.re <= 0.0 && (ea - eb).norm() < best {
                        best = (ea - eb).norm();
                        pa = *ea;
                        pb = *eb;
                    }
                }
            }
        }
        let track = |s: f64| pa + (pb - pa) * (s / self.sb);
        let lam = self.ext.lambda(&self.a.z);
        // |dλ/ds| ≤ 1, so this bounds the error in λ by 1e-12 (1 + |λ|)
        let tol_s = 1e-12 * (1.0 + lam.abs());
        let (mut s0, mut s1) = (0.0, self.sb);
        let f0 = self.psi(kind, &self.a.z, track(0.0));
        let f1 = self.psi(kind, &self.b.z, track(self.sb));
        let mut z_best = self.b.z.clone();
        let mut located = false;
        if let (Some(mut g0), Some(mut g1)) = (f0, f1)
            && g0 * g1 <= 0.0
        {
            for _ in 0..self.opts.max_location_iterations {
                if (s1 - s0).abs() <= tol_s {
                    located = true;
                    break;
                }
                let mut s = s1 - g1 * (s1 - s0) / (g1 - g0);
                if !(s.is_finite() && (s - s0) * (s - s1) < 0.0) {
                    s = 0.5 * (s0 + s1);
                }
                // a trial point exactly on a branch point makes the corrector singular:
                // move it by a hair
                let Some(z) = self.at(s).or_else(|| self.at(s + 1e-7 * (s1 - s0))) else {
                    break;
                };
                let Some(g) = self.psi(kind, &z, track(s)) else {
                    break;
                };
                z_best = z;
                if g == 0.0 {
                    located = true;
                    break;
                }
                if g * g1 < 0.0 {
                    s0 = s1;
                    g0 = g1;
                } else {
                    // Illinois: halve the value at the retained end
                    g0 *= 0.5;
                }
                s1 = s;
                g1 = g;
            }
            if !located && (s1 - s0).abs() <= tol_s {
                located = true;
            }
        }
        let mut z = z_best;
        // the tangent there: at a branch point the null space is two-dimensional, so take the
        // mean of the tangents on either side; elsewhere the bordered solve (or that mean if it
        // is singular)
        let mean = {
            let m = &self.a.t + &self.b.t;
            let nm = m.norm();
            if nm > 0.0 { m / nm } else { self.a.t.clone() }
        };
        let mut t = match kind {
            SpecialKind::BranchPoint => mean.clone(),
            _ => self
                .ext
                .tangent(&z, &self.a.t)
                .map(|x| x.0)
                .unwrap_or(mean.clone()),
        };
        let (mut frequency, mut lyapunov) = (None, None);
        if kind == SpecialKind::Hopf {
            let y = self.ext.y(&z);
            let lambda = self.ext.lambda(&z);
            match hopf::polish(self.ext, &y, lambda, self.opts) {
                Ok(h) if (h.lambda - lambda).abs() <= 1e-6 * (1.0 + lambda.abs()) => {
                    z = self.ext.pack(&h.y, h.lambda);
                    t = self.ext.tangent(&z, &self.a.t).map(|x| x.0).unwrap_or(mean);
                    frequency = Some(h.frequency);
                    lyapunov = h.lyapunov;
                    located = true;
                }
                _ => {
                    let (_, d) = spectrum(self.ext, &z)?;
                    frequency = nearest_complex(&d, track(self.sb * 0.5)).map(|e| e.im);
                }
            }
        }
        let n = self.ext.n;
        let mut tangent = DVector::zeros(n + 1);
        tangent.rows_mut(0, n).copy_from(&t.rows(0, n));
        tangent[n] = t[self.ext.size() - 1];
        let norm = tangent.norm();
        if norm > 0.0 {
            tangent /= norm;
        }
        Ok(SpecialPoint {
            kind,
            lambda: self.ext.lambda(&z),
            y: self.ext.y(&z),
            tangent,
            frequency,
            lyapunov,
            after,
            located,
        })
    }
}

/// The eigenvalue with Im > 0 nearest to `target`.
pub(crate) fn nearest_complex(eig: &[Complex<f64>], target: Complex<f64>) -> Option<Complex<f64>> {
    eig.iter()
        .filter(|e| e.im > 0.0)
        .min_by(|a, b| (*a - target).norm().total_cmp(&(*b - target).norm()))
        .copied()
}

/// Locates the special point of `kind` between two solutions (y_a, λ_a) and (y_b, λ_b) of the
/// same branch (e.g. two consecutive [`super::Point`]s whose stability differs), by the same
/// regula falsi on the arclength as the branch uses (and, for a Hopf point, Newton on the Hopf
/// system with the Lyapunov coefficient). Both points are first corrected at their λ.
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for bad input, [`ContinuationError::StartNotSolution`] if
/// a point is not near a solution, [`ContinuationError::NotBracketed`] if the test function of
/// `kind` has the same sign at both points (for a Hopf point: no complex pair whose real part
/// changes sign), [`ContinuationError::Singular`] if a point is itself singular.
pub fn locate_between<S: System + ?Sized>(
    sys: &S,
    kind: SpecialKind,
    a: (&DVector<f64>, f64),
    b: (&DVector<f64>, f64),
    opts: &Options,
) -> Result<SpecialPoint, ContinuationError> {
    validate_point(sys, a.0, a.1, opts)?;
    validate_point(sys, b.0, b.1, opts)?;
    let mut ext = Extended::new(sys, a.0, a.1, opts.structural_zeros)?;
    let fail = |lambda: f64| {
        move |(residual, iterations): (f64, usize)| ContinuationError::StartNotSolution {
            lambda,
            residual,
            iterations,
        }
    };
    let cap = opts.max_newton.max(8).saturating_mul(4);
    let za = ext
        .correct_fixed(&ext.pack(a.0, a.1), opts.tol, cap)
        .map_err(fail(a.1))?
        .0;
    if ext.k > 0 {
        ext.rebase(&ext.y(&za), a.1, true)?;
    }
    let za = ext.correct_fixed(&za, opts.tol, cap).map_err(fail(a.1))?.0;
    let zb = ext
        .correct_fixed(&ext.pack(b.0, b.1), opts.tol, cap)
        .map_err(fail(b.1))?
        .0;
    let chord = &zb - &za;
    let len = chord.norm();
    if len.is_nan() || len <= 0.0 {
        return Err(ContinuationError::option(
            "b",
            b.1,
            "must differ from the first point",
        ));
    }
    let na = node(&ext, za, &(&chord / len))?;
    let nb = node(&ext, zb, &na.t)?;
    let seg = Segment::new(&ext, &na, &nb, opts);
    let not_bracketed = ContinuationError::NotBracketed {
        kind: kind.name(),
        lambda_a: a.1,
        lambda_b: b.1,
    };
    let li = ext.size() - 1;
    let bracketed = match kind {
        SpecialKind::Fold => na.t[li] * nb.t[li] < 0.0,
        SpecialKind::BranchPoint => {
            let da = ext.augmented(&na.z, &na.t)?.lu().determinant();
            let db = ext.augmented(&nb.z, &na.t)?.lu().determinant();
            da * db < 0.0
        }
        SpecialKind::Hopf => {
            let (_, da) = spectrum(&ext, &na.z)?;
            let (_, db) = spectrum(&ext, &nb.z)?;
            da.iter().filter(|e| e.im > 0.0).any(|ea| {
                db.iter()
                    .filter(|e| e.im > 0.0)
                    .any(|eb| ea.re * eb.re <= 0.0)
            })
        }
    };
    if !bracketed {
        return Err(not_bracketed);
    }
    seg.locate(kind, 0)
}

#[cfg(test)]
mod split_tests {
    use nalgebra::DMatrix;

    use super::super::{Options, SpecialKind, System, continue_one_way};
    use super::*;

    /// Two uncoupled Hopf normal forms whose pairs cross at λ = 1 and λ = 1.001 (frequencies 1
    /// and 2, cubic coefficient −1 each): x' = (λ − c)x − ωy − x(x² + y²), y' = ωx + (λ − c)y −
    /// y(x² + y²).
    struct TwoPairs;

    const C: [f64; 2] = [1.0, 1.001];
    const W: [f64; 2] = [1.0, 2.0];

    impl System for TwoPairs {
        fn dim(&self) -> usize {
            4
        }
        fn residual(&self, y: &DVector<f64>, l: f64, out: &mut DVector<f64>) {
            for k in 0..2 {
                let (x, v) = (y[2 * k], y[2 * k + 1]);
                let r2 = x * x + v * v;
                out[2 * k] = (l - C[k]) * x - W[k] * v - x * r2;
                out[2 * k + 1] = W[k] * x + (l - C[k]) * v - v * r2;
            }
        }
        fn jacobian(&self, y: &DVector<f64>, l: f64, out: &mut DMatrix<f64>) {
            out.fill(0.0);
            for k in 0..2 {
                let (i, j) = (2 * k, 2 * k + 1);
                let (x, v) = (y[i], y[j]);
                out[(i, i)] = l - C[k] - 3.0 * x * x - v * v;
                out[(i, j)] = -W[k] - 2.0 * x * v;
                out[(j, i)] = W[k] - 2.0 * x * v;
                out[(j, j)] = l - C[k] - x * x - 3.0 * v * v;
            }
        }
        fn parameter_derivative(&self, y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
            out.copy_from(y);
        }
    }

    /// Both pairs cross within one step of 0.1: both Hopf points are located (to 1e-10), with
    /// their frequencies and ℓ1 = 2σ/ω = −2/ω (module docs of the engine).
    #[test]
    fn analytic_two_pairs_crossing_in_one_step() {
        let o = Options {
            step: 0.1,
            min_step: 0.1,
            max_step: 0.1,
            ..Options::default()
        };
        let br = continue_one_way(
            &TwoPairs,
            &DVector::zeros(4),
            0.95,
            (0.0, 1.5),
            1.0,
            &o,
            &mut || false,
        )
        .unwrap();
        let hopf: Vec<_> = br
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::Hopf)
            .collect();
        assert_eq!(hopf.len(), 2, "{:?}", br.special_points);
        for (h, (c, w)) in hopf.iter().zip(C.iter().zip(W)) {
            assert!(h.located && (h.lambda - c).abs() <= 1e-10, "{}", h.lambda);
            assert!((h.frequency.unwrap() - w).abs() <= 1e-9);
            assert!(
                (h.lyapunov.unwrap() + 2.0 / w).abs() <= 1e-6,
                "{:?}",
                h.lyapunov
            );
        }
    }
}
