//! The shooting problem of one system: the periodic-orbit residual, its Jacobian by the monodromy matrix, the corrector and the Floquet multipliers.

#[allow(unused_imports)]
use super::*;

/// The shooting problem of one system.
pub(super) struct Shooting<'a, 'c, S: System + ?Sized> {
    pub(super) sys: &'a S,
    pub(super) n: usize,
    pub(super) m: usize,
    pub(super) steps: usize,
    pub(super) k: usize,
    pub(super) shift: DVector<f64>,
    /// The coordinate of a Poincaré-section phase condition, if any.
    pub(super) section: Option<usize>,
    /// Weights of the arclength inner product.
    pub(super) weight: DVector<f64>,
    /// The caller's cancel hook, polled before every RK4 step (so that no Newton iteration,
    /// location or evaluation runs on unchecked).
    pub(super) cancel: RefCell<&'c mut dyn FnMut() -> bool>,
    /// Max-norm of the last Newton correction of [`Shooting::correct`] (for error messages).
    pub(super) last_correction: Cell<f64>,
}

/// Residual, Jacobian and monodromy at one X.
pub(super) struct Eval {
    /// nm shooting residuals.
    pub(super) r: DVector<f64>,
    /// (nm) × (nm + 2) Jacobian of the shooting residuals.
    pub(super) d: DMatrix<f64>,
    /// Segment matrices Φ_i.
    pub(super) phis: Vec<DMatrix<f64>>,
}

/// A branch node: the solution, its unit tangent and its multipliers.
#[derive(Debug, Clone)]
pub(super) struct Node {
    pub(super) x: DVector<f64>,
    pub(super) t: DVector<f64>,
    /// Phase reference f̂ = F(y_0, λ) (row of the phase condition for the next step).
    pub(super) fhat: DVector<f64>,
    pub(super) floquet: Vec<Complex<f64>>,
    pub(super) trivial: Vec<usize>,
}

impl Node {
    pub(super) fn nontrivial(&self) -> impl Iterator<Item = &Complex<f64>> {
        self.floquet
            .iter()
            .enumerate()
            .filter(|(i, _)| !self.trivial.contains(i))
            .map(|(_, m)| m)
    }
    pub(super) fn unstable(&self) -> usize {
        self.nontrivial().filter(|m| m.norm() > 1.0).count()
    }
    pub(super) fn real_below_minus_one(&self) -> usize {
        self.nontrivial()
            .filter(|m| m.im == 0.0 && m.re < -1.0)
            .count()
    }
    pub(super) fn real_outside(&self) -> usize {
        self.nontrivial()
            .filter(|m| m.im == 0.0 && m.norm() > 1.0)
            .count()
    }
    /// Non-real multipliers outside the unit circle, those within 1e-3 of 1 left out (the
    /// trivial multiplier's partner near a fold of cycles, where the two split as 1 ± iε).
    pub(super) fn complex_outside(&self) -> usize {
        self.nontrivial()
            .filter(|m| m.im != 0.0 && m.norm() > 1.0 && (*m - 1.0).norm() > 1e-3)
            .count()
    }
    /// The period-doubling test function Π (μ + 1)/(|μ| + 1) over the non-trivial multipliers:
    /// real (they come in conjugate pairs, each pair contributing |μ + 1|² > 0), of modulus at
    /// most 1, smooth in λ, and changing sign exactly where a real multiplier passes through −1
    /// — also where that multiplier was one of a complex pair at the previous point (a pair that
    /// meets on the negative real axis and splits, as in the tongues of parametric resonance),
    /// where "−μ − 1 of the real multiplier nearest −1" has no value at one end.
    pub(super) fn pd_function(&self) -> Option<f64> {
        let p = self.nontrivial().fold(Complex::new(1.0, 0.0), |acc, m| {
            acc * (*m + 1.0) / (m.norm() + 1.0)
        });
        p.re.is_finite().then_some(p.re)
    }
    /// |μ| − 1 of the non-real multiplier nearest the unit circle (or `None`).
    pub(super) fn torus_function(&self) -> Option<f64> {
        self.nontrivial()
            .filter(|m| m.im != 0.0 && (*m - 1.0).norm() > 1e-3)
            .map(|m| m.norm() - 1.0)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
    }
}

