//! Dormand–Prince 8(5,3): the explicit Runge–Kutta pair of Hairer's DOP853, with its
//! 7th-order dense output.
//!
//! Source of the tableau: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, section II.10, and the coefficients of Hairer's
//! Fortran code `dop853.f` (the same values as scipy's `dop853_coefficients.py`, from which
//! they were transcribed to full double precision).
//!
//! The system is integrated in first-order form `y = (q, q̇)`, `ẏ = (q̇, −M(q)⁻¹ N(q, q̇))`
//! with one small LU of the mass matrix per stage (12 stages per step, the 13th is the first
//! of the next step; 3 more when dense output is needed inside the step).
//!
//! Error estimate and step control as in Hairer's code and scipy: with `err5 = h Σ E5_j k_j`,
//! `err3 = h Σ E3_j k_j` scaled by `atol + rtol · max(|y|, |ŷ|)`,
//! `err = ‖err5‖² / √(N (‖err5‖² + 0.01 ‖err3‖²))` (sums of squares over the N components),
//! accept if err ≤ 1, and the next step is `h · min(10, max(0.2, 0.9 · err^(−1/8)))`
//! (no growth right after a rejection).

use crate::error::{AbbError, Result};
use crate::model::MechanicalSystem;

use super::driver::{Attempt, OneStep, initial_rhs};
use super::output::Stats;
use super::{SimOptions, rhs};

pub(crate) const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
pub(crate) const A: [[f64; 16]; 16] = [
    [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ],
    [
        0.05260015195876773,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.0197250569845379,
        0.0591751709536137,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
        0.0,
        0.0,
    ],
    [
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
        0.0,
    ],
];
/// The weights of the 8th-order solution: the first 12 entries of row 12 of [`A`] (stage 12
/// is evaluated at the 8th-order solution, first same as last).
pub(crate) const B: [f64; 12] = {
    let mut b = [0.0; 12];
    let mut j = 0;
    while j < 12 {
        b[j] = A[12][j];
        j += 1;
    }
    b
};
pub(crate) const E3: [f64; 13] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
    0.0,
];
pub(crate) const E5: [f64; 13] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
    0.0,
];
pub(crate) const D: [[f64; 16]; 4] = [
    [
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ],
    [
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ],
    [
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ],
    [
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ],
];

const N_STAGES: usize = 12;

/// The workspace of one DOP853 integration (the state, the stages, the dense output), driven
/// as a one-step method by the driver.
pub(crate) struct Work {
    n: usize,
    y: Vec<f64>,
    y1: Vec<f64>,
    k: Vec<f64>,
    tmp: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    f: [Vec<f64>; 7],
}

