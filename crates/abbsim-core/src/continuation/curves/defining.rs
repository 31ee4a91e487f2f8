//! The defining system of a fold or Hopf curve: H(z) = 0 with its Jacobian and the curve's weighted norm.

#[allow(unused_imports)]
use super::*;

/// The defining system of a curve: H(z) = 0, z = (X, λ2), m equations in m + 1 unknowns.
pub(super) struct Defining<'a, S: TwoParameterSystem + ?Sized> {
    pub(super) sys: &'a S,
    pub(super) kind: CurveKind,
    pub(super) n: usize,
    pub(super) k: usize,
    pub(super) w: DMatrix<f64>,
    pub(super) v: DMatrix<f64>,
    pub(super) y_ref: DVector<f64>,
    pub(super) c: DVector<f64>,
}

impl<S: TwoParameterSystem + ?Sized> Defining<'_, S> {
    /// Number of unknowns m + 1.
    pub(super) fn size(&self) -> usize {
        let (n, k) = (self.n, self.k);
        match self.kind {
            CurveKind::Hopf => 3 * n + k + 3,
            CurveKind::Fold => 2 * (n + k) + 2,
        }
    }
    pub(super) fn il1(&self) -> usize {
        self.n + self.k
    }
    pub(super) fn il2(&self) -> usize {
        self.size() - 1
    }
    pub(super) fn lam(&self, z: &DVector<f64>) -> [f64; 2] {
        [z[self.il1()], z[self.il2()]]
    }
    pub(super) fn y(&self, z: &DVector<f64>) -> DVector<f64> {
        z.rows(0, self.n).into_owned()
    }
    /// Start of the eigenvector block (a for Hopf, v for folds).
    pub(super) fn ia(&self) -> usize {
        self.n + self.k + 1
    }

    pub(super) fn err_nf(&self, what: &'static str, l: [f64; 2]) -> ContinuationError {
        ContinuationError::NonFinite { what, lambda: l[0] }
    }

    pub(super) fn fy(
        &self,
        y: &DVector<f64>,
        l: [f64; 2],
    ) -> Result<DMatrix<f64>, ContinuationError> {
        let mut j = DMatrix::zeros(self.n, self.n);
        self.sys.jacobian(y, l, &mut j);
        if all_finite_m(&j) {
            Ok(j)
        } else {
            Err(self.err_nf("jacobian", l))
        }
    }

    pub(super) fn residual(&self, z: &DVector<f64>) -> Result<DVector<f64>, ContinuationError> {
        let (n, k) = (self.n, self.k);
        let m = self.size() - 1;
        let (y, l) = (self.y(z), self.lam(z));
        let mut f = DVector::zeros(n);
        self.sys.residual(&y, l, &mut f);
        if !all_finite_v(&f) {
            return Err(self.err_nf("residual", l));
        }
        let mu = z.rows(n, k).into_owned();
        let mut r = DVector::zeros(m);
        r.rows_mut(0, n).copy_from(&(f + &self.w * &mu));
        r.rows_mut(n, k)
            .copy_from(&(self.v.transpose() * (&y - &self.y_ref)));
        let j = self.fy(&y, l)?;
        let ia = self.ia();
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let om = z[ia + 2 * n];
                r.rows_mut(n + k, n).copy_from(&(&j * &a + &b * om));
                r.rows_mut(2 * n + k, n).copy_from(&(&j * &b - &a * om));
                r[3 * n + k] = self.c.dot(&a) - 1.0;
                r[3 * n + k + 1] = self.c.dot(&b);
            }
            CurveKind::Fold => {
                let vy = z.rows(ia, n).into_owned();
                let vm = z.rows(ia + n, k).into_owned();
                r.rows_mut(n + k, n).copy_from(&(&j * &vy + &self.w * &vm));
                r.rows_mut(2 * n + k, k)
                    .copy_from(&(self.v.transpose() * &vy));
                r[2 * (n + k)] = self.c.dot(&z.rows(ia, n + k).into_owned()) - 1.0;
            }
        }
        Ok(r)
    }

    pub(super) fn jacobian(&self, z: &DVector<f64>) -> Result<DMatrix<f64>, ContinuationError> {
        let (n, k) = (self.n, self.k);
        let size = self.size();
        let (il1, il2, ia) = (self.il1(), self.il2(), self.ia());
        let (y, l) = (self.y(z), self.lam(z));
        let j = self.fy(&y, l)?;
        let mut d = DMatrix::zeros(size - 1, size);
        let mut f1 = DVector::zeros(n);
        let mut f2 = DVector::zeros(n);
        self.sys.parameter_derivative(&y, l, 0, &mut f1);
        self.sys.parameter_derivative(&y, l, 1, &mut f2);
        if !(all_finite_v(&f1) && all_finite_v(&f2)) {
            return Err(self.err_nf("parameter derivative", l));
        }
        d.view_mut((0, 0), (n, n)).copy_from(&j);
        d.view_mut((0, n), (n, k)).copy_from(&self.w);
        d.view_mut((0, il1), (n, 1)).copy_from(&f1);
        d.view_mut((0, il2), (n, 1)).copy_from(&f2);
        d.view_mut((n, 0), (k, n)).copy_from(&self.v.transpose());
        // rows of F_y u for the eigenvector blocks
        let block =
            |u: &DVector<f64>, d: &mut DMatrix<f64>, row: usize| -> Result<(), ContinuationError> {
                let mut dj = DMatrix::zeros(n, n);
                self.sys.jacobian_derivative(&y, l, u, &mut dj);
                let mut p1 = DVector::zeros(n);
                let mut p2 = DVector::zeros(n);
                self.sys.parameter_jacobian_derivative(&y, l, 0, u, &mut p1);
                self.sys.parameter_jacobian_derivative(&y, l, 1, u, &mut p2);
                if !(all_finite_m(&dj) && all_finite_v(&p1) && all_finite_v(&p2)) {
                    return Err(self.err_nf("second derivative", l));
                }
                d.view_mut((row, 0), (n, n)).copy_from(&dj);
                d.view_mut((row, il1), (n, 1)).copy_from(&p1);
                d.view_mut((row, il2), (n, 1)).copy_from(&p2);
                Ok(())
            };
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let om = z[ia + 2 * n];
                let iw = ia + 2 * n;
                let id = DMatrix::<f64>::identity(n, n);
                let (r1, r2) = (n + k, 2 * n + k);
                block(&a, &mut d, r1)?;
                block(&b, &mut d, r2)?;
                d.view_mut((r1, ia), (n, n)).copy_from(&j);
                d.view_mut((r1, ia + n), (n, n)).copy_from(&(&id * om));
                d.view_mut((r1, iw), (n, 1)).copy_from(&b);
                d.view_mut((r2, ia), (n, n)).copy_from(&(&id * -om));
                d.view_mut((r2, ia + n), (n, n)).copy_from(&j);
                d.view_mut((r2, iw), (n, 1)).copy_from(&(-&a));
                d.view_mut((3 * n + k, ia), (1, n))
                    .copy_from(&self.c.transpose());
                d.view_mut((3 * n + k + 1, ia + n), (1, n))
                    .copy_from(&self.c.transpose());
            }
            CurveKind::Fold => {
                let vy = z.rows(ia, n).into_owned();
                let r1 = n + k;
                block(&vy, &mut d, r1)?;
                d.view_mut((r1, ia), (n, n)).copy_from(&j);
                d.view_mut((r1, ia + n), (n, k)).copy_from(&self.w);
                d.view_mut((r1 + n, ia), (k, n))
                    .copy_from(&self.v.transpose());
                d.view_mut((2 * (n + k), ia), (1, n + k))
                    .copy_from(&self.c.transpose());
            }
        }
        Ok(d)
    }

    /// Moves the normalisation to the point z (and carries the tangent t through the change of
    /// the eigenvector's phase): see the module docs.
    pub(super) fn rebase(&mut self, z: &mut DVector<f64>, t: &mut DVector<f64>) {
        let (n, k, ia) = (self.n, self.k, self.ia());
        match self.kind {
            CurveKind::Hopf => {
                let a = z.rows(ia, n).into_owned();
                let b = z.rows(ia + n, n).into_owned();
                let theta = 0.5 * (-2.0 * a.dot(&b)).atan2(a.dot(&a) - b.dot(&b));
                let (ct, st) = (theta.cos(), theta.sin());
                for v in [&mut *z, &mut *t] {
                    let a = v.rows(ia, n).into_owned();
                    let b = v.rows(ia + n, n).into_owned();
                    v.rows_mut(ia, n).copy_from(&(&a * ct - &b * st));
                    v.rows_mut(ia + n, n).copy_from(&(&a * st + &b * ct));
                }
                let a = z.rows(ia, n).into_owned();
                self.c = &a / a.dot(&a);
            }
            CurveKind::Fold => {
                let v = z.rows(ia, n + k).into_owned();
                self.c = &v / v.dot(&v);
            }
        }
    }

    /// Newton on (H(z) = 0, rᵀ z = rᵀ z_target) (the last row replaced by `row`).
    pub(super) fn correct(
        &self,
        z0: &DVector<f64>,
        row: &DVector<f64>,
        target: f64,
        tol: f64,
        max_iter: usize,
    ) -> Option<(DVector<f64>, usize)> {
        let size = self.size();
        let mut z = z0.clone();
        for it in 1..=max_iter {
            let h = self.residual(&z).ok()?;
            let d = self.jacobian(&z).ok()?;
            let mut a = DMatrix::zeros(size, size);
            a.view_mut((0, 0), (size - 1, size)).copy_from(&d);
            a.row_mut(size - 1).copy_from(&row.transpose());
            let mut rhs = DVector::zeros(size);
            rhs.rows_mut(0, size - 1).copy_from(&(-h));
            rhs[size - 1] = target - row.dot(&z);
            let dx = solve(a, &rhs)?;
            z += &dx;
            if dx.amax() <= tol * (1.0 + z.amax()) {
                let scale = 1.0 + d.amax() * (1.0 + z.amax());
                let mu_ok = k_ok(&z, self.n, self.k, scale);
                return mu_ok.then_some((z, it));
            }
        }
        None
    }

    /// Unit tangent at z oriented by `border` (tᵀ border > 0).
    pub(super) fn tangent(&self, z: &DVector<f64>, border: &DVector<f64>) -> Option<DVector<f64>> {
        let size = self.size();
        let d = self.jacobian(z).ok()?;
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, 0), (size - 1, size)).copy_from(&d);
        a.row_mut(size - 1).copy_from(&border.transpose());
        let mut e = DVector::zeros(size);
        e[size - 1] = 1.0;
        let t = solve(a, &e)?;
        let nt = t.norm();
        (nt > 0.0 && nt.is_finite()).then(|| t / nt)
    }

    /// The distance in (y, λ1, λ2) between two points.
    pub(super) fn distance(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        let n = self.n;
        let dy = (a.rows(0, n) - b.rows(0, n)).norm_squared();
        let d1 = a[self.il1()] - b[self.il1()];
        let d2 = a[self.il2()] - b[self.il2()];
        (dy + d1 * d1 + d2 * d2).sqrt()
    }
}