/// Solves a square system; with `k` > 0 in the least-squares sense with the k smallest singular
/// values dropped.
pub(super) fn solve_k(a: DMatrix<f64>, b: &DVector<f64>, k: usize) -> Option<DVector<f64>> {
    if k == 0 {
        return solve(a, b);
    }
    let (s, u, vt) = svd(&a)?;
    let nn = s.len();
    let mut x = DVector::zeros(nn);
    for i in 0..nn.saturating_sub(k) {
        if s[i] <= 0.0 {
            continue;
        }
        let c = u.column(i).dot(b) / s[i];
        x += vt.row(i).transpose() * c;
    }
    all_finite_v(&x).then_some(x)
}

impl<'a, 'c, S: System + ?Sized> Shooting<'a, 'c, S> {
    pub(super) fn new(
        sys: &'a S,
        opts: &CycleBranchOptions,
        cancel: &'c mut dyn FnMut() -> bool,
    ) -> Self {
        let n = sys.dim();
        let m = opts.segments;
        let size = n * m + 2;
        let mut weight = DVector::from_element(size, 1.0 / m as f64);
        weight[size - 2] = 1.0;
        weight[size - 1] = 1.0;
        Self {
            sys,
            n,
            m,
            steps: opts.steps_per_segment,
            k: opts.structural_zeros,
            shift: opts.shift.clone().unwrap_or_else(|| DVector::zeros(n)),
            section: opts.section,
            weight,
            cancel: RefCell::new(cancel),
            last_correction: Cell::new(f64::NAN),
        }
    }

    /// [`ContinuationError::Cancelled`] if the cancel hook says so.
    pub(super) fn check(&self) -> Result<(), ContinuationError> {
        if (self.cancel.borrow_mut())() {
            Err(ContinuationError::Cancelled)
        } else {
            Ok(())
        }
    }

    pub(super) fn size(&self) -> usize {
        self.n * self.m + 2
    }
    pub(super) fn it(&self) -> usize {
        self.n * self.m
    }
    pub(super) fn il(&self) -> usize {
        self.n * self.m + 1
    }
    pub(super) fn lambda(&self, x: &DVector<f64>) -> f64 {
        x[self.il()]
    }
    pub(super) fn period(&self, x: &DVector<f64>) -> f64 {
        x[self.it()]
    }
    pub(super) fn y(&self, x: &DVector<f64>, i: usize) -> DVector<f64> {
        x.rows(i * self.n, self.n).into_owned()
    }
    pub(super) fn wdot(&self, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        a.iter()
            .zip(b.iter())
            .zip(self.weight.iter())
            .map(|((x, y), w)| x * y * w)
            .sum()
    }
    pub(super) fn wnormalize(&self, t: DVector<f64>) -> Option<DVector<f64>> {
        let nrm = self.wdot(&t, &t).sqrt();
        (nrm.is_finite() && nrm > 0.0).then(|| t / nrm)
    }

    pub(super) fn f(
        &self,
        y: &DVector<f64>,
        lambda: f64,
    ) -> Result<DVector<f64>, ContinuationError> {
        let mut out = DVector::zeros(self.n);
        self.sys.residual(y, lambda, &mut out);
        if all_finite_v(&out) {
            Ok(out)
        } else {
            Err(ContinuationError::NonFinite {
                what: "residual on the cycle",
                lambda,
            })
        }
    }

    /// The normal of the phase condition at ŷ_0: F(ŷ_0, λ), or the unit vector of the section's
    /// coordinate.
    pub(super) fn phase_normal(
        &self,
        y0: &DVector<f64>,
        lambda: f64,
    ) -> Result<DVector<f64>, ContinuationError> {
        match self.section {
            Some(j) => {
                let mut e = DVector::zeros(self.n);
                e[j] = 1.0;
                Ok(e)
            }
            None => self.f(y0, lambda),
        }
    }