impl Work {
    pub(crate) fn new(d: usize) -> Self {
        let n = 2 * d;
        Work {
            n,
            y: vec![0.0; n],
            y1: vec![0.0; n],
            k: vec![0.0; 16 * n],
            tmp: vec![0.0; n],
            lu: vec![0.0; d * d],
            piv: vec![0; d],
            f: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Stage `s`: tmp = y + h Σ_{j<s} A[s][j] k_j, then k_s = f(t + C[s] h, tmp).
    #[inline]
    fn stage<S: MechanicalSystem>(&mut self, sys: &S, t: f64, h: f64, s: usize) -> bool {
        let n = self.n;
        let a = &A[s];
        for i in 0..n {
            let mut acc = 0.0;
            for j in 0..s {
                acc += a[j] * self.k[j * n + i];
            }
            self.tmp[i] = self.y[i] + h * acc;
        }
        let (_, rest) = self.k.split_at_mut(s * n);
        rhs(
            sys,
            t + C[s] * h,
            &self.tmp,
            &mut rest[..n],
            &mut self.lu,
            &mut self.piv,
        )
    }

    /// One step of size h from (t, y) with k_0 = f(t, y) in place; fills y1 and k_12 =
    /// f(t + h, y1). Returns the error norm (+∞ if a right-hand side failed).
    fn step<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        o: &SimOptions,
        st: &mut Stats,
    ) -> f64 {
        let n = self.n;
        for s in 1..N_STAGES {
            st.nfev += 1;
            st.nlu += 1;
            if !self.stage(sys, t, h, s) {
                return f64::INFINITY;
            }
        }
        for i in 0..n {
            let mut acc = 0.0;
            for j in 0..N_STAGES {
                acc += B[j] * self.k[j * n + i];
            }
            self.y1[i] = self.y[i] + h * acc;
        }
        st.nfev += 1;
        st.nlu += 1;
        let (_, rest) = self.k.split_at_mut(N_STAGES * n);
        if !rhs(
            sys,
            t + h,
            &self.y1,
            &mut rest[..n],
            &mut self.lu,
            &mut self.piv,
        ) {
            return f64::INFINITY;
        }
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..n {
            let (mut a5, mut a3) = (0.0, 0.0);
            for j in 0..N_STAGES {
                let kj = self.k[j * n + i];
                a5 += E5[j] * kj;
                a3 += E3[j] * kj;
            }
            let sc = o.atol + o.rtol * self.y[i].abs().max(self.y1[i].abs());
            e5 += (a5 / sc) * (a5 / sc);
            e3 += (a3 / sc) * (a3 / sc);
        }
        if e5 == 0.0 && e3 == 0.0 {
            return 0.0;
        }
        let err = h.abs() * e5 / ((e5 + 0.01 * e3) * n as f64).sqrt();
        if err.is_finite() { err } else { f64::INFINITY }
    }
}

impl OneStep for Work {
    const NAME: &'static str = "dop853";
    const ESTIMATOR_ORDER: f64 = 7.0;
    const ERR_EXPONENT: f64 = 1.0 / 8.0;
    const MAX_GROWTH: f64 = 10.0;

    fn start(&mut self, y0: &[f64], f0: &[f64]) {
        self.y.copy_from_slice(y0);
        self.k[..self.n].copy_from_slice(f0);
    }

    #[inline]
    fn attempt<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t: f64,
        _t1: f64,
        h: f64,
        _estimate: bool,
        o: &SimOptions,
        st: &mut Stats,
    ) -> Attempt {
        Attempt::Computed(self.step(sys, t, h, o, st))
    }

