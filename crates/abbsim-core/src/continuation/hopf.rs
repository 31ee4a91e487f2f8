//! Hopf points: Newton on the Hopf defining system and the first Lyapunov coefficient.
//!
//! The defining system (real form of F_y q = iω q with q = a + ib), unknowns
//! X = (y, μ, λ, a, b, ω) ∈ R^(3n+k+2):
//!
//! ```text
//! F(y, λ) + W μ = 0,   Vᵀ(y − y_ref) = 0,        (the bordered equilibrium, see extended.rs)
//! F_y a + ω b = 0,     F_y b − ω a = 0,          (the critical eigenvector)
//! cᵀa = 1,             cᵀb = 0,                  (its scale and phase; c = a₀/|a₀|²)
//! ```
//!
//! Its Jacobian uses D_y(F_y a) ([`System::jacobian_derivative`]) and (∂F_y/∂λ) a
//! ([`System::parameter_jacobian_derivative`]); with the finite-difference defaults Newton
//! converges linearly with a contraction of about 1e-10, so in the same few iterations.

use nalgebra::{Complex, DMatrix, DVector};

use super::error::ContinuationError;
use super::extended::{Extended, all_finite_v, solve};
use super::spectrum::spectrum;
use super::system::{System, fd_second_derivative_step, fd_third_derivative_step};
use super::{Options, validate_point};

type C64 = Complex<f64>;

/// A located Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct Hopf {
    /// The parameter λ.
    pub lambda: f64,
    /// The equilibrium y.
    pub y: DVector<f64>,
    /// ω > 0: the critical pair is ±iω (rad per unit of the system's time).
    pub frequency: f64,
    /// The first Lyapunov coefficient ℓ1 (module docs for the normalisation), `None` if it
    /// could not be computed (a singular resolvent).
    pub lyapunov: Option<f64>,
    /// The critical eigenvector q (F_y q = iω q), normalised ⟨q, q⟩ = 1.
    pub eigenvector: DVector<C64>,
    /// Newton iterations on the Hopf system.
    pub iterations: usize,
}

/// Locates a Hopf point by Newton on the Hopf defining system, starting from (y, λ) and the
/// complex eigenvalue pair of F_y nearest the imaginary axis.
///
/// Uses `opts.structural_zeros`, `opts.tol` and `opts.max_location_iterations`.
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for a wrong length or non-finite input;
/// [`ContinuationError::NoComplexPair`] if F_y has no complex pair at the start (not near a Hopf
/// point); [`ContinuationError::LocationFailed`] if Newton does not converge;
/// [`ContinuationError::NotHopf`] if it converges to a zero frequency.
pub fn locate_hopf<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    opts: &Options,
) -> Result<Hopf, ContinuationError> {
    validate_point(sys, y, lambda, opts)?;
    let ext = Extended::new(sys, y, lambda, opts.structural_zeros)?;
    polish(&ext, y, lambda, opts)
}

/// Complex matrix from a real one plus `shift` on the diagonal.
fn shifted(a: &DMatrix<f64>, shift: C64) -> DMatrix<C64> {
    let n = a.nrows();
    DMatrix::from_fn(n, n, |i, j| {
        C64::new(a[(i, j)], 0.0) + if i == j { shift } else { C64::new(0.0, 0.0) }
    })
}

/// Null vector of (A − μI) by two steps of inverse iteration (shift moved by a relative 1e-13
/// so that the factorisation never meets an exact zero pivot).
fn null_vector(a: &DMatrix<f64>, mu: C64, start: &DVector<C64>) -> Option<DVector<C64>> {
    let scale = 1.0 + a.amax();
    let m = shifted(a, -(mu + C64::new(1e-13 * scale, 1e-13 * scale)));
    let lu = m.lu();
    let mut x = start.clone();
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let nx = x.norm();
        if !(nx.is_finite() && nx > 0.0) {
            return None;
        }
        x /= C64::new(nx, 0.0);
    }
    Some(x)
}

fn re_im(q: &DVector<C64>) -> (DVector<f64>, DVector<f64>) {
    (q.map(|c| c.re), q.map(|c| c.im))
}

