//! Characteristic polynomials of general matrices, with coefficient error bounds.
//!
//! For any square matrix (the n = 1 case and cross-checks): Householder reduction to upper
//! Hessenberg form and the La Budde / Hyman recurrence
//! `p_k(λ) = (λ − h_kk) p_{k−1}(λ) − Σ_{i<k} h_ik (Π_{j=i+1..k} h_j,j−1) p_{i−1}(λ)`,
//! with the same magnitude run for the error bound (γ = 64u·N, N the size).

use nalgebra::DMatrix;

/// Unit round-off of f64.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// Characteristic polynomial det(λI − A) (ascending, monic, length N + 1) of a square matrix,
/// with error bounds, by Hessenberg reduction and the La Budde recurrence.
pub fn generic(a: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let nn = a.nrows();
    let h = a.clone().hessenberg().h();
    // p[k] = char poly of the leading k × k block (ascending coefficients), pa = magnitudes
    let mut p: Vec<Vec<f64>> = vec![vec![1.0]];
    let mut pa: Vec<Vec<f64>> = vec![vec![1.0]];
    for k in 1..=nn {
        let kk = k - 1; // 0-based index of the new row/col
        let mut v = vec![0.0; k + 1];
        let mut m = vec![0.0; k + 1];
        // (λ − h_kk) p_{k−1}
        for (i, (&c, &ca)) in p[k - 1].iter().zip(&pa[k - 1]).enumerate() {
            v[i + 1] += c;
            m[i + 1] += ca;
            v[i] -= h[(kk, kk)] * c;
            m[i] += h[(kk, kk)].abs() * ca;
        }
        // − Σ_{i<k} h_{i,k} Π_{j=i+1..k} h_{j,j−1} p_{i−1}
        let mut prod = 1.0;
        for i in (0..kk).rev() {
            prod *= h[(i + 1, i)];
            let coef = h[(i, kk)] * prod;
            if coef == 0.0 {
                continue;
            }
            for (t, (&c, &ca)) in p[i].iter().zip(&pa[i]).enumerate() {
                v[t] -= coef * c;
                m[t] += coef.abs() * ca;
            }
        }
        p.push(v);
        pa.push(m);
    }
    let v = p.pop().unwrap_or_default();
    let m = pa.pop().unwrap_or_default();
    let gamma = 64.0 * U * nn as f64;
    // the Hessenberg reduction itself is backward stable with error ~ N u ‖A‖: add it through
    // the magnitude run of the reduced matrix (already included in m to first order)
    let e = m.iter().map(|x| gamma * x).collect();
    (v, e)
}
