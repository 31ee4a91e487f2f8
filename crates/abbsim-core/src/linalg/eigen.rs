//! Eigenvalues of a small dense real matrix: balancing, reduction to Hessenberg form and the
//! Francis double-shift QR iteration with exceptional shifts, eigenvalues only.
//!
//! This is the EISPACK `balanc` / `elmhes` / `hqr` sequence (Wilkinson & Reinsch, *Handbook for
//! Automatic Computation* II, 1971; as in Press et al., *Numerical Recipes*, §11.5–11.6), with
//! LAPACK `dlahqr`'s deflation test (Ahues & Kressner), an iteration cap of 60 QR sweeps per
//! eigenvalue (exceptional shifts every 10 sweeps) and a typed error instead of an abort. It is used instead of nalgebra's `Schur`, whose shift
//! strategy has no exceptional shifts and did not converge on the structured state matrices of
//! the balancer with n ≥ 5 balls (several exact zero eigenvalues). Balancing (diagonal
//! similarity by powers of two, exact in floating point) equalises row and column norms.
//!
//! Performance (the 12 × 12 state matrices of the stability maps): work arrays on the stack,
//! the kernels inlined per dimension (2n + 8 = 10, 12) so that strides are constants, reciprocals
//! and unscaled Householder vectors where safe to keep divisions off the bulge chase's critical
//! path; about 18 sweeps and 5–6 µs per matrix. faer 0.24's `Mat::eigenvalues` took about
//! 22 µs on the same matrices (same eigenvalues to 3e-15), so it is not used.
//!
//! Where the limit is (issue 17, measured on the 70,528 state matrices of the five paper figures
//! at 128 × 128, one core, best of 5): 6.3 µs per matrix, of which balancing 0.64 µs, Hessenberg
//! reduction 0.96 µs and the QR sweeps 4.5 µs; numpy's batched `eigvals` (LAPACK `dgeev`) took
//! 16–23 µs per matrix on the same matrices, the abscissae agreeing to 4.3e-15 of the spectral
//! radius. The sweeps average 17.4 per matrix (3 per eigenvalue pair; the first pair alone
//! takes 5.7 on the full 12 × 12 window). With the exact eigenvalues as shifts (an oracle) they
//! would be 8.9, so even perfect shifts leave about half the QR work; Newton shifts on the
//! characteristic polynomial cut the sweeps to 10.9 but not the time (−7 %: the Newton
//! iterations are a serial chain, and the structured polynomial costs 0.4 µs of its own). The
//! kernel is bound by its instruction count (93k per matrix), not by the latency of the bulge
//! chase: advancing two matrices' QR steps alternately gained 7 %, `-C target-cpu=native`
//! nothing, a bit-identical balancing with independent sums was slower. Reaching 5× the
//! numpy pipeline per core (≤ 3.8 µs per map cell against its 19 µs) would need about half the instructions per
//! sweep, i.e. hand-vectorised kernels (the workspace forbids `unsafe`, so no runtime-dispatched
//! SIMD intrinsics) or a different algorithm, not a tuning of this one.

use nalgebra::{Complex, DMatrix};

use crate::error::{AbbError, Result};

/// Largest dimension whose work arrays live on the stack.
pub(crate) const SMALL: usize = 12;

/// Range of p² + q² + r² in which a Householder vector of the bulge chase needs no scaling.
const SAFE_SQ_LO: f64 = 1e-280;
const SAFE_SQ_HI: f64 = 1e280;

/// Sweeps allowed per eigenvalue before giving up.
pub(crate) const SWEEPS_PER_EIGENVALUE: usize = 60;

/// Eigenvalues of the row-major n × n matrix `a` (overwritten), appended to `out` after
/// clearing it. See [`eigenvalues_into`].
#[cfg(test)]
pub(crate) fn eigenvalues(a: &mut [f64], n: usize, out: &mut Vec<Complex<f64>>) -> Option<()> {
    out.clear();
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    eigenvalues_into(a, n, &mut wr, &mut wi)?;
    out.extend(wr.iter().zip(&wi).map(|(&r, &i)| Complex::new(r, i)));
    Some(())
}