/// ⟨p, x⟩ = Σ p̄_i x_i.
fn inner(p: &DVector<C64>, x: &DVector<C64>) -> C64 {
    p.iter().zip(x.iter()).map(|(a, b)| a.conj() * b).sum()
}

fn complexify(re: &DVector<f64>, im: &DVector<f64>) -> DVector<C64> {
    DVector::from_fn(re.len(), |i, _| C64::new(re[i], im[i]))
}

/// Newton on the Hopf system from (y, λ) (used by [`locate_hopf`] and by the branch location).
pub(crate) fn polish<S: System + ?Sized>(
    ext: &Extended<S>,
    y0: &DVector<f64>,
    lambda0: f64,
    opts: &Options,
) -> Result<Hopf, ContinuationError> {
    let (n, k) = (ext.n, ext.k);
    let z0 = ext.pack(y0, lambda0);
    let (_, deflated) = spectrum(ext, &z0)?;
    let mu = deflated
        .iter()
        .filter(|e| e.im > 0.0)
        .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
        .copied()
        .ok_or(ContinuationError::NoComplexPair { lambda: lambda0 })?;
    let a0 = ext.fy(y0, lambda0)?;
    let start = DVector::from_fn(n, |i, _| C64::new(1.0 + 0.1 * i as f64, 0.3));
    let q0 = null_vector(&a0, mu, &start).ok_or(ContinuationError::Singular {
        what: "eigenvector of the critical pair",
        lambda: lambda0,
    })?;
    // rotate q so that Re q ⟂ Im q with |Re q| ≥ |Im q|, then c = Re q / |Re q|²
    let (a, b) = re_im(&q0);
    let theta = 0.5 * (-2.0 * a.dot(&b)).atan2(a.dot(&a) - b.dot(&b));
    let (ct, st) = (theta.cos(), theta.sin());
    let a_r = &a * ct - &b * st;
    let b_r = &a * st + &b * ct;
    let c = &a_r / a_r.dot(&a_r);

    let (ia, ib, il, iw) = (n + k + 1, 2 * n + k + 1, n + k, 3 * n + k + 1);
    let m = 3 * n + k + 2;
    let mut x = DVector::zeros(m);
    x.rows_mut(0, n).copy_from(y0);
    x[il] = lambda0;
    x.rows_mut(ia, n).copy_from(&a_r);
    x.rows_mut(ib, n).copy_from(&b_r);
    x[iw] = mu.im;

    let mut last = f64::INFINITY;
    let mut converged = None;
    for it in 1..=opts.max_location_iterations {
        let y = x.rows(0, n).into_owned();
        let lambda = x[il];
        let av = x.rows(ia, n).into_owned();
        let bv = x.rows(ib, n).into_owned();
        let omega = x[iw];
        let z = {
            let mut z = ext.pack(&y, lambda);
            z.rows_mut(n, k).copy_from(&x.rows(n, k));
            z
        };
        let g = ext.residual(&z)?;
        let dg = ext.jacobian(&z)?;
        let j = dg.view((0, 0), (n, n)).into_owned();
        let mut r = DVector::zeros(m);
        r.rows_mut(0, n + k).copy_from(&g);
        r.rows_mut(n + k, n).copy_from(&(&j * &av + &bv * omega));
        r.rows_mut(2 * n + k, n)
            .copy_from(&(&j * &bv - &av * omega));
        r[3 * n + k] = c.dot(&av) - 1.0;
        r[3 * n + k + 1] = c.dot(&bv);

        let mut jac = DMatrix::zeros(m, m);
        jac.view_mut((0, 0), (n + k, n + k + 1)).copy_from(&dg);
        let mut dja = DMatrix::zeros(n, n);
        let mut djb = DMatrix::zeros(n, n);
        ext.sys.jacobian_derivative(&y, lambda, &av, &mut dja);
        ext.sys.jacobian_derivative(&y, lambda, &bv, &mut djb);
        let mut jla = DVector::zeros(n);
        let mut jlb = DVector::zeros(n);
        ext.sys
            .parameter_jacobian_derivative(&y, lambda, &av, &mut jla);
        ext.sys
            .parameter_jacobian_derivative(&y, lambda, &bv, &mut jlb);
        if !(super::extended::all_finite_m(&dja)
            && super::extended::all_finite_m(&djb)
            && all_finite_v(&jla)
            && all_finite_v(&jlb))
        {
            return Err(ContinuationError::NonFinite {
                what: "second derivative",
                lambda,
            });
        }
        let id = DMatrix::<f64>::identity(n, n);
        let (r1, r2) = (n + k, 2 * n + k);
        jac.view_mut((r1, 0), (n, n)).copy_from(&dja);
        jac.view_mut((r1, il), (n, 1)).copy_from(&jla);
        jac.view_mut((r1, ia), (n, n)).copy_from(&j);
        jac.view_mut((r1, ib), (n, n)).copy_from(&(&id * omega));
        jac.view_mut((r1, iw), (n, 1)).copy_from(&bv);
        jac.view_mut((r2, 0), (n, n)).copy_from(&djb);
        jac.view_mut((r2, il), (n, 1)).copy_from(&jlb);
        jac.view_mut((r2, ia), (n, n)).copy_from(&(&id * -omega));
        jac.view_mut((r2, ib), (n, n)).copy_from(&j);
        jac.view_mut((r2, iw), (n, 1)).copy_from(&(-&av));
        jac.view_mut((3 * n + k, ia), (1, n))
            .copy_from(&c.transpose());
        jac.view_mut((3 * n + k + 1, ib), (1, n))
            .copy_from(&c.transpose());
        let Some(dx) = solve(jac, &(-r)) else {
            return Err(ContinuationError::LocationFailed {
                what: "hopf",
                lambda: lambda0,
                iterations: it,
                correction: last,
            });
        };
        x += &dx;
        last = dx.amax();
        if last <= opts.tol * (1.0 + x.amax()) {
            converged = Some(it);
            break;
        }
    }
    let Some(iterations) = converged else {
        return Err(ContinuationError::LocationFailed {
            what: "hopf",
            lambda: lambda0,
            iterations: opts.max_location_iterations,
            correction: last,
        });
    };
    let y = x.rows(0, n).into_owned();
    let lambda = x[il];
    let mut omega = x[iw];
    let av = x.rows(ia, n).into_owned();
    let mut bv = x.rows(ib, n).into_owned();
    let j = ext.fy(&y, lambda)?;
    if omega.abs() <= 1e-8 * (1.0 + j.amax()) {
        return Err(ContinuationError::NotHopf {
            lambda,
            frequency: omega.abs(),
        });
    }
    if omega < 0.0 {
        omega = -omega;
        bv = -bv;
    }
    let mut q = complexify(&av, &bv);
    let nq = q.norm();
    q /= C64::new(nq, 0.0);
    let lyapunov = lyapunov_from(ext, &y, lambda, omega, &q).ok();
    Ok(Hopf {
        lambda,
        y,
        frequency: omega,
        lyapunov,
        eigenvector: q,
        iterations,
    })
}

