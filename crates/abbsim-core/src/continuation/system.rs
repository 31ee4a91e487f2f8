//! The system F(y, λ) = 0 that the engine follows, and finite-difference defaults for the
//! higher derivatives.

use nalgebra::{DMatrix, DVector};

/// Machine epsilon of f64.
const EPS: f64 = f64::EPSILON;

/// A smooth system F(y, λ) = 0, y ∈ Rⁿ, λ ∈ R, with analytic first derivatives.
///
/// For an ODE y' = F(y, λ) the solutions are its equilibria and the eigenvalues of F_y decide
/// their stability; units are the system's own (the engine never assumes SI, only that the
/// components of y are of comparable size — scale them if they are not).
///
/// Required: the residual, the Jacobian F_y (n × n) and the parameter derivative F_λ (n).
/// The second and third derivatives (for Hopf location, the first Lyapunov coefficient and branch
/// switching) have defaults by central differences of the Jacobian along directions; override
/// them with analytic ones where available. Accuracy of the defaults (measured on the tests'
/// polynomial and exponential systems, components of y of order one):
///
/// * [`second_derivative`](Self::second_derivative), [`jacobian_derivative`](Self::jacobian_derivative)
///   (two Jacobian evaluations, whatever n),
///   [`parameter_jacobian_derivative`](Self::parameter_jacobian_derivative): step
///   h = ε^(1/3)·(1 + ‖y‖∞)/‖v‖∞, error O(h²) + O(ε/h), about 1e-10 relative;
/// * [`third_derivative`](Self::third_derivative): step h = ε^(1/4)·(1 + ‖y‖∞)/max(‖v‖∞, ‖w‖∞),
///   error O(h²) + O(ε/h²), about 1e-8 relative.
///
/// Every method writes into `out` (already of the right shape); non-finite outputs are detected
/// by the engine and reported as [`super::ContinuationError::NonFinite`].
pub trait System {
    /// Dimension n of y.
    fn dim(&self) -> usize;

    /// F(y, λ), n values.
    fn residual(&self, y: &DVector<f64>, lambda: f64, out: &mut DVector<f64>);

    /// F_y(y, λ), n × n.
    fn jacobian(&self, y: &DVector<f64>, lambda: f64, out: &mut DMatrix<f64>);

    /// F_λ(y, λ), n values.
    fn parameter_derivative(&self, y: &DVector<f64>, lambda: f64, out: &mut DVector<f64>);

    /// The symmetric bilinear form B(u, v) = D²_y F(y, λ)[u, v], n values.
    fn second_derivative(
        &self,
        y: &DVector<f64>,
        lambda: f64,
        u: &DVector<f64>,
        v: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        fd_second_derivative(self, y, lambda, u, v, out);
    }

    /// The symmetric trilinear form C(u, v, w) = D³_y F(y, λ)[u, v, w], n values.
    fn third_derivative(
        &self,
        y: &DVector<f64>,
        lambda: f64,
        u: &DVector<f64>,
        v: &DVector<f64>,
        w: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        fd_third_derivative(self, y, lambda, u, v, w, out);
    }

    /// The n × n matrix D_y(F_y(y, λ) u), whose column j is B(u, e_j) = B(e_j, u). The default
    /// uses the symmetry of B: D_y(F_y u) ≈ [F_y(y + h u) − F_y(y − h u)] / (2h) (two Jacobians,
    /// h as in [`fd_second_derivative`]).
    fn jacobian_derivative(
        &self,
        y: &DVector<f64>,
        lambda: f64,
        u: &DVector<f64>,
        out: &mut DMatrix<f64>,
    ) {
        let n = self.dim();
        let nu = u.amax();
        if nu == 0.0 {
            out.fill(0.0);
            return;
        }
        let h = EPS.cbrt() * (1.0 + y.amax()) / nu;
        let mut jm = DMatrix::zeros(n, n);
        self.jacobian(&(y + u * h), lambda, out);
        self.jacobian(&(y - u * h), lambda, &mut jm);
        *out -= jm;
        *out /= 2.0 * h;
    }