/// Eigenvalues of the row-major n × n matrix `a` (overwritten): real parts into `wr[..n]`,
/// imaginary parts into `wi[..n]` (complex pairs adjacent, positive imaginary part second).
/// Returns `None` if, in each of three attempts (balanced, balanced transpose, unbalanced), an
/// eigenvalue needs more than [`SWEEPS_PER_EIGENVALUE`] sweeps. Allocation-free for
/// n ≤ [`SMALL`].
pub(crate) fn eigenvalues_into(
    a: &mut [f64],
    n: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> Option<()> {
    if n == 0 {
        return Some(());
    }
    let (a, wr, wi) = (&mut a[..n * n], &mut wr[..n], &mut wi[..n]);
    // the copy for the retries lives on the stack up to SMALL × SMALL
    let mut orig_stack = [0.0; SMALL * SMALL];
    let orig_heap;
    let orig: &[f64] = if n <= SMALL {
        orig_stack[..n * n].copy_from_slice(a);
        &orig_stack[..n * n]
    } else {
        orig_heap = a.to_vec();
        &orig_heap
    };
    // the common sizes (2n + 8 = 12 and 10, the reduced 12 × 12 of n ≥ 3) get their own copy of
    // the kernels with the dimension a constant (strides and bounds known to the compiler)
    match n {
        12 => attempts(a, 12, orig, wr, wi),
        10 => attempts(a, 10, orig, wr, wi),
        _ => attempts(a, n, orig, wr, wi),
    }
}

/// The three attempts of [`eigenvalues_into`] (inlined per dimension).
#[inline(always)]
fn attempts(a: &mut [f64], n: usize, orig: &[f64], wr: &mut [f64], wi: &mut [f64]) -> Option<()> {
    let (a, orig, wr, wi) = (&mut a[..n * n], &orig[..n * n], &mut wr[..n], &mut wi[..n]);
    // Attempts: balanced; balanced transpose (a different Hessenberg form, same eigenvalues);
    // unbalanced. QR stagnation on one reduction rarely survives another.
    for attempt in 0..3 {
        if attempt == 1 {
            for (i, row) in a.chunks_exact_mut(n).enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = orig[j * n + i];
                }
            }
        } else if attempt == 2 {
            a.copy_from_slice(orig);
        }
        if attempt < 2 {
            balance(a, n);
        }
        hessenberg(a, n);
        // zero the multipliers left below the subdiagonal
        for i in 2..n {
            a[i * n..i * n + i - 1].fill(0.0);
        }
        if hqr(a, n, wr, wi).is_some() {
            return Some(());
        }
    }
    None
}

/// Balancing (EISPACK `balanc` without permutations): a diagonal similarity by powers of 2,
/// exact in floating point, that makes the off-diagonal row and column norms of the row-major
/// `n × n` matrix `a` nearly equal (in place).
#[inline(always)]
pub(crate) fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let sqrdx = RADIX * RADIX;
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let s = c + r;
                let mut f = 1.0;
                let mut g = r / RADIX;
                let mut guard = 0;
                while c < g && guard < 2000 {
                    f *= RADIX;
                    c *= sqrdx;
                    guard += 1;
                }
                g = r * RADIX;
                while c > g && guard < 4000 {
                    f /= RADIX;
                    c /= sqrdx;
                    guard += 1;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let gi = 1.0 / f;
                    for j in 0..n {
                        a[i * n + j] *= gi;
                    }
                    for j in 0..n {
                        a[j * n + i] *= f;
                    }
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Reduction to upper Hessenberg form by stabilised elementary similarity transformations
/// (EISPACK `elmhes`).
#[inline(always)]
fn hessenberg(a: &mut [f64], n: usize) {
    if n < 3 {
        return;
    }
    for m in 1..n - 1 {
        let mut x = 0.0f64;
        let mut i = m;
        for j in m..n {
            if a[j * n + m - 1].abs() > x.abs() {
                x = a[j * n + m - 1];
                i = j;
            }
        }
        if i != m {
            for j in (m - 1)..n {
                a.swap(i * n + j, m * n + j);
            }
            for j in 0..n {
                a.swap(j * n + i, j * n + m);
            }
        }
        if x != 0.0 {
            for i in (m + 1)..n {
                let mut y = a[i * n + m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i * n + m - 1] = y;
                    // row i −= y · row m (columns m..n), on disjoint slices
                    let (top, bottom) = a.split_at_mut(i * n);
                    let src = &top[m * n + m..m * n + n];
                    for (t, s) in bottom[m..n].iter_mut().zip(src) {
                        *t -= y * s;
                    }
                }
            }
            // column m += Σ_i y_i · column i (the multipliers y_i are in column m − 1; the
            // elementary transformations of one step commute, so the column operations can
            // follow all the row operations): one pass over the rows
            for r in 0..n {
                let mut acc = 0.0;
                for i in (m + 1)..n {
                    acc += a[i * n + m - 1] * a[r * n + i];
                }
                a[r * n + m] += acc;
            }
        }
    }
}