    /// One segment by RK4: the end state, and with `variations` Φ and w = ∂φ/∂T.
    pub(super) fn segment(
        &self,
        y0: &DVector<f64>,
        period: f64,
        lambda: f64,
        variations: bool,
    ) -> Result<(DVector<f64>, DMatrix<f64>, DVector<f64>), ContinuationError> {
        let n = self.n;
        let h = 1.0 / (self.m as f64 * self.steps as f64);
        let mut y = y0.clone();
        let cols = if variations { n + 1 } else { 0 };
        // P = [Φ | w]
        let mut p = DMatrix::<f64>::zeros(n, cols);
        if variations {
            p.view_mut((0, 0), (n, n))
                .copy_from(&DMatrix::identity(n, n));
        }
        let mut f = DVector::zeros(n);
        let mut j = DMatrix::zeros(n, n);
        let mut rhs = |y: &DVector<f64>,
                       p: &DMatrix<f64>|
         -> Result<(DVector<f64>, DMatrix<f64>), ContinuationError> {
            self.sys.residual(y, lambda, &mut f);
            if !all_finite_v(&f) {
                return Err(ContinuationError::NonFinite {
                    what: "residual on the cycle",
                    lambda,
                });
            }
            if !variations {
                return Ok((&f * period, DMatrix::zeros(n, 0)));
            }
            self.sys.jacobian(y, lambda, &mut j);
            if !all_finite_m(&j) {
                return Err(ContinuationError::NonFinite {
                    what: "jacobian on the cycle",
                    lambda,
                });
            }
            let mut dp = &j * p * period;
            for i in 0..n {
                dp[(i, n)] += f[i];
            }
            Ok((&f * period, dp))
        };
        for _ in 0..self.steps {
            self.check()?;
            let (k1, p1) = rhs(&y, &p)?;
            let (k2, p2) = rhs(&(&y + &k1 * (h / 2.0)), &(&p + &p1 * (h / 2.0)))?;
            let (k3, p3) = rhs(&(&y + &k2 * (h / 2.0)), &(&p + &p2 * (h / 2.0)))?;
            let (k4, p4) = rhs(&(&y + &k3 * h), &(&p + &p3 * h))?;
            y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            if variations {
                p += (p1 + p2 * 2.0 + p3 * 2.0 + p4) * (h / 6.0);
            }
        }
        if !variations {
            return Ok((y, DMatrix::zeros(0, 0), DVector::zeros(0)));
        }
        let phi = p.view((0, 0), (n, n)).into_owned();
        let w = p.column(n).into_owned();
        Ok((y, phi, w))
    }

    /// Shooting residuals and their Jacobian at X.
    pub(super) fn eval(&self, x: &DVector<f64>) -> Result<Eval, ContinuationError> {
        let (n, m) = (self.n, self.m);
        let (period, lambda) = (self.period(x), self.lambda(x));
        let nm = n * m;
        let mut r = DVector::zeros(nm);
        let mut d = DMatrix::zeros(nm, nm + 2);
        let mut phis = Vec::with_capacity(m);
        let hl = f64::EPSILON.cbrt() * (1.0 + lambda.abs());
        for i in 0..m {
            let yi = self.y(x, i);
            let (end, phi, w) = self.segment(&yi, period, lambda, true)?;
            let (ep, _, _) = self.segment(&yi, period, lambda + hl, false)?;
            let (em, _, _) = self.segment(&yi, period, lambda - hl, false)?;
            let next = (i + 1) % m;
            let mut ri = end - self.y(x, next);
            if i == m - 1 {
                ri -= &self.shift;
            }
            r.rows_mut(i * n, n).copy_from(&ri);
            let mut blk = d.view_mut((i * n, i * n), (n, n));
            blk += &phi;
            let mut blk = d.view_mut((i * n, next * n), (n, n));
            blk -= DMatrix::<f64>::identity(n, n);
            d.view_mut((i * n, nm), (n, 1)).copy_from(&w);
            d.view_mut((i * n, nm + 1), (n, 1))
                .copy_from(&((ep - em) / (2.0 * hl)));
            phis.push(phi);
        }
        Ok(Eval { r, d, phis })
    }