    /// The three extra stages and the coefficients F_0..F_6 of the dense output of the step
    /// just taken (y → y1 over h).
    fn prepare_dense<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        st: &mut Stats,
    ) -> Result<()> {
        let n = self.n;
        for s in 13..16 {
            st.nfev += 1;
            st.nlu += 1;
            if !self.stage(sys, t, h, s) {
                return Err(AbbError::Convergence {
                    t,
                    h,
                    iterations: 0,
                    residual: f64::NAN,
                    reason: "dop853: non-finite right-hand side in the dense output".into(),
                });
            }
        }
        for i in 0..n {
            let dy = self.y1[i] - self.y[i];
            let k0 = self.k[i];
            let k12 = self.k[12 * n + i];
            self.f[0][i] = dy;
            self.f[1][i] = h * k0 - dy;
            self.f[2][i] = 2.0 * dy - h * (k12 + k0);
            for r in 0..4 {
                let mut acc = 0.0;
                for j in 0..16 {
                    acc += D[r][j] * self.k[j * n + i];
                }
                self.f[3 + r][i] = h * acc;
            }
        }
        Ok(())
    }

    fn end_state(&self) -> &[f64] {
        &self.y1
    }

    /// The dense output at fraction x ∈ [0, 1] of the step.
    fn dense(&self, x: f64, _h: f64, out: &mut [f64]) {
        for i in 0..self.n {
            let mut v = 0.0;
            for r in (0..7).rev() {
                v += self.f[r][i];
                // alternate factors x, (1 − x), x, … starting from F_6
                v *= if (6 - r) % 2 == 0 { x } else { 1.0 - x };
            }
            out[i] = self.y[i] + v;
        }
    }

    /// y1 becomes the current state; k_12 = f(t + h, y1) becomes k_0 (first same as last).
    fn accept(&mut self, _h: f64) {
        let n = self.n;
        std::mem::swap(&mut self.y, &mut self.y1);
        self.k.copy_within(N_STAGES * n..(N_STAGES + 1) * n, 0);
    }

    fn set_state(&mut self, y: &[f64]) {
        self.y.copy_from_slice(y);
    }

    /// k_0 = f(t, y) on the system's new piece (the FSAL value belongs to the old one).
    fn restart<S: MechanicalSystem>(&mut self, sys: &S, t: f64, st: &mut Stats) -> Result<()> {
        let n = self.n;
        st.nfev += 1;
        st.nlu += 1;
        if rhs(
            sys,
            t,
            &self.y,
            &mut self.k[..n],
            &mut self.lu,
            &mut self.piv,
        ) {
            Ok(())
        } else {
            Err(AbbError::Convergence {
                t,
                h: 0.0,
                iterations: 0,
                residual: f64::NAN,
                reason: "dop853: non-finite right-hand side at a breakpoint".into(),
            })
        }
    }

    /// As for a finite estimate; +∞ (a failed right-hand side) halves the step.
    fn reject_factor(err: f64) -> f64 {
        if err.is_finite() {
            (0.9 * err.powf(-Self::ERR_EXPONENT)).clamp(0.2, 0.9)
        } else {
            0.5
        }
    }

    fn reject_reason(h_min: f64) -> String {
        format!(
            "dop853: the step size fell below min_step = {h_min:e} s (the residual field holds \
             the error estimate in the tolerance norm; inf when a right-hand side was not finite \
             or the estimate overflowed)"
        )
    }
}

/// DOP853 advanced one fixed step at a time (no error control), for benchmarks and order
/// studies. [`super::simulate`] is the user-facing entry point.
pub struct Stepper<S: MechanicalSystem> {
    sys: S,
    w: Work,
    o: SimOptions,
    t: f64,
    stats: Stats,
}

impl<S: MechanicalSystem> Stepper<S> {
    /// Start at t = 0 from `y0 = (q, q̇)` (2·ndof values).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] if `y0` has the wrong length or is not finite;
    /// [`AbbError::Convergence`] if the mass matrix is singular at y0.
    pub fn new(sys: S, y0: &[f64]) -> Result<Self> {
        let d = sys.ndof();
        let o = SimOptions::new(1.0);
        super::validate(&o, y0, d)?;
        let mut w = Work::new(d);
        let mut stats = Stats::default();
        let mut f0 = vec![0.0; 2 * d];
        initial_rhs(&sys, y0, &mut f0, &mut w.lu, &mut w.piv, &mut stats)?;
        w.start(y0, &f0);
        Ok(Stepper {
            sys,
            w,
            o,
            t: 0.0,
            stats,
        })
    }

    /// Advance by one step of size `h` (s); returns the error estimate of the step in the
    /// default tolerance norm (rtol 1e-8, atol 1e-10).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] for a non-positive h; [`AbbError::Convergence`] if a
    /// right-hand side is not finite (the state is unchanged).
    pub fn step(&mut self, h: f64) -> Result<f64> {
        if !(h.is_finite() && h > 0.0) {
            return Err(AbbError::option("h", h, "must be finite and > 0"));
        }
        let err = self.w.step(&self.sys, self.t, h, &self.o, &mut self.stats);
        if !err.is_finite() {
            return Err(AbbError::Convergence {
                t: self.t,
                h,
                iterations: 0,
                residual: err,
                reason: "dop853: non-finite right-hand side".into(),
            });
        }
        self.w.accept(h);
        self.t += h;
        self.stats.steps += 1;
        Ok(err)
    }

    /// Time reached, s.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// The state y = (q, q̇) at [`Stepper::t`].
    pub fn y(&self) -> &[f64] {
        &self.w.y
    }
    /// Work statistics so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}