/// Locates, on a family of equilibria (`opts.structural_zeros` = k > 0 zero eigenvalues of F_y
/// at every member, ERRATA 9), the Hopf point at which periodic orbits are born: the member
/// whose critical eigenvector q gives no drift along the family at second order.
///
/// Along a small cycle y ≈ y* + 2 Re(z q e^{iωt}) the quadratic terms of F average to
/// |z|² B(q, q̄) (B = D²F); its component outside the range of F_y — along the family, where
/// F_y cannot balance it — moves the state along the family by O(|z|²) per period, so a cycle
/// closes near a member only if B(q, q̄) ∈ range F_y there. A Hopf point of a family found by
/// the branch (its member fixed by the phase conditions of the bordering, `extended.rs`) does not
/// satisfy this in general (the three-ball paper rotor: the component along the family is 84 %
/// of |B(q, q̄)|). This solves the Hopf system with the k phase conditions Vᵀ(y − y_ref) = 0
/// replaced by the k drift conditions ν = 0,
///
/// ```text
/// [F_y W; Vᵀ 0] (h, ν) = (B(a, a) + B(b, b), 0)      (B(q, q̄) = B(a, a) + B(b, b), q = a + ib),
/// ```
///
/// (W, V the bordering at the start; ν = 0 exactly when B(q, q̄) ∈ range F_y), the other
/// equations those of [`locate_hopf`]. Newton uses a forward-difference Jacobian of this residual
/// (step 1e-6 (1 + |X_i|)); B comes from [`System::second_derivative`] (≈ 1e-10 relative with
/// the finite-difference default), so Newton converges linearly with a contraction of about
/// 1e-4 and the tolerance is 1e-9 (1 + ‖X‖∞). The returned Hopf point's ℓ1 is that of the
/// member found (A⁻¹ the bordered inverse). With k = 0 this is [`locate_hopf`].
///
/// The cancel hook is polled before every residual evaluation of the Jacobian.
///
/// # Errors
/// As [`locate_hopf`]; [`ContinuationError::FamilyDrift`] (with the drift at the start) if
/// Newton stalls or does not converge: no member without drift near the start, so no cycles
/// are born near it; [`ContinuationError::Cancelled`].
pub fn locate_family_hopf<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    opts: &Options,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Hopf, ContinuationError> {
    let h0 = locate_hopf(sys, y, lambda, opts)?;
    let k = opts.structural_zeros;
    if k == 0 {
        return Ok(h0);
    }
    let n = sys.dim();
    let mut ext = Extended::new(sys, &h0.y, h0.lambda, k)?;
    ext.rebase(&h0.y, h0.lambda, true)?;
    let (w0, v0) = (ext.w.clone(), ext.v.clone());
    // unknowns X = (y, μ, λ, a, b, ω), as in `polish`
    let (ia, ib, il, iw) = (n + k + 1, 2 * n + k + 1, n + k, 3 * n + k + 1);
    let m = 3 * n + k + 2;
    let (a0, b0) = re_im(&h0.eigenvector);
    let theta = 0.5 * (-2.0 * a0.dot(&b0)).atan2(a0.dot(&a0) - b0.dot(&b0));
    let (ct, st) = (theta.cos(), theta.sin());
    let a_r = &a0 * ct - &b0 * st;
    let b_r = &a0 * st + &b0 * ct;
    let c = &a_r / a_r.dot(&a_r);
    let mut x = DVector::zeros(m);
    x.rows_mut(0, n).copy_from(&h0.y);
    x[il] = h0.lambda;
    x.rows_mut(ia, n).copy_from(&a_r);
    x.rows_mut(ib, n).copy_from(&b_r);
    x[iw] = h0.frequency;
    // the residual and, at the start, B(q, q̄) and its component along the family
    let residual = |x: &DVector<f64>| -> Option<(DVector<f64>, DVector<f64>)> {
        let y = x.rows(0, n).into_owned();
        let mu = x.rows(n, k).into_owned();
        let lam = x[il];
        let av = x.rows(ia, n).into_owned();
        let bv = x.rows(ib, n).into_owned();
        let om = x[iw];
        let f = ext.f(&y, lam).ok()?;
        let j = ext.fy(&y, lam).ok()?;
        let mut r = DVector::zeros(m);
        r.rows_mut(0, n).copy_from(&(f + &w0 * &mu));
        let (mut baa, mut bbb) = (DVector::zeros(n), DVector::zeros(n));
        sys.second_derivative(&y, lam, &av, &av, &mut baa);
        sys.second_derivative(&y, lam, &bv, &bv, &mut bbb);
        let bqq = baa + bbb;
        let mut bord = DMatrix::zeros(n + k, n + k);
        bord.view_mut((0, 0), (n, n)).copy_from(&j);
        bord.view_mut((0, n), (n, k)).copy_from(&w0);
        bord.view_mut((n, 0), (k, n)).copy_from(&v0.transpose());
        let mut rhs = DVector::zeros(n + k);
        rhs.rows_mut(0, n).copy_from(&bqq);
        let hnu = solve(bord, &rhs)?;
        r.rows_mut(n, k).copy_from(&hnu.rows(n, k));
        r.rows_mut(n + k, n).copy_from(&(&j * &av + &bv * om));
        r.rows_mut(2 * n + k, n).copy_from(&(&j * &bv - &av * om));
        r[3 * n + k] = c.dot(&av) - 1.0;
        r[3 * n + k + 1] = c.dot(&bv);
        all_finite_v(&r).then_some((r, bqq))
    };
    let Some((mut r, bqq0)) = residual(&x) else {
        return Err(ContinuationError::NonFinite {
            what: "drift-free Hopf system",
            lambda: h0.lambda,
        });
    };
    // the drift there: |Wᵀ B(q, q̄)| / |B(q, q̄)| (W orthonormal: the left singular vectors)
    let drift = (w0.transpose() * &bqq0).norm() / bqq0.norm().max(f64::MIN_POSITIVE);
    let stalled = |residual: f64, iterations: usize| ContinuationError::FamilyDrift {
        lambda: h0.lambda,
        drift,
        residual,
        iterations,
    };
    let mut converged = false;
    let mut short = 0usize;
    for it in 1..=opts.max_location_iterations {
        let mut jac = DMatrix::zeros(m, m);
        for col in 0..m {
            if cancel() {
                return Err(ContinuationError::Cancelled);
            }
            let d = 1e-6 * (1.0 + x[col].abs());
            let mut xp = x.clone();
            xp[col] += d;
            let (rp, _) = residual(&xp).ok_or(stalled(r.amax(), it))?;
            jac.set_column(col, &((rp - &r) / d));
        }
        let dx = solve(jac, &(-&r)).ok_or(stalled(r.amax(), it))?;
        // backtracking on ‖r‖: full steps near the solution, shorter ones far from it
        let norm = r.norm();
        let mut t = 1.0;
        let mut next = None;
        for _ in 0..30 {
            let xt = &x + &dx * t;
            if let Some((rt, _)) = residual(&xt)
                && rt.norm() < (1.0 - 1e-4 * t) * norm
            {
                next = Some((xt, rt));
                break;
            }
            t *= 0.5;
        }
        let Some((xt, rt)) = next else {
            return Err(stalled(r.amax(), it));
        };
        // steps cut to below 1/64 twice in a row: a local minimum of ‖r‖, not a solution
        short = if t < 1.0 / 64.0 { short + 1 } else { 0 };
        if short >= 2 {
            return Err(stalled(rt.amax(), it));
        }
        let step = dx.amax() * t;
        x = xt;
        r = rt;
        if t == 1.0 && step <= 1e-9 * (1.0 + x.amax()) {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(stalled(r.amax(), opts.max_location_iterations));
    }
    let y = x.rows(0, n).into_owned();
    let lambda = x[il];
    // a plain Hopf polish at the member found (its own bordering) for the eigenvector and ℓ1
    let ext = Extended::new(sys, &y, lambda, k)?;
    let h = polish(&ext, &y, lambda, opts)?;
    if (h.lambda - lambda).abs() > 1e-8 * (1.0 + lambda.abs()) || (&h.y - &y).amax() > 1e-6 {
        return Err(stalled(r.amax(), opts.max_location_iterations));
    }
    Ok(h)
}

/// The first Lyapunov coefficient ℓ1 at a Hopf point (y, λ) with critical frequency ω > 0
/// (Kuznetsov's formula, normalisation ⟨q, q⟩ = ⟨p, q⟩ = 1: see the module docs; ℓ1 = 2σ/ω for
/// the normal form with cubic coefficient σ). `structural_zeros` as in [`Options`].
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for bad input, [`ContinuationError::Singular`] if the
/// eigenvectors or a resolvent cannot be computed (ω is not an eigenvalue frequency of F_y).
pub fn lyapunov_coefficient<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    omega: f64,
    structural_zeros: usize,
) -> Result<f64, ContinuationError> {
    let opts = Options {
        structural_zeros,
        ..Options::default()
    };
    validate_point(sys, y, lambda, &opts)?;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ContinuationError::option(
            "omega",
            omega,
            "must be finite and positive",
        ));
    }
    let ext = Extended::new(sys, y, lambda, structural_zeros)?;
    let a = ext.fy(y, lambda)?;
    let start = DVector::from_fn(y.len(), |i, _| C64::new(1.0 + 0.1 * i as f64, 0.3));
    let q = null_vector(&a, C64::new(0.0, omega), &start).ok_or(ContinuationError::Singular {
        what: "critical eigenvector",
        lambda,
    })?;
    lyapunov_from(&ext, y, lambda, omega, &q)
}