/// Whether the subdiagonal entry h(l, l−1) (1-based, active block ending at `nn`) can be set to
/// zero: the LAPACK `dlahqr` test, i.e. below the safe minimum, or small relative to the
/// neighbouring diagonal (falling back to the neighbouring subdiagonals, then to ‖H‖, when
/// those are zero) and passing the conservative criterion of Ahues & Kressner (2004).
#[inline(always)]
fn negligible(a: &[f64], n: usize, l: usize, nn: usize, anorm: f64) -> bool {
    let ix = |i: usize, j: usize| (i - 1) * n + (j - 1);
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let h = a[ix(l, l - 1)].abs();
    if h <= smlnum {
        return true;
    }
    let mut tst = a[ix(l - 1, l - 1)].abs() + a[ix(l, l)].abs();
    if tst == 0.0 {
        if l >= 3 {
            tst += a[ix(l - 1, l - 2)].abs();
        }
        if l < nn {
            tst += a[ix(l + 1, l)].abs();
        }
    }
    if tst == 0.0 {
        tst = anorm;
    }
    if h > ulp * tst {
        return false;
    }
    let up = a[ix(l - 1, l)].abs();
    let (ab, ba) = (h.max(up), h.min(up));
    let diff = (a[ix(l - 1, l - 1)] - a[ix(l, l)]).abs();
    let hll = a[ix(l, l)].abs();
    let (aa, bb) = (hll.max(diff), hll.min(diff));
    let s = aa + ab;
    ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s)))
}