    /// (∂F_y/∂λ)(y, λ) u, n values.
    fn parameter_jacobian_derivative(
        &self,
        y: &DVector<f64>,
        lambda: f64,
        u: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        let n = self.dim();
        let h = EPS.cbrt() * (1.0 + lambda.abs());
        let mut jp = DMatrix::zeros(n, n);
        let mut jm = DMatrix::zeros(n, n);
        self.jacobian(y, lambda + h, &mut jp);
        self.jacobian(y, lambda - h, &mut jm);
        out.copy_from(&((jp - jm) * u / (2.0 * h)));
    }
}

fn inf_norm(v: &DVector<f64>) -> f64 {
    v.amax()
}

/// B(u, v) ≈ [F_y(y + h v) − F_y(y − h v)] u / (2h), h = ε^(1/3)(1 + ‖y‖∞)/‖v‖∞ (the default
/// of [`System::second_derivative`]; about 1e-10 relative).
pub fn fd_second_derivative<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    u: &DVector<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    fd_second_derivative_step(sys, y, lambda, u, v, 1.0, out);
}

/// [`fd_second_derivative`] with its step multiplied by `factor` (for error estimates: the
/// difference of two steps estimates the finite-difference error).
pub(crate) fn fd_second_derivative_step<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    u: &DVector<f64>,
    v: &DVector<f64>,
    factor: f64,
    out: &mut DVector<f64>,
) {
    let n = sys.dim();
    let nv = inf_norm(v);
    if nv == 0.0 {
        out.fill(0.0);
        return;
    }
    let h = factor * EPS.cbrt() * (1.0 + inf_norm(y)) / nv;
    let mut jp = DMatrix::zeros(n, n);
    let mut jm = DMatrix::zeros(n, n);
    sys.jacobian(&(y + v * h), lambda, &mut jp);
    sys.jacobian(&(y - v * h), lambda, &mut jm);
    out.copy_from(&((jp - jm) * u / (2.0 * h)));
}

/// C(u, v, w) ≈ [F_y(y + hv + hw) − F_y(y + hv − hw) − F_y(y − hv + hw) + F_y(y − hv − hw)] u / (4h²),
/// h = ε^(1/4)(1 + ‖y‖∞)/max(‖v‖∞, ‖w‖∞) (the default of [`System::third_derivative`]; about
/// 1e-8 relative).
pub fn fd_third_derivative<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    u: &DVector<f64>,
    v: &DVector<f64>,
    w: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    fd_third_derivative_step(sys, y, lambda, u, v, w, 1.0, out);
}