fn lyapunov_from<S: System + ?Sized>(
    ext: &Extended<S>,
    y: &DVector<f64>,
    lambda: f64,
    omega: f64,
    q_in: &DVector<C64>,
) -> Result<f64, ContinuationError> {
    lyapunov_terms(ext, y, lambda, omega, q_in, None).map(|t| t.0)
}

/// ℓ1 and its error estimate at a Hopf point (y, λ) with frequency ω > 0 (`structural_zeros`
/// as in [`Options`]): (ℓ1, e).
///
/// ℓ1 is [`lyapunov_coefficient`]'s value. Its error is dominated by the finite differences of
/// B and C (the [`System`] defaults: truncation O(h²), rounding O(ε/h) for B and O(ε/h²) for C,
/// relative to the size of the Jacobian, not of B or C: where the cubic terms nearly cancel,
/// ℓ1 can be small against that error). The estimate is
///
/// ```text
/// e = max(|ℓ1(h) − ℓ1(h/2)|, |ℓ1(h) − ℓ1(2h)|)
///     + 64 ε (|⟨p, C⟩| + 2|⟨p, B(q, h11)⟩| + |⟨p, B(q̄, h20)⟩|) / (2ω),
/// ```
///
/// ℓ1(h/2), ℓ1(2h) computed with every finite-difference step halved or doubled (rounding ×2
/// to ×4 with h/2, truncation ×4 with 2h: one of the differences is at least of the size of
/// the larger error of ℓ1(h), and both at once rarely cancel by chance, as a single difference
/// does), the second term the rounding of the sum itself.
/// compares them with differences and overestimates the error. e is one sample of the size of
/// the error, not a bound: the curves count a sign as resolved when |ℓ1| > 3e
/// ([`super::RESOLVED`]).
///
/// # Errors
/// As [`lyapunov_coefficient`].
pub fn lyapunov_with_error<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    omega: f64,
    structural_zeros: usize,
) -> Result<(f64, f64), ContinuationError> {
    let opts = Options {
        structural_zeros,
        ..Options::default()
    };
    validate_point(sys, y, lambda, &opts)?;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ContinuationError::option(
            "omega",
            omega,
            "must be finite and positive",
        ));
    }
    let ext = Extended::new(sys, y, lambda, structural_zeros)?;
    let a = ext.fy(y, lambda)?;
    let start = DVector::from_fn(y.len(), |i, _| C64::new(1.0 + 0.1 * i as f64, 0.3));
    let q = null_vector(&a, C64::new(0.0, omega), &start).ok_or(ContinuationError::Singular {
        what: "critical eigenvector",
        lambda,
    })?;
    let (l1, sum) = lyapunov_terms(&ext, y, lambda, omega, &q, None)?;
    let (l_half, _) = lyapunov_terms(&ext, y, lambda, omega, &q, Some(0.5))?;
    let (l_double, _) = lyapunov_terms(&ext, y, lambda, omega, &q, Some(2.0))?;
    let err = (l1 - l_half).abs().max((l1 - l_double).abs()) + 64.0 * f64::EPSILON * sum;
    Ok((l1, err))
}

