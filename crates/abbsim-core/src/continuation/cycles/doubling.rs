//! Branch switching at a period doubling: the branch of orbits of twice the period born where a
//! real Floquet multiplier of an orbit passes through −1.
//!
//! At a period doubling of the orbit y*(t) (period T, shift d) with Φ(T) v = −v, the orbits of
//! period 2T near it are y*(t) + a Φ(t) v + O(a²) at λ = λ* + O(a²) (for the map over 2T the
//! bifurcation is a pitchfork whose two halves, ±a, are the same orbit shifted by T). The first
//! orbit is that prediction at the amplitude a with max over the segment starts of
//! ‖a Φ(t_i) v‖∞ = `hopf_amplitude`, corrected by the pseudo-arclength Newton with the
//! prediction's direction (Φ(t_i) v per segment, 0 in T and λ) as the constraint, which keeps
//! the corrector off the base orbit traversed twice; it must then differ from its own state half
//! a period later, or the start collapsed onto the base orbit. The branch is followed away from
//! the period doubling.

#[allow(unused_imports)]
use super::*;

/// The branch of orbits of period 2T born at a period doubling of the orbit through `y0` of
/// period `period` = T at λ = `lambda` (module docs). `opts` are those of the doubled orbits:
/// their `shift` is the base orbit's doubled (the base orbit is integrated with half of it).
/// The base orbit is first corrected at fixed λ; its multiplier nearest −1 must be real and
/// within 0.05 of −1 (a located period doubling: the location leaves it within 1e-6 or so).
///
/// # Errors
/// [`ContinuationError::InvalidOption`] for bad options or input, a range that does not contain
/// λ, or a base orbit without a multiplier near −1 (`start`); [`ContinuationError::LocationFailed`]
/// if the base orbit or the first doubled orbit does not converge;
/// [`ContinuationError::CycleCollapsed`] if the first doubled orbit is the base orbit; the step
/// errors, [`ContinuationError::Cancelled`].
pub fn cycles_from_doubling<S: System + ?Sized>(
    sys: &S,
    y0: &DVector<f64>,
    period: f64,
    lambda: f64,
    range: (f64, f64),
    opts: &CycleBranchOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<CycleBranch, ContinuationError> {
    let n = check_orbit_start(
        sys,
        (y0, lambda),
        ("period", period),
        range,
        opts,
        "must contain the period doubling's parameter",
    )?;
    let mut base = opts.clone();
    base.shift = opts.shift.as_ref().map(|d| d * 0.5);
    // the base orbit at λ and the eigenvector of its multiplier −1
    let (y, v) = {
        let sh = Shooting::new(sys, &base, &mut *cancel);
        let m = sh.m;
        let mut x = DVector::zeros(sh.size());
        let mut y = y0.clone();
        for i in 0..m {
            x.rows_mut(i * n, n).copy_from(&y);
            y = sh.segment(&y, period, lambda, false)?.0;
        }
        let (it, il) = (sh.it(), sh.il());
        x[it] = period;
        x[il] = lambda;
        let x = fixed_parameter_newton(&sh, x, lambda, &base)?;
        let mono = sh.monodromy(&sh.eval(&x)?.phis);
        let rho = eigenvalues_of(&mono).map_err(ContinuationError::Eigen)?;
        let near = rho
            .iter()
            .min_by(|a, b| (**a + 1.0).norm().total_cmp(&(**b + 1.0).norm()))
            .copied()
            .unwrap_or(Complex::new(f64::NAN, 0.0));
        if !((near + 1.0).norm() <= 0.05 && near.im.abs() <= 1e-9 * near.norm().max(1.0)) {
            return Err(ContinuationError::option(
                "start",
                format!(
                    "lambda = {lambda} (the orbit's multiplier nearest -1 is {:.6}{:+.6}i)",
                    near.re, near.im
                ),
                "is not a period doubling: no real multiplier within 0.05 of -1",
            ));
        }
        // the null vector of Φ(T) + I: the right singular vector of its smallest singular value
        let shifted = &mono + DMatrix::<f64>::identity(n, n);
        let (s, _, vt) = svd(&shifted).ok_or(ContinuationError::Singular {
            what: "period-doubling eigenvector",
            lambda,
        })?;
        let k = (0..s.len())
            .min_by(|&a, &b| s[a].total_cmp(&s[b]))
            .unwrap_or(0);
        (sh.y(&x, 0), vt.row(k).transpose())
    };
    let sh = Shooting::new(sys, opts, cancel);
    let (m, size, il, it) = (sh.m, sh.size(), sh.il(), sh.it());
    let doubled = 2.0 * period;
    let mut starts = Vec::with_capacity(m);
    let mut shapes = Vec::with_capacity(m);
    let (mut yi, mut wi) = (y.clone(), v);
    for _ in 0..m {
        starts.push(yi.clone());
        shapes.push(wi.clone());
        let (end, phi, _) = sh.segment(&yi, doubled, lambda, true)?;
        wi = &phi * &wi;
        yi = end;
    }
    let peak = shapes.iter().map(|w| w.amax()).fold(0.0, f64::max);
    if !(peak.is_finite() && peak > 0.0) {
        return Err(ContinuationError::Singular {
            what: "period-doubling eigenvector",
            lambda,
        });
    }
    let a = opts.hopf_amplitude / peak;
    let mut x = DVector::zeros(size);
    let mut dx = DVector::zeros(size);
    for i in 0..m {
        x.rows_mut(i * n, n)
            .copy_from(&(&starts[i] + &shapes[i] * a));
        dx.rows_mut(i * n, n).copy_from(&shapes[i]);
    }
    x[it] = doubled;
    x[il] = lambda;
    let t0 = sh.wnormalize(dx).ok_or(ContinuationError::Singular {
        what: "period-doubling prediction",
        lambda,
    })?;
    let yhat = sh.y(&x, 0);
    let fhat = sh.phase_normal(&yhat, lambda)?;
    let c = t0.component_mul(&sh.weight);
    let cval = c.dot(&x);
    let iterations = opts.max_newton.saturating_mul(4);
    let Some((x1, ev, _)) = sh.correct(&x, &fhat, &yhat, &c, cval, opts.tol, iterations)? else {
        return Err(ContinuationError::LocationFailed {
            what: "doubled cycle at the period doubling",
            lambda,
            iterations,
            correction: sh.last_correction.get(),
        });
    };
    // a doubled orbit differs from itself half a period later (the base orbit does not)
    let l1 = sh.lambda(&x1);
    let start = sh.y(&x1, 0);
    let mut half = start.clone();
    for _ in 0..m {
        half = sh.segment(&half, sh.period(&x1) * 0.5, l1, false)?.0;
    }
    let gap = (half - &start - &sh.shift * 0.5).amax();
    if gap <= 1e-3 * opts.hopf_amplitude {
        return Err(ContinuationError::CycleCollapsed {
            lambda: l1,
            amplitude: gap,
        });
    }
    let first = sh.node(x1, &ev, &t0)?;
    let mut stats = (0, 0);
    let (nodes, special, stop) = sh.trace(first, range, opts, &mut stats)?;
    Ok(sh.branch(nodes, special, vec![stop], 0, stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The damped Mathieu–Duffing oscillator x'' + c x' + (δ + ε cos φ) x + β x³ = 0 with the
    /// forcing's phase φ' = ω as a coordinate: y = (x, v, φ), λ = δ.
    struct Mathieu {
        c: f64,
        eps: f64,
        beta: f64,
        omega: f64,
    }
    impl System for Mathieu {
        fn dim(&self) -> usize {
            3
        }
        fn residual(&self, y: &DVector<f64>, delta: f64, out: &mut DVector<f64>) {
            out[0] = y[1];
            out[1] =
                -self.c * y[1] - (delta + self.eps * y[2].cos()) * y[0] - self.beta * y[0].powi(3);
            out[2] = self.omega;
        }
        fn jacobian(&self, y: &DVector<f64>, delta: f64, out: &mut DMatrix<f64>) {
            out.fill(0.0);
            out[(0, 1)] = 1.0;
            out[(1, 0)] = -(delta + self.eps * y[2].cos()) - 3.0 * self.beta * y[0] * y[0];
            out[(1, 1)] = -self.c;
            out[(1, 2)] = self.eps * y[2].sin() * y[0];
        }
        fn parameter_derivative(&self, y: &DVector<f64>, _delta: f64, out: &mut DVector<f64>) {
            out[0] = 0.0;
            out[1] = -y[0];
            out[2] = 0.0;
        }
    }

    /// An independent integration: classical RK4 with `steps` steps over `t`.
    fn flow(sys: &Mathieu, y: &DVector<f64>, delta: f64, t: f64, steps: usize) -> DVector<f64> {
        let h = t / steps as f64;
        let mut y = y.clone();
        let f = |y: &DVector<f64>| {
            let mut o = DVector::zeros(3);
            sys.residual(y, delta, &mut o);
            o
        };
        for _ in 0..steps {
            let k1 = f(&y);
            let k2 = f(&(&y + &k1 * (h / 2.0)));
            let k3 = f(&(&y + &k2 * (h / 2.0)));
            let k4 = f(&(&y + &k3 * h));
            y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        y
    }

    fn opts(turns: f64) -> CycleBranchOptions {
        CycleBranchOptions {
            shift: Some(DVector::from_column_slice(&[0.0, 0.0, 2.0 * PI * turns])),
            section: Some(2),
            max_points: 60,
            max_step: 0.05,
            ..CycleBranchOptions::default()
        }
    }

    /// analytic and cross-method: the rest state of the damped Mathieu oscillator, followed as
    /// an orbit of the forcing's period T = 2π/ω, loses stability by period doubling at the
    /// edges of the first tongue, δ = ω²/4 ± s, s = sqrt(ε²/4 − c²ω²/4) to first order in ε
    /// (here 1 ± 0.0458; located 0.953865 and 1.045510, which a scipy monodromy at rtol 1e-12
    /// brackets likewise); from the upper one δ_PD the branch of period 2T has, by first-order
    /// averaging, x ≈ a cos(ωt/2 + ψ) with a² = (4/3β)(δ_PD − δ): checked to the averaging's
    /// O(ε) accuracy (5 %), its period exactly 2T (the section), and every orbit closes after
    /// 2T and not after T under an independent RK4 integration 20 times finer.
    #[test]
    fn analytic_mathieu_period_doubling_and_the_doubled_branch() {
        let sys = Mathieu {
            c: 0.02,
            eps: 0.1,
            beta: 1.0,
            omega: 2.0,
        };
        let t = 2.0 * PI / sys.omega;
        let rest = DVector::from_column_slice(&[0.0, 0.0, 0.0]);
        let trivial =
            cycles_from_orbit(&sys, &rest, t, 0.85, (0.85, 1.15), &opts(1.0), &mut || {
                false
            })
            .unwrap();
        let pds: Vec<_> = trivial
            .special_points
            .iter()
            .filter(|s| s.kind == CycleSpecialKind::PeriodDoubling)
            .collect();
        assert_eq!(pds.len(), 2, "{:?}", trivial.special_points);
        let s = (sys.eps * sys.eps / 4.0 - sys.c * sys.c * sys.omega * sys.omega / 4.0).sqrt();
        let (lo, hi) = (
            pds[0].orbit.lambda.min(pds[1].orbit.lambda),
            pds[0].orbit.lambda.max(pds[1].orbit.lambda),
        );
        assert!(
            (lo - (1.0 - s)).abs() <= 0.05 * s && (hi - (1.0 + s)).abs() <= 0.05 * s,
            "{lo} {hi} (s = {s})"
        );
        // every period matches the section's T exactly
        assert!(
            trivial
                .points
                .iter()
                .all(|p| (p.period - t).abs() <= 1e-9 * t)
        );
        let upper = pds.iter().find(|p| p.orbit.lambda == hi).unwrap();
        let br = cycles_from_doubling(
            &sys,
            &upper.orbit.states[0],
            upper.orbit.period,
            upper.orbit.lambda,
            (0.9, 1.15),
            &opts(2.0),
            &mut || false,
        )
        .unwrap();
        assert!(br.points.len() >= 10, "{:?}", br.stops);
        let mut checked = 0;
        for p in &br.points {
            assert!((p.period - 2.0 * t).abs() <= 1e-9 * t);
            let y0 = &p.states[0];
            let full = flow(&sys, y0, p.lambda, 2.0 * t, 12_000);
            let half = flow(&sys, y0, p.lambda, t, 6_000);
            let close = (full[0] - y0[0]).abs().max((full[1] - y0[1]).abs());
            let amp = p.states.iter().map(|s| s[0].abs()).fold(0.0, f64::max);
            let far = (half[0] - y0[0]).abs().max((half[1] - y0[1]).abs());
            assert!(
                close <= 1e-7 * (1.0 + amp),
                "closure {close} at delta {}",
                p.lambda
            );
            let predicted = (4.0 / (3.0 * sys.beta) * (hi - p.lambda)).max(0.0).sqrt();
            if predicted > 0.05 {
                // the amplitude from the orbit sampled finely
                let mut a = 0.0f64;
                let mut y = y0.clone();
                for _ in 0..400 {
                    y = flow(&sys, &y, p.lambda, 2.0 * t / 400.0, 30);
                    a = a.max(y[0].abs());
                }
                assert!(far >= 0.5 * a, "not doubled at delta {}", p.lambda);
                assert!(
                    (a - predicted).abs() <= 0.05 * predicted,
                    "a = {a}, averaging {predicted} at delta {}",
                    p.lambda
                );
                checked += 1;
            }
        }
        assert!(checked >= 5, "{checked}");
        // the doubled branch is born stable into the tongue (hardening: supercritical)
        assert!(br.points[1].lambda < hi && br.points[1].stable);
    }

    /// A start that is not a period doubling is refused, naming it.
    #[test]
    fn a_start_without_a_multiplier_near_minus_one_is_refused() {
        let sys = Mathieu {
            c: 0.02,
            eps: 0.1,
            beta: 1.0,
            omega: 2.0,
        };
        let rest = DVector::from_column_slice(&[0.0, 0.0, 0.0]);
        let err = cycles_from_doubling(&sys, &rest, PI, 0.7, (0.6, 0.8), &opts(2.0), &mut || false)
            .unwrap_err();
        assert!(err.to_string().contains("not a period doubling"), "{err}");
    }
}