/// [`fd_third_derivative`] with its step multiplied by `factor`.
pub(crate) fn fd_third_derivative_step<S: System + ?Sized>(
    sys: &S,
    y: &DVector<f64>,
    lambda: f64,
    u: &DVector<f64>,
    v: &DVector<f64>,
    w: &DVector<f64>,
    factor: f64,
    out: &mut DVector<f64>,
) {
    let n = sys.dim();
    let s = inf_norm(v).max(inf_norm(w));
    if s == 0.0 {
        out.fill(0.0);
        return;
    }
    let h = factor * EPS.powf(0.25) * (1.0 + inf_norm(y)) / s;
    let mut acc = DMatrix::zeros(n, n);
    let mut j = DMatrix::zeros(n, n);
    for (sv, sw, sign) in [
        (1.0, 1.0, 1.0),
        (1.0, -1.0, -1.0),
        (-1.0, 1.0, -1.0),
        (-1.0, -1.0, 1.0),
    ] {
        sys.jacobian(&(y + v * (sv * h) + w * (sw * h)), lambda, &mut j);
        acc += &j * sign;
    }
    out.copy_from(&(acc * u / (4.0 * h * h)));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F(y) = (e^{y0} y1², sin(y0) y1 + y0³): analytic second and third derivatives.
    struct Smooth;

    impl System for Smooth {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&self, y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
            out[0] = y[0].exp() * y[1] * y[1];
            out[1] = y[0].sin() * y[1] + y[0].powi(3);
        }
        fn jacobian(&self, y: &DVector<f64>, _l: f64, out: &mut DMatrix<f64>) {
            let (a, b) = (y[0], y[1]);
            out[(0, 0)] = a.exp() * b * b;
            out[(0, 1)] = 2.0 * a.exp() * b;
            out[(1, 0)] = a.cos() * b + 3.0 * a * a;
            out[(1, 1)] = a.sin();
        }
        fn parameter_derivative(&self, _y: &DVector<f64>, _l: f64, out: &mut DVector<f64>) {
            out.fill(0.0);
        }
    }

    fn hess(y: &DVector<f64>) -> [[[f64; 2]; 2]; 2] {
        let (a, b) = (y[0], y[1]);
        let e = a.exp();
        [
            [[e * b * b, 2.0 * e * b], [2.0 * e * b, 2.0 * e]],
            [[-a.sin() * b + 6.0 * a, a.cos()], [a.cos(), 0.0]],
        ]
    }

    fn third(y: &DVector<f64>) -> [[[[f64; 2]; 2]; 2]; 2] {
        let (a, b) = (y[0], y[1]);
        let e = a.exp();
        // F0 = e^a b²: d³ over (a,a,a) = e b², (a,a,b) = 2 e b, (a,b,b) = 2 e, (b,b,b) = 0
        // F1 = sin(a) b + a³: (a,a,a) = −cos(a) b + 6, (a,a,b) = −sin(a), (a,b,b) = 0, (b,b,b) = 0
        let f0 = |k: usize| [e * b * b, 2.0 * e * b, 2.0 * e, 0.0][k];
        let f1 = |k: usize| [-a.cos() * b + 6.0, -a.sin(), 0.0, 0.0][k];
        let mut t = [[[[0.0; 2]; 2]; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                for k in 0..2 {
                    let nb = i + j + k; // number of b-derivatives
                    t[0][i][j][k] = f0(nb);
                    t[1][i][j][k] = f1(nb);
                }
            }
        }
        t
    }

    /// cross-method: the finite-difference second and third derivatives against the analytic
    /// ones (the accuracy documented on [`System`]): B to 1e-9, C to 1e-7 relative to their size.
    #[test]
    fn cross_method_finite_difference_derivatives() {
        let y = DVector::from_column_slice(&[0.3, -0.7]);
        let u = DVector::from_column_slice(&[0.8, 0.4]);
        let v = DVector::from_column_slice(&[-0.5, 1.1]);
        let w = DVector::from_column_slice(&[0.2, -0.9]);
        let (h, t) = (hess(&y), third(&y));
        let mut out = DVector::zeros(2);
        fd_second_derivative(&Smooth, &y, 0.0, &u, &v, &mut out);
        let mut out_j = DMatrix::zeros(2, 2);
        Smooth.jacobian_derivative(&y, 0.0, &u, &mut out_j);
        let jv = &out_j * &v;
        for r in 0..2 {
            let exact: f64 = (0..2)
                .flat_map(|i| (0..2).map(move |j| (i, j)))
                .map(|(i, j)| h[r][i][j] * u[i] * v[j])
                .sum();
            assert!(
                (out[r] - exact).abs() <= 1e-9 * (1.0 + exact.abs()),
                "B {r}"
            );
            assert!(
                (jv[r] - exact).abs() <= 1e-9 * (1.0 + exact.abs()),
                "D(Ju) {r}"
            );
        }
        fd_third_derivative(&Smooth, &y, 0.0, &u, &v, &w, &mut out);
        for r in 0..2 {
            let mut exact = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    for k in 0..2 {
                        exact += t[r][i][j][k] * u[i] * v[j] * w[k];
                    }
                }
            }
            assert!(
                (out[r] - exact).abs() <= 1e-7 * (1.0 + exact.abs()),
                "C {r}: {} vs {exact}",
                out[r]
            );
        }
    }
}