/// Francis double-shift QR on an upper Hessenberg matrix (EISPACK `hqr`), eigenvalues only.
/// Indices below follow the 1-based original through `h(i, j)`.
#[inline(always)]
fn hqr(a: &mut [f64], n: usize, wr: &mut [f64], wi: &mut [f64]) -> Option<usize> {
    let mut total = 0usize;
    let ix = |i: usize, j: usize| (i - 1) * n + (j - 1);
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += a[ix(i, j)].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    let (mut p, mut q, mut r, mut s, mut w, mut x, mut y, mut z);
    while nn >= 1 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l >= 2 {
                if negligible(a, n, l, nn, anorm) {
                    a[ix(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            x = a[ix(nn, nn)];
            if l == nn {
                wr[nn - 1] = x + t;
                wi[nn - 1] = 0.0;
                nn -= 1;
                break;
            }
            y = a[ix(nn - 1, nn - 1)];
            w = a[ix(nn, nn - 1)] * a[ix(nn - 1, nn)];
            if l == nn - 1 {
                p = 0.5 * (y - x);
                q = p * p + w;
                z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + sign(z, p);
                    wr[nn - 2] = x + z;
                    wr[nn - 1] = x + z;
                    if z != 0.0 {
                        wr[nn - 1] = x - w / z;
                    }
                    wi[nn - 2] = 0.0;
                    wi[nn - 1] = 0.0;
                } else {
                    wr[nn - 2] = x + p;
                    wr[nn - 1] = x + p;
                    wi[nn - 2] = -z;
                    wi[nn - 1] = z;
                }
                nn = nn.saturating_sub(2);
                break;
            }
            if its == SWEEPS_PER_EIGENVALUE {
                return None;
            }
            if its > 0 && its % 10 == 0 {
                t += x;
                for i in 1..=nn {
                    a[ix(i, i)] -= x;
                }
                s = a[ix(nn, nn - 1)].abs() + a[ix(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            total += 1;
            let mut m = nn - 2;
            loop {
                z = a[ix(m, m)];
                r = x - z;
                s = y - z;
                p = (r * s - w) / a[ix(m + 1, m)] + a[ix(m, m + 1)];
                q = a[ix(m + 1, m + 1)] - z - r - s;
                r = a[ix(m + 2, m + 1)];
                s = p.abs() + q.abs() + r.abs();
                let si = 1.0 / s;
                p *= si;
                q *= si;
                r *= si;
                if m == l {
                    break;
                }
                let u = a[ix(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[ix(m - 1, m - 1)].abs() + z.abs() + a[ix(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                a[ix(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[ix(i, i - 3)] = 0.0;
                }
            }
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[ix(k, k - 1)];
                    q = a[ix(k + 1, k - 1)];
                    r = 0.0;
                    if k != nn - 1 {
                        r = a[ix(k + 2, k - 1)];
                    }
                    // the scaling by |p| + |q| + |r| only guards p² + q² + r² against
                    // overflow and underflow: skipped (x = 1) when the sum is safely in range,
                    // which takes a division off the critical path of the bulge chase
                    x = 1.0;
                    let ss = p * p + q * q + r * r;
                    if !(ss > SAFE_SQ_LO && ss < SAFE_SQ_HI) {
                        x = p.abs() + q.abs() + r.abs();
                        if x != 0.0 {
                            let xi = 1.0 / x;
                            p *= xi;
                            q *= xi;
                            r *= xi;
                        }
                    }
                }
                s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[ix(k, k - 1)] = -a[ix(k, k - 1)];
                        }
                    } else {
                        a[ix(k, k - 1)] = -s * x;
                    }
                    // Householder vector v = (p + s, q, r) unnormalised, H = I − β v vᵀ with
                    // β = 1/(s (p + s)) = 2/(vᵀv): the dot products v·u run while the one
                    // division is in flight (EISPACK normalises v by (p + s) and s instead,
                    // three divisions on the critical path)
                    p += s;
                    let beta = 1.0 / (s * p);
                    // rows k, k+1 (, k+2), columns k..=nn: contiguous slices, no index checks
                    let (k0, c0, c1) = (k - 1, k - 1, nn);
                    let (head, tail) = a.split_at_mut((k0 + 1) * n);
                    let rk = &mut head[k0 * n + c0..k0 * n + c1];
                    if k != nn - 1 {
                        let (t1, t2) = tail.split_at_mut(n);
                        let rk1 = &mut t1[c0..c1];
                        let rk2 = &mut t2[c0..c1];
                        for ((u0, u1), u2) in rk.iter_mut().zip(rk1.iter_mut()).zip(rk2.iter_mut())
                        {
                            let g = (p * *u0 + q * *u1 + r * *u2) * beta;
                            *u2 -= g * r;
                            *u1 -= g * q;
                            *u0 -= g * p;
                        }
                    } else {
                        let rk1 = &mut tail[c0..c1];
                        for (u0, u1) in rk.iter_mut().zip(rk1.iter_mut()) {
                            let g = (p * *u0 + q * *u1) * beta;
                            *u1 -= g * q;
                            *u0 -= g * p;
                        }
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    // columns k, k+1 (, k+2), rows l..=mmin; bottom rows first: they carry the
                    // next reflector, so its square root and division can start early
                    if k != nn - 1 {
                        for i in (l..=mmin).rev() {
                            let base = (i - 1) * n + k - 1;
                            let w3 = &mut a[base..base + 3];
                            let g = (p * w3[0] + q * w3[1] + r * w3[2]) * beta;
                            w3[2] -= g * r;
                            w3[1] -= g * q;
                            w3[0] -= g * p;
                        }
                    } else {
                        for i in (l..=mmin).rev() {
                            let base = (i - 1) * n + k - 1;
                            let w2 = &mut a[base..base + 2];
                            let g = (p * w2[0] + q * w2[1]) * beta;
                            w2[1] -= g * q;
                            w2[0] -= g * p;
                        }
                    }
                }
                k += 1;
            }
            if l >= nn - 1 {
                break;
            }
        }
    }
    Some(total)
}

/// Total QR sweeps used for the eigenvalues of `a` (first successful attempt), for tests.
#[cfg(test)]
pub(crate) fn sweeps(a: &[f64], n: usize) -> Option<usize> {
    let mut w = a.to_vec();
    balance(&mut w, n);
    hessenberg(&mut w, n);
    for i in 2..n {
        for j in 0..i - 1 {
            w[i * n + j] = 0.0;
        }
    }
    let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
    hqr(&mut w, n, &mut wr, &mut wi)
}

/// Eigenvalues of a real square matrix (balancing, Hessenberg reduction, Francis double-shift
/// QR with exceptional shifts; at most 60 sweeps per eigenvalue), in no particular order.
///
/// # Errors
/// [`AbbError::Eigen`] if an eigenvalue needs more than 60 sweeps (`max_iterations` = 60·N), or
/// if the matrix has a non-finite entry; [`AbbError::InvalidOption`] if it is not square.
pub fn eigenvalues_of(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let dim = a.nrows();
    if a.ncols() != dim {
        return Err(AbbError::option(
            "matrix",
            format!("shape {}x{}", dim, a.ncols()),
            "must be square",
        ));
    }
    let mut work: Vec<f64> = Vec::with_capacity(dim * dim);
    for i in 0..dim {
        for j in 0..dim {
            work.push(a[(i, j)]);
        }
    }
    let (mut wr, mut wi) = (vec![0.0; dim], vec![0.0; dim]);
    eigen_checked(&mut work, dim, &mut wr, &mut wi)?;
    Ok(wr
        .iter()
        .zip(&wi)
        .map(|(&r, &i)| Complex::new(r, i))
        .collect())
}

/// [`eigenvalues_into`] with the finiteness checks and the typed error: the eigenvalues of the
/// row-major `dim × dim` matrix `a` (overwritten) into `wr`, `wi` (length ≥ dim).
///
/// # Errors
/// As [`eigenvalues_of`].
pub(crate) fn eigen_checked(
    a: &mut [f64],
    dim: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> Result<()> {
    let max_iterations = SWEEPS_PER_EIGENVALUE * dim.max(1);
    if a[..dim * dim].iter().any(|v| !v.is_finite()) {
        return Err(AbbError::Eigen {
            dim,
            max_iterations: 0,
        });
    }
    eigenvalues_into(a, dim, wr, wi).ok_or(AbbError::Eigen {
        dim,
        max_iterations,
    })?;
    if wr[..dim].iter().chain(&wi[..dim]).any(|v| !v.is_finite()) {
        return Err(AbbError::Eigen {
            dim,
            max_iterations,
        });
    }
    Ok(())
}

/// Eigenvalues of a larger real matrix (the general path of the stability engine): the
/// row-major `dim × dim` matrix `a` (overwritten) is balanced ([`balance`], exact), then faer's
/// Hessenberg reduction and multishift QR with aggressive early deflation (`evd_real` without
/// eigenvectors, `Par::Seq`) give its eigenvalues, real parts into `wr[..dim]` and imaginary parts into
/// `wi[..dim]` (in faer's order).
///
/// # Errors
/// [`AbbError::Eigen`] (`max_iterations` = 0: faer does not report its count) for a non-finite
/// entry or if faer's QR iteration does not converge or gives a non-finite eigenvalue.
pub(crate) fn eigen_faer(a: &mut [f64], dim: usize, wr: &mut [f64], wi: &mut [f64]) -> Result<()> {
    let fail = AbbError::Eigen {
        dim,
        max_iterations: 0,
    };
    if a[..dim * dim].iter().any(|v| !v.is_finite()) {
        return Err(fail);
    }
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{ComputeEigenvectors, evd_real, evd_scratch};
    balance(a, dim);
    let m = faer::Mat::<f64>::from_fn(dim, dim, |i, j| a[i * dim + j]);
    // sequential whatever faer's global setting (no threads inside a rayon sweep)
    let par = faer::Par::Seq;
    let params = Default::default();
    let no = ComputeEigenvectors::No;
    let mut mem = MemBuffer::new(evd_scratch::<f64>(dim, no, no, par, params));
    let (mut re, mut im) = (
        faer::diag::Diag::<f64>::zeros(dim),
        faer::diag::Diag::<f64>::zeros(dim),
    );
    evd_real(
        m.as_ref(),
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut mem),
        params,
    )
    .map_err(|_| fail.clone())?;
    for i in 0..dim {
        let (r, m) = (re[i], im[i]);
        if !(r.is_finite() && m.is_finite()) {
            return Err(fail);
        }
        wr[i] = r;
        wi[i] = m;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn companion_and_rotation() {
        // companion matrix of (λ−1)(λ−2)(λ−3)(λ²+1) = λ⁵ −6λ⁴ +12λ³ −12λ² +11λ −6
        let c = [-6.0, 11.0, -12.0, 12.0, -6.0]; // ascending without the leading 1
        let n = 5;
        let mut a = vec![0.0; n * n];
        for i in 1..n {
            a[i * n + i - 1] = 1.0;
        }
        for i in 0..n {
            a[i * n + n - 1] = -c[i];
        }
        let mut ev = Vec::new();
        eigenvalues(&mut a, n, &mut ev).expect("converges");
        let mut want = [
            Complex::new(1.0, 0.0),
            Complex::new(2.0, 0.0),
            Complex::new(3.0, 0.0),
            Complex::new(0.0, 1.0),
            Complex::new(0.0, -1.0),
        ];
        for z in want.iter_mut() {
            let best = ev
                .iter()
                .map(|e| (e - *z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-10, "{z}: {ev:?}");
        }
        // a cyclic permutation (the classic case needing exceptional shifts)
        let n = 4;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[((i + 1) % n) * n + i] = 1.0;
        }
        eigenvalues(&mut a, n, &mut ev).expect("converges");
        for z in &ev {
            assert!((z.norm() - 1.0).abs() < 1e-12);
        }
    }
}