/// ℓ1 and Σ|terms|/(2ω) (module docs of [`lyapunov_with_error`]); `fd_factor`: `None` for the
/// system's derivatives, `Some(f)` for finite differences with the default steps times f.
fn lyapunov_terms<S: System + ?Sized>(
    ext: &Extended<S>,
    y: &DVector<f64>,
    lambda: f64,
    omega: f64,
    q_in: &DVector<C64>,
    fd_factor: Option<f64>,
) -> Result<(f64, f64), ContinuationError> {
    let (n, k) = (ext.n, ext.k);
    let sys = ext.sys;
    let singular = |what| ContinuationError::Singular { what, lambda };
    let a = ext.fy(y, lambda)?;
    let iw = C64::new(0.0, omega);
    // refine q and normalise ⟨q, q⟩ = 1
    let mut q = null_vector(&a, iw, q_in).ok_or(singular("critical eigenvector"))?;
    let nq = q.norm();
    q /= C64::new(nq, 0.0);
    // p: Aᵀ p = −iω p, ⟨p, q⟩ = 1
    let at = a.transpose();
    let start = q.map(|c| c.conj());
    let mut p = null_vector(&at, -iw, &start).ok_or(singular("adjoint eigenvector"))?;
    let pq = inner(&p, &q);
    if pq.norm() < 1e-12 {
        return Err(singular("adjoint eigenvector (⟨p, q⟩ = 0)"));
    }
    p *= (C64::new(1.0, 0.0) / pq).conj();

    let (qa, qb) = re_im(&q);
    let bf = |u: &DVector<f64>, v: &DVector<f64>| {
        let mut out = DVector::zeros(n);
        match fd_factor {
            None => sys.second_derivative(y, lambda, u, v, &mut out),
            Some(f) => fd_second_derivative_step(sys, y, lambda, u, v, f, &mut out),
        }
        out
    };
    let cf = |u: &DVector<f64>, v: &DVector<f64>, w: &DVector<f64>| {
        let mut out = DVector::zeros(n);
        match fd_factor {
            None => sys.third_derivative(y, lambda, u, v, w, &mut out),
            Some(f) => fd_third_derivative_step(sys, y, lambda, u, v, w, f, &mut out),
        }
        out
    };
    let baa = bf(&qa, &qa);
    let bbb = bf(&qb, &qb);
    let bab = bf(&qa, &qb);
    // B(q, q̄) (real) and B(q, q)
    let b_qqbar = &baa + &bbb;
    let b_qq = complexify(&(&baa - &bbb), &(&bab * 2.0));
    // h11 = A⁻¹ B(q, q̄) (bordered with the structural zeros)
    let h11 = if k == 0 {
        solve(a.clone(), &b_qqbar).ok_or(singular("F_y in A⁻¹B(q, q̄)"))?
    } else {
        let mut m = DMatrix::zeros(n + k, n + k);
        m.view_mut((0, 0), (n, n)).copy_from(&a);
        m.view_mut((0, n), (n, k)).copy_from(&ext.w);
        m.view_mut((n, 0), (k, n)).copy_from(&ext.v.transpose());
        let mut rhs = DVector::zeros(n + k);
        rhs.rows_mut(0, n).copy_from(&b_qqbar);
        solve(m, &rhs)
            .ok_or(singular("bordered F_y in A⁻¹B(q, q̄)"))?
            .rows(0, n)
            .into_owned()
    };
    // h20 = (2iω − A)⁻¹ B(q, q)
    let m20 = shifted(&(-&a), C64::new(0.0, 2.0 * omega));
    let h20 = m20
        .lu()
        .solve(&b_qq)
        .filter(|v| v.iter().all(|c| c.re.is_finite() && c.im.is_finite()))
        .ok_or(singular("2iω − F_y"))?;
    let (ha, hb) = re_im(&h20);
    // C(q, q, q̄) = C(a,a,a) + C(a,b,b) + i (C(a,a,b) + C(b,b,b))
    let c_re = cf(&qa, &qa, &qa) + cf(&qa, &qb, &qb);
    let c_im = cf(&qa, &qa, &qb) + cf(&qb, &qb, &qb);
    let c_qqq = complexify(&c_re, &c_im);
    // B(q, h11) = B(a, h11) + i B(b, h11)
    let b_qh11 = complexify(&bf(&qa, &h11), &bf(&qb, &h11));
    // B(q̄, h20) = B(a, ha) + B(b, hb) + i (B(a, hb) − B(b, ha))
    let b_qbh20 = complexify(
        &(bf(&qa, &ha) + bf(&qb, &hb)),
        &(bf(&qa, &hb) - bf(&qb, &ha)),
    );
    let (t1, t2, t3) = (inner(&p, &c_qqq), inner(&p, &b_qh11), inner(&p, &b_qbh20));
    let val = t1 - t2 * 2.0 + t3;
    let l1 = val.re / (2.0 * omega);
    let sum = (t1.re.abs() + 2.0 * t2.re.abs() + t3.re.abs()) / (2.0 * omega);
    if l1.is_finite() {
        Ok((l1, sum))
    } else {
        Err(ContinuationError::NonFinite {
            what: "first Lyapunov coefficient",
            lambda,
        })
    }
}