    /// The full square system [shooting; phase; constraint] at X: (matrix, residual).
    pub(super) fn system(
        &self,
        ev: &Eval,
        x: &DVector<f64>,
        fhat: &DVector<f64>,
        yhat: &DVector<f64>,
        c: &DVector<f64>,
        cval: f64,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let (n, nm, size) = (self.n, self.it(), self.size());
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, 0), (nm, size)).copy_from(&ev.d);
        a.view_mut((nm, 0), (1, n)).copy_from(&fhat.transpose());
        a.row_mut(nm + 1).copy_from(&c.transpose());
        let mut g = DVector::zeros(size);
        g.rows_mut(0, nm).copy_from(&ev.r);
        g[nm] = fhat.dot(&(self.y(x, 0) - yhat));
        g[nm + 1] = c.dot(x) - cval;
        (a, g)
    }

    /// Newton on the system with the constraint row cᵀX = cval, phase through (ŷ_0, f̂).
    /// Returns (X, evaluation at X, iterations) or `None`.
    pub(super) fn correct(
        &self,
        x0: &DVector<f64>,
        fhat: &DVector<f64>,
        yhat: &DVector<f64>,
        c: &DVector<f64>,
        cval: f64,
        tol: f64,
        max_iter: usize,
    ) -> Result<Option<(DVector<f64>, Eval, usize)>, ContinuationError> {
        let mut x = x0.clone();
        let it_t = self.it();
        for it in 1..=max_iter {
            let ev = match self.eval(&x) {
                Ok(ev) => ev,
                Err(ContinuationError::NonFinite { .. }) => return Ok(None),
                Err(e) => return Err(e),
            };
            let (a, g) = self.system(&ev, &x, fhat, yhat, c, cval);
            let Some(dx) = solve_k(a, &(-g), self.k) else {
                return Ok(None);
            };
            x += &dx;
            self.last_correction.set(dx.amax());
            if !(x[it_t].is_finite() && x[it_t] > 0.0) {
                return Ok(None);
            }
            if dx.amax() <= tol * (1.0 + x.amax()) {
                let ev = match self.eval(&x) {
                    Ok(ev) => ev,
                    Err(ContinuationError::NonFinite { .. }) => return Ok(None),
                    Err(e) => return Err(e),
                };
                let scale = 1.0 + x.amax();
                if ev.r.amax() > 1e-7 * scale {
                    return Ok(None);
                }
                return Ok(Some((x, ev, it)));
            }
        }
        Ok(None)
    }

    /// The node at a corrected X: tangent oriented by `prev` (weighted), multipliers.
    pub(super) fn node(
        &self,
        x: DVector<f64>,
        ev: &Eval,
        prev: &DVector<f64>,
    ) -> Result<Node, ContinuationError> {
        let (nm, size) = (self.it(), self.size());
        let lambda = self.lambda(&x);
        let y0 = self.y(&x, 0);
        let fhat = self.phase_normal(&y0, lambda)?;
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, 0), (nm, size)).copy_from(&ev.d);
        a.view_mut((nm, 0), (1, self.n))
            .copy_from(&fhat.transpose());
        let wp = prev.component_mul(&self.weight);
        a.row_mut(nm + 1).copy_from(&wp.transpose());
        let mut e = DVector::zeros(size);
        e[size - 1] = 1.0;
        let t = solve_k(a, &e, self.k)
            .and_then(|t| self.wnormalize(t))
            .ok_or(ContinuationError::Singular {
                what: "augmented shooting Jacobian",
                lambda,
            })?;
        let t = if self.wdot(&t, prev) < 0.0 { -t } else { t };
        let (floquet, trivial) = self.multipliers(&ev.phis)?;
        Ok(Node {
            x,
            t,
            fhat,
            floquet,
            trivial,
        })
    }

    /// The monodromy matrix Φ_{m−1}···Φ_0 of the segment matrices.
    pub(super) fn monodromy(&self, phis: &[DMatrix<f64>]) -> DMatrix<f64> {
        let mut mono = DMatrix::<f64>::identity(self.n, self.n);
        for phi in phis {
            mono = phi * mono;
        }
        mono
    }

    pub(super) fn multipliers(
        &self,
        phis: &[DMatrix<f64>],
    ) -> Result<(Vec<Complex<f64>>, Vec<usize>), ContinuationError> {
        let n = self.n;
        let mut floquet =
            eigenvalues_of(&self.monodromy(phis)).map_err(ContinuationError::Eigen)?;
        floquet.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        let mut order: Vec<usize> = (0..floquet.len()).collect();
        order.sort_by(|&a, &b| {
            (floquet[a] - 1.0)
                .norm()
                .total_cmp(&(floquet[b] - 1.0).norm())
        });
        order.truncate((1 + self.k).min(n));
        Ok((floquet, order))
    }

    pub(super) fn point(&self, nd: &Node) -> CyclePoint {
        CyclePoint {
            lambda: self.lambda(&nd.x),
            period: self.period(&nd.x),
            states: (0..self.m).map(|i| self.y(&nd.x, i)).collect(),
            floquet: nd.floquet.clone(),
            trivial: nd.trivial.clone(),
            unstable: nd.unstable(),
            stable: nd.unstable() == 0,
        }
    }

    /// Max-norm distance between the segment starts (with the shift removed from y_0).
    pub(super) fn amplitude(&self, x: &DVector<f64>) -> f64 {
        let y0 = self.y(x, 0);
        (1..self.m)
            .map(|i| (self.y(x, i) - &y0).amax())
            .fold(0.0, f64::max)
            .max(if self.m == 1 {
                f64::INFINITY
            } else {
                self.shift.amax()
            })
    }

    /// A corrected point on the secant from `cur` at arclength σ along its tangent.
    pub(super) fn at_arclength(
        &self,
        cur: &Node,
        sigma: f64,
        opts: &CycleBranchOptions,
    ) -> Result<Option<Node>, ContinuationError> {
        let pred = &cur.x + &cur.t * sigma;
        let c = cur.t.component_mul(&self.weight);
        let cval = c.dot(&pred);
        let yhat = self.y(&cur.x, 0);
        match self.correct(
            &pred,
            &cur.fhat,
            &yhat,
            &c,
            cval,
            opts.tol,
            opts.max_newton.saturating_mul(2),
        )? {
            Some((x, ev, _)) => Ok(Some(self.node(x, &ev, &cur.t)?)),
            None => Ok(None),
        }
    }

    /// Locates the zero of `g` between `cur` (σ = 0) and `next` (σ = h).
    pub(super) fn locate(
        &self,
        cur: &Node,
        next: &Node,
        h: f64,
        g: &dyn Fn(&Node) -> Option<f64>,
        opts: &CycleBranchOptions,
    ) -> Result<(Node, bool), ContinuationError> {
        let (mut a, mut b) = (0.0, h);
        let (Some(mut ga), Some(mut gb)) = (g(cur), g(next)) else {
            return Ok((next.clone(), false));
        };
        let (mut la, mut lb) = (self.lambda(&cur.x), self.lambda(&next.x));
        let mut best = next.clone();
        let mut side = 0i8;
        for _ in 0..opts.max_location_iterations {
            if (la - lb).abs() <= 1e-10 * (1.0 + la.abs()) {
                return Ok((best, true));
            }
            let s = if ga != gb {
                (a * gb - b * ga) / (gb - ga)
            } else {
                0.5 * (a + b)
            };
            let s = if s > a.min(b) && s < a.max(b) {
                s
            } else {
                0.5 * (a + b)
            };
            let Some(nd) = self.at_arclength(cur, s, opts)? else {
                return Ok((best, false));
            };
            let Some(gs) = g(&nd) else {
                return Ok((best, false));
            };
            let ls = self.lambda(&nd.x);
            best = nd;
            if gs == 0.0 {
                return Ok((best, true));
            }
            if (gs > 0.0) == (ga > 0.0) {
                a = s;
                ga = gs;
                la = ls;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            } else {
                b = s;
                gb = gs;
                lb = ls;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
        }
        Ok((best, (la - lb).abs() <= 1e-10 * (1.0 + la.abs())))
    }

    /// Special points between consecutive nodes.
    pub(super) fn detect(
        &self,
        cur: &Node,
        next: &Node,
        h: f64,
        after: usize,
        opts: &CycleBranchOptions,
    ) -> Result<Vec<CycleSpecialPoint>, ContinuationError> {
        let mut out: Vec<(CycleSpecialKind, Node, bool)> = Vec::new();
        if !opts.detect {
            return Ok(Vec::new());
        }
        let il = self.il();
        if cur.t[il] * next.t[il] < 0.0 {
            let (nd, ok) = self.locate(cur, next, h, &|nd: &Node| Some(nd.t[il]), opts)?;
            out.push((CycleSpecialKind::Fold, nd, ok));
        }
        if (cur.real_below_minus_one() + next.real_below_minus_one()) % 2 == 1 {
            let (nd, ok) = self.locate(cur, next, h, &|nd: &Node| nd.pd_function(), opts)?;
            out.push((CycleSpecialKind::PeriodDoubling, nd, ok));
        }
        let (ca, cb) = (cur.complex_outside(), next.complex_outside());
        if ca != cb && cur.real_outside() == next.real_outside() {
            let (nd, ok) = self.locate(cur, next, h, &|nd: &Node| nd.torus_function(), opts)?;
            out.push((CycleSpecialKind::Torus, nd, ok));
        }
        Ok(out
            .into_iter()
            .map(|(kind, nd, located)| CycleSpecialPoint {
                kind,
                orbit: self.point(&nd),
                after,
                located,
            })
            .collect())
    }

    /// One direction from `first` along `first.t`.
    pub(super) fn trace(
        &self,
        first: Node,
        range: (f64, f64),
        opts: &CycleBranchOptions,
        stats: &mut (usize, usize),
    ) -> Result<(Vec<Node>, Vec<CycleSpecialPoint>, CycleStop), ContinuationError> {
        let (lo, hi) = range;
        let cos_max = opts.max_turn.cos();
        let il = self.il();
        let mut h = opts.step;
        let mut failures = 0usize;
        let mut special = Vec::new();
        let mut nodes = vec![first];
        let amp0 = self.amplitude(&nodes[0].x);
        for _ in 0..opts
            .max_points
            .saturating_add(opts.max_failures)
            .saturating_add(1)
        {
            if nodes.len() >= opts.max_points {
                return Ok((nodes, special, CycleStop::MaxPoints));
            }
            self.check()?;
            let cur = &nodes[nodes.len() - 1];
            let lambda_cur = self.lambda(&cur.x);
            let mut accepted = None;
            if let Some(nd) = self.at_arclength(cur, h, opts)? {
                let cos = self.wdot(&nd.t, &cur.t);
                let tiny = self.amplitude(&nd.x) <= 1e-9 * (1.0 + nd.x.amax());
                if cos >= cos_max || tiny {
                    accepted = Some(nd);
                }
            }
            let Some(nd) = accepted else {
                failures += 1;
                stats.0 += 1;
                if failures > opts.max_failures {
                    return Err(ContinuationError::TooManyFailures {
                        lambda: lambda_cur,
                        failures,
                    });
                }
                h *= 0.5;
                if h < opts.min_step {
                    return Err(ContinuationError::StepTooSmall {
                        lambda: lambda_cur,
                        step: h,
                        min_step: opts.min_step,
                        failures,
                    });
                }
                continue;
            };
            stats.1 += 1;
            let after = nodes.len() - 1;
            let lambda = self.lambda(&nd.x);
            if lambda < lo || lambda > hi {
                let bound = if lambda < lo { lo } else { hi };
                if lambda_cur == bound {
                    return Ok((nodes, special, CycleStop::ParameterBound(bound)));
                }
                let frac = (bound - lambda_cur) / (lambda - lambda_cur);
                let mut xg = &cur.x + (&nd.x - &cur.x) * frac;
                xg[il] = bound;
                let mut c = DVector::zeros(self.size());
                c[il] = 1.0;
                let yhat = self.y(&cur.x, 0);
                if let Some((xb, ev, _)) = self.correct(
                    &xg,
                    &cur.fhat,
                    &yhat,
                    &c,
                    bound,
                    opts.tol,
                    opts.max_newton.saturating_mul(2),
                )? {
                    let nb = self.node(xb, &ev, &cur.t)?;
                    let hb = (&nb.x - &cur.x).component_mul(&self.weight).dot(&cur.t);
                    special.extend(self.detect(cur, &nb, hb, after, opts)?);
                    nodes.push(nb);
                }
                return Ok((nodes, special, CycleStop::ParameterBound(bound)));
            }
            special.extend(self.detect(cur, &nd, h, after, opts)?);
            let collapsed = self.amplitude(&nd.x) <= 1e-6 * amp0.min(1.0);
            let long = self.period(&nd.x) > opts.max_period;
            nodes.push(nd);
            if collapsed {
                return Ok((nodes, special, CycleStop::Collapsed));
            }
            if long {
                return Ok((nodes, special, CycleStop::PeriodBound));
            }
            h = (h * opts.grow).min(opts.max_step);
        }
        Ok((nodes, special, CycleStop::MaxPoints))
    }

    pub(super) fn branch(
        &self,
        nodes: Vec<Node>,
        special: Vec<CycleSpecialPoint>,
        stops: Vec<CycleStop>,
        start: usize,
        stats: (usize, usize),
    ) -> CycleBranch {
        CycleBranch {
            points: nodes.iter().map(|nd| self.point(nd)).collect(),
            special_points: special,
            stops,
            start,
            rejected_steps: stats.0,
            newton_iterations: stats.1,
        }
    }
}
