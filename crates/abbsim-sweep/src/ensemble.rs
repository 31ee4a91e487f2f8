//! Ensembles: many nonlinear simulations in parallel, each reduced to a summary.
//!
//! [`run`] integrates members `0 .. k` (each a parameter set and an initial state) with
//! [`abbsim_core::integrate::simulate_with_cancel`], on a local rayon pool of the caller's size,
//! in the chunks of [`crate::fill::run_chunked`] (order-preserving: the result is bit-for-bit
//! the same for any thread count; the hook runs between chunks for progress and cancellation).
//! Each run is recorded only at `samples` equally spaced times `t_j = t_end · j / (samples − 1)`
//! (plus the optional `store_times`) and reduced at once to a [`Summary`]; only summaries (and
//! the trajectories at `store_times`, if asked) are kept, so memory is
//! [`bytes_per_member`] × k, checked against [`MAX_ENSEMBLE_BYTES`] before anything runs.
//! A member whose run fails (an invalid start, a convergence failure, the step cap) is
//! [`Outcome::Failed`] with its error text, never an abort.
//!
//! [`basin`] is the ensemble over a grid of two initial coordinates ([`StartCoord`]) around a
//! base start, generated member by member (no array of starts is built).
//!
//! # Classification (all thresholds in [`Criteria`])
//! Everything is asked of the member's model: its first race's node (the paper's centroid (x,
//! y); r = |(u, v)| of its translation), its scales (M, R, ω0 of a built-in rotor) and its
//! balanced state's resultants. Write ω_s for the rate scale (ω, or ω0 when ω = 0), ℓ = max(ε,
//! 10⁻³ R) for the length scale (ε = |static imbalance at that node| / M),
//! and let the *late window* be the samples with `t ≥ (1 − late_fraction) · t_end`.
//! A sample is *quiet* when every ball rate |φ̇_i| ≤ `rate_tol` · ω_s, the centroid speed
//! |(ẋ, ẏ)| ≤ `rate_tol` · ω_s · ℓ, every other translation rate ≤ `rate_tol` · ω_s · ℓ and every
//! other rotor rate (tilts α̇, β̇, in rad/s) ≤ `rate_tol` · ω_s · ℓ/R. The member has *settled* when every sample of the late window is
//! quiet; its settling time is the first sample time from which all later samples are quiet
//! (NaN if it has not settled).
//! * `circulating`: some ball's mean rate over the late window,
//!   (φ_i(t_end) − φ_i(t_late)) / (t_end − t_late), is at least `circulating_tol` · ω_s in
//!   magnitude (the balls lag the rotor).
//! * `balanced`: at t_end, r ≤ `r_tol` · ℓ, the balls' misfit to the balanced state's
//!   resultants Σ_k |m R Σ_i e^{iφ_i} − P_k*| ≤ `imbalance_tol` · Σ n m R
//!   ([`Model::ball_misfit`]; for one race |Σ m R e^{iφ_i} + M ε e^{iβ}|, whatever the imbalance
//!   phase β), and every ball rate in the late window is at most `rate_tol` · ω_s.
//! * `unbalanced`: settled, and not balanced.
//! * `other`: none of these (still moving at t_end, e.g. t_end too short).
//! * `failed`: the run did not reach t_end.
//!
//! Checked in the order failed, circulating, balanced, unbalanced, other. `t_end` must cover
//! the transient (a few seconds for the paper's rotor): in a short run the balls still sweep
//! round the race and the late window calls that circulating.
//!
//! ```
//! use abbsim_core::{Param, Params, integrate::{Method, SimOptions}};
//! use abbsim_sweep::ensemble::{self, EnsembleOptions, Outcome};
//! let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
//! let mut sim = SimOptions::new(0.01);
//! sim.method = Method::Dop853;
//! let o = EnsembleOptions::new(sim);
//! let starts = vec![abbsim_core::paper_initial_state(&abbsim_core::Model::new(&p)); 3].concat();
//! let e = ensemble::run_list(&[p], Some(&starts), 3, &o, &mut |_, _| false).unwrap();
//! assert_eq!(e.len(), 3);
//! // 10 ms is too short: the balls still sweep round the race in the late window
//! assert_eq!(e.outcome[0], Outcome::Circulating);
//! assert!(e.peak_r[0] >= 1e-3 && e.settle_time[0].is_nan());
//! ```

use abbsim_core::integrate::{SimOptions, paper_initial_state, simulate_with_cancel};
use abbsim_core::{AbbError, Model, Params, Result};

use crate::fill::{FillOptions, run_chunked};

/// Outcome of one member. Codes (`as u8`) are fixed: 0 balanced, 1 unbalanced, 2 circulating,
/// 3 other, 4 failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Outcome {
    /// Rotor centred and the balls cancel the imbalance, at rest in the rotor frame.
    Balanced = 0,
    /// Settled (every rate small), but not balanced.
    Unbalanced = 1,
    /// The balls lag the rotor: a mean ball rate in the late window.
    Circulating = 2,
    /// Still moving at t_end, not circulating.
    Other = 3,
    /// The run failed; the error text is kept.
    Failed = 4,
}

impl Outcome {
    /// All outcomes in code order.
    pub const ALL: [Outcome; 5] = [
        Outcome::Balanced,
        Outcome::Unbalanced,
        Outcome::Circulating,
        Outcome::Other,
        Outcome::Failed,
    ];
    /// `"balanced"`, `"unbalanced"`, `"circulating"`, `"other"` or `"failed"`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Balanced => "balanced",
            Outcome::Unbalanced => "unbalanced",
            Outcome::Circulating => "circulating",
            Outcome::Other => "other",
            Outcome::Failed => "failed",
        }
    }
    /// The numeric code.
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// Thresholds of the classification (see the module docs). All dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// Balanced: r(t_end) ≤ r_tol · ℓ (default 0.1).
    pub r_tol: f64,
    /// Balanced: the balls' misfit to the balanced resultants ≤ imbalance_tol · Σ n m R
    /// (default 0.05; see the module docs).
    pub imbalance_tol: f64,
    /// Quiet sample: rates below rate_tol times their scale (default 1e-3).
    pub rate_tol: f64,
    /// Circulating: |mean ball rate over the late window| ≥ circulating_tol · ω_s (default 0.01).
    pub circulating_tol: f64,
    /// Fraction of [0, t_end] at its end that forms the late window, in (0, 1] (default 0.25).
    pub late_fraction: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            r_tol: 0.1,
            imbalance_tol: 0.05,
            rate_tol: 1e-3,
            circulating_tol: 0.01,
            late_fraction: 0.25,
        }
    }
}

/// Options of an ensemble.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleOptions {
    /// Integration options of every member (`t_end`, method, tolerances, steps). Its `y0` and
    /// `t_eval` are ignored: starts come from the members, outputs from `samples`.
    pub sim: SimOptions,
    /// Equally spaced sample times over [0, t_end] for the summary (peaks, settling), at least
    /// 2 and at most [`MAX_SAMPLES`] (default 1001).
    pub samples: usize,
    /// Times (s, strictly increasing in [0, t_end]) at which each member's state is stored;
    /// empty (the default) stores no trajectory.
    pub store_times: Vec<f64>,
    /// Classification thresholds.
    pub criteria: Criteria,
    /// Threads and chunking (as for a stability map).
    pub fill: FillOptions,
}

/// Largest number of summary samples per member.
pub const MAX_SAMPLES: usize = 100_000;

/// Largest memory, in bytes, that the summaries and stored trajectories of one ensemble may
/// take (1 GiB): larger requests are refused before anything runs.
pub const MAX_ENSEMBLE_BYTES: usize = 1 << 30;

/// Longest error text kept per failed member, in bytes (longer ones are cut).
pub const MAX_ERROR_BYTES: usize = 512;

impl EnsembleOptions {
    /// Defaults around these integration options: 1001 samples, no stored trajectory,
    /// default criteria, all cores.
    pub fn new(sim: SimOptions) -> Self {
        EnsembleOptions {
            sim,
            samples: 1001,
            store_times: Vec::new(),
            criteria: Criteria::default(),
            fill: FillOptions::default(),
        }
    }

    /// The summary sample times `t_j = t_end · j / (samples − 1)`, the last exactly `t_end`.
    pub fn sample_times(&self) -> Vec<f64> {
        let s = self.samples.max(2);
        let t_end = self.sim.t_end;
        (0..s)
            .map(|j| {
                if j + 1 == s {
                    t_end
                } else {
                    t_end * j as f64 / (s - 1) as f64
                }
            })
            .collect()
    }

    /// Check the options as [`run`] does before any member runs: the integration options by
    /// the one rule of `abbsim_core::integrate::simulate` ([`SimOptions::validate`]; a bad
    /// `rtol`, `atol`, `rho_inf`, `first_step` or `max_step` is refused here, not turned into k
    /// failed members), the samples, the stored times, the thresholds and the threads.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<()> {
        let t_end = self.sim.t_end;
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(AbbError::option("t_end", t_end, "must be finite and > 0"));
        }
        // the members' y0 and t_eval are set per member: check the rest as simulate does
        let mut sim = self.sim.clone();
        sim.y0 = None;
        sim.t_eval = None;
        sim.validate()?;
        if !(2..=MAX_SAMPLES).contains(&self.samples) {
            return Err(AbbError::option(
                "samples",
                self.samples,
                format!("must be from 2 to {MAX_SAMPLES}"),
            ));
        }
        let st = &self.store_times;
        if st.len() > MAX_SAMPLES {
            return Err(AbbError::option(
                "store_times",
                format!("length {}", st.len()),
                format!("at most {MAX_SAMPLES} times"),
            ));
        }
        for (k, &t) in st.iter().enumerate() {
            if !(t.is_finite() && (0.0..=t_end).contains(&t)) || (k > 0 && t <= st[k - 1]) {
                return Err(AbbError::option(
                    "store_times",
                    t,
                    "must be strictly increasing within [0, t_end]",
                ));
            }
        }
        let c = &self.criteria;
        for (name, v) in [
            ("r_tol", c.r_tol),
            ("imbalance_tol", c.imbalance_tol),
            ("rate_tol", c.rate_tol),
            ("circulating_tol", c.circulating_tol),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(AbbError::option(name, v, "must be finite and > 0"));
            }
        }
        if !(c.late_fraction > 0.0 && c.late_fraction <= 1.0) {
            return Err(AbbError::option(
                "late_fraction",
                c.late_fraction,
                "must be in (0, 1]",
            ));
        }
        self.fill.resolved_threads()?;
        Ok(())
    }
}

/// Bytes one member takes in an [`Ensemble`]: final q and q̇, three floats, the outcome code,
/// and `store` stored states of 2·ndof values.
pub fn bytes_per_member(ndof: usize, store: usize) -> usize {
    8 * (2 * ndof + 3) + 1 + 8 * 2 * ndof * store
}

/// Refuse `k` members of `ndof` degrees of freedom with `store` stored times if they would not
/// fit [`MAX_ENSEMBLE_BYTES`].
///
/// # Errors
/// [`AbbError::InvalidOption`] naming `members`, with the size needed.
pub fn check_size(k: usize, ndof: usize, store: usize) -> Result<()> {
    let need = (k as u128) * (bytes_per_member(ndof, store) as u128);
    if need > MAX_ENSEMBLE_BYTES as u128 {
        return Err(AbbError::option(
            "members",
            k,
            format!(
                "the summaries{} would take {:.3} GB, more than the cap of {:.3} GB; \
                 split the request (e.g. abbsim.dask) or store fewer times",
                if store > 0 {
                    " and stored trajectories"
                } else {
                    ""
                },
                need as f64 / 1e9,
                MAX_ENSEMBLE_BYTES as f64 / 1e9
            ),
        ));
    }
    Ok(())
}

/// The summary of one member.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Outcome.
    pub outcome: Outcome,
    /// Final coordinates (NaN if failed), ndof values.
    pub final_q: Vec<f64>,
    /// Final rates (NaN if failed), ndof values.
    pub final_qdot: Vec<f64>,
    /// Largest r = |(x, y)| over the samples, m (NaN if failed).
    pub peak_r: f64,
    /// Largest r over the late window, m (NaN if failed).
    pub late_peak_r: f64,
    /// Settling time, s (NaN if not settled or failed).
    pub settle_time: f64,
    /// The error text of a failed member.
    pub error: Option<String>,
    /// States `(q, q̇)` at the stored times, row-major `store × 2 ndof` (NaN if failed).
    pub stored: Vec<f64>,
}

/// The result of an ensemble of `k` members with `ndof` degrees of freedom each.
/// Arrays are member-major: `final_q[i * ndof + j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    /// Degrees of freedom of every member.
    pub ndof: usize,
    /// Outcome per member.
    pub outcome: Vec<Outcome>,
    /// Final coordinates, `k × ndof` (NaN rows for failed members).
    pub final_q: Vec<f64>,
    /// Final rates, `k × ndof`.
    pub final_qdot: Vec<f64>,
    /// Peak r over the samples, m.
    pub peak_r: Vec<f64>,
    /// Peak r over the late window, m.
    pub late_peak_r: Vec<f64>,
    /// Settling time, s (NaN if not settled).
    pub settle_time: Vec<f64>,
    /// The failed members: (index, error text).
    pub errors: Vec<(usize, String)>,
    /// The stored times, s.
    pub store_times: Vec<f64>,
    /// States at the stored times, `k × store × 2 ndof`.
    pub stored: Vec<f64>,
}

impl Ensemble {
    /// Number of members.
    pub fn len(&self) -> usize {
        self.outcome.len()
    }
    /// `true` for no member.
    pub fn is_empty(&self) -> bool {
        self.outcome.is_empty()
    }
    /// Number of members with each outcome, in code order.
    pub fn counts(&self) -> [usize; 5] {
        let mut c = [0; 5];
        for o in &self.outcome {
            c[o.code() as usize] += 1;
        }
        c
    }
}

fn failed(ndof: usize, store: usize, e: &AbbError) -> Summary {
    let mut text = e.to_string();
    if text.len() > MAX_ERROR_BYTES {
        let mut cut = MAX_ERROR_BYTES;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
    }
    Summary {
        outcome: Outcome::Failed,
        final_q: vec![f64::NAN; ndof],
        final_qdot: vec![f64::NAN; ndof],
        peak_r: f64::NAN,
        late_peak_r: f64::NAN,
        settle_time: f64::NAN,
        error: Some(text),
        stored: vec![f64::NAN; 2 * ndof * store],
    }
}

/// The output times of one run: the samples merged with the stored times, and where each
/// sample and each stored time sits in that list.
struct OutputTimes {
    t_eval: Vec<f64>,
    sample_at: Vec<usize>,
    store_at: Vec<usize>,
}

fn output_times(samples: &[f64], store: &[f64]) -> OutputTimes {
    let (mut i, mut j) = (0, 0);
    let mut t_eval = Vec::with_capacity(samples.len() + store.len());
    let mut sample_at = Vec::with_capacity(samples.len());
    let mut store_at = Vec::with_capacity(store.len());
    while i < samples.len() || j < store.len() {
        let a = samples.get(i).copied().unwrap_or(f64::INFINITY);
        let b = store.get(j).copied().unwrap_or(f64::INFINITY);
        let t = a.min(b);
        let k = t_eval.len();
        t_eval.push(t);
        if a == t {
            sample_at.push(k);
            i += 1;
        }
        if b == t {
            store_at.push(k);
            j += 1;
        }
    }
    OutputTimes {
        t_eval,
        sample_at,
        store_at,
    }
}

/// The translation (u, v) of the node of the model's first race with balls (else its first
/// node, else the first two coordinates): the paper's centroid (x, y).
fn centre_coords(model: &Model) -> (usize, usize) {
    let rotor = model.rotor();
    let node = model
        .races()
        .iter()
        .find(|r| r.n_balls > 0)
        .or(model.races().first())
        .map(|r| &rotor.nodes[r.node])
        .or(rotor.nodes.first());
    node.map_or((0, 1), |n| (n.translation[0], n.translation[1]))
}

/// Integrate one member and reduce it to its summary (see the module docs): the model of `p`
/// ([`summarize_model`]).
///
/// # Errors
/// Only [`AbbError::Cancelled`] (from `cancel`); every other failure is a Failed summary.
pub fn summarize(
    p: &Params,
    y0: &[f64],
    o: &EnsembleOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Summary> {
    summarize_model(&Model::new(p), y0, o, cancel)
}

/// Integrate one member, `model` from `y0`, and reduce it to its summary (see the module docs):
/// the classification asks the model — its balanced state's resultants ([`Model::ball_misfit`]),
/// its capacity, the node of its first race (the paper's centroid) and its scales — and restates
/// no rotor's balance condition.
///
/// # Errors
/// Only [`AbbError::Cancelled`] (from `cancel`); every other failure is a Failed summary.
pub fn summarize_model(
    model: &Model,
    y0: &[f64],
    o: &EnsembleOptions,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Summary> {
    let d = model.ndof();
    let samples = o.sample_times();
    let ot = output_times(&samples, &o.store_times);
    let store = o.store_times.len();
    let mut sim = o.sim.clone();
    sim.y0 = Some(y0.to_vec());
    sim.t_eval = Some(ot.t_eval);
    let sol = match simulate_with_cancel(model, &sim, cancel) {
        Ok(s) if s.success && s.t.len() == sim.t_eval.as_ref().map_or(0, Vec::len) => s,
        Ok(s) => {
            let e = AbbError::Convergence {
                t: s.t.last().copied().unwrap_or(0.0),
                h: f64::NAN,
                iterations: 0,
                residual: f64::NAN,
                reason: format!("the run did not reach t_end: {}", s.message),
            };
            return Ok(failed(d, store, &e));
        }
        Err(AbbError::Cancelled) => return Err(AbbError::Cancelled),
        Err(e) => return Ok(failed(d, store, &e)),
    };
    let c = &o.criteria;
    let n = model.n_balls();
    let b0 = d - n;
    let scales = model.scales();
    let omega_s = if model.omega() > 0.0 {
        model.omega()
    } else {
        scales.omega0
    };
    let (u, v) = centre_coords(model);
    let f2 = &model.imbalance().omega2;
    let ell = (f2[u].hypot(f2[v]) / scales.mass).max(1e-3 * scales.length);
    let translation = model.rotor().translation_coords();
    let t_end = o.sim.t_end;
    let t_late = (1.0 - c.late_fraction) * t_end;
    let quiet = |k: usize| -> bool {
        let qd = &sol.qdot[k];
        let lim = c.rate_tol * omega_s;
        qd[b0..].iter().all(|v| v.abs() <= lim)
            && qd[u].hypot(qd[v]) <= lim * ell
            && (0..b0).filter(|&i| i != u && i != v).all(|i| {
                let unit = if translation[i] {
                    ell
                } else {
                    ell / scales.length
                };
                qd[i].abs() <= lim * unit
            })
    };
    let r_at = |k: usize| sol.q[k][u].hypot(sol.q[k][v]);
    let mut peak_r = 0.0_f64;
    let mut late_peak_r = 0.0_f64;
    let mut first_late = None;
    // first sample index from which every later sample is quiet
    let mut quiet_from = samples.len();
    for (j, &k) in ot.sample_at.iter().enumerate().rev() {
        if quiet_from == j + 1 && quiet(k) {
            quiet_from = j;
        }
    }
    let mut late_ball_rate = 0.0_f64;
    for (j, &k) in ot.sample_at.iter().enumerate() {
        let r = r_at(k);
        peak_r = peak_r.max(r);
        if samples[j] >= t_late {
            late_peak_r = late_peak_r.max(r);
            first_late.get_or_insert(j);
            for v in &sol.qdot[k][b0..] {
                late_ball_rate = late_ball_rate.max(v.abs());
            }
        }
    }
    let first_late = first_late.unwrap_or(samples.len() - 1);
    let settled = quiet_from <= first_late;
    let settle_time = if settled {
        samples[quiet_from]
    } else {
        f64::NAN
    };
    let last = *ot.sample_at.last().unwrap_or(&0);
    let kl = ot.sample_at[first_late];
    let span = t_end - samples[first_late];
    let circulating = span > 0.0
        && (b0..d)
            .any(|i| ((sol.q[last][i] - sol.q[kl][i]) / span).abs() >= c.circulating_tol * omega_s);
    // the balls' misfit to the resultants of the balanced state (every race), against the
    // capacity of all balls; a model whose resultants are not determined is never balanced
    let residual = model.ball_misfit(&sol.q[last]).unwrap_or(f64::INFINITY);
    let balanced = r_at(last) <= c.r_tol * ell
        && residual <= c.imbalance_tol * model.ball_capacity()
        && late_ball_rate <= c.rate_tol * omega_s;
    let outcome = if circulating {
        Outcome::Circulating
    } else if balanced {
        Outcome::Balanced
    } else if settled {
        Outcome::Unbalanced
    } else {
        Outcome::Other
    };
    let mut stored = Vec::with_capacity(2 * d * store);
    for &k in &ot.store_at {
        stored.extend_from_slice(&sol.q[k]);
        stored.extend_from_slice(&sol.qdot[k]);
    }
    Ok(Summary {
        outcome,
        final_q: sol.q[last].clone(),
        final_qdot: sol.qdot[last].clone(),
        peak_r,
        late_peak_r,
        settle_time,
        error: None,
        stored,
    })
}

/// Run `k` members: `member(i)` gives the parameters and initial state `(q, q̇)` of member `i`
/// (an `Err` makes it Failed). Every member must have `ndof` degrees of freedom (one that
/// does not is Failed). `hook(done, k)` runs between chunks; `true` cancels.
///
/// # Errors
/// [`AbbError::InvalidOption`] for invalid options or a request larger than
/// [`MAX_ENSEMBLE_BYTES`]; [`AbbError::Cancelled`] when the hook cancels.
pub fn run<F>(
    k: usize,
    ndof: usize,
    member: F,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble>
where
    F: Fn(usize) -> Result<(Params, Vec<f64>)> + Sync,
{
    o.validate()?;
    let store = o.store_times.len();
    check_size(k, ndof, store)?;
    let mut e = Ensemble {
        ndof,
        outcome: Vec::with_capacity(k),
        final_q: Vec::with_capacity(k * ndof),
        final_qdot: Vec::with_capacity(k * ndof),
        peak_r: Vec::with_capacity(k),
        late_peak_r: Vec::with_capacity(k),
        settle_time: Vec::with_capacity(k),
        errors: Vec::new(),
        store_times: o.store_times.clone(),
        stored: Vec::with_capacity(k * store * 2 * ndof),
    };
    let eval = |_: &(), i: usize| -> Result<Summary> {
        let (p, y0) = match member(i) {
            Ok(m) => m,
            Err(err) => return Ok(failed(ndof, store, &err)),
        };
        if p.ndof() != ndof || y0.len() != 2 * ndof {
            let err = AbbError::option(
                "y0",
                format!("length {}", y0.len()),
                format!(
                    "every member must have 2 ndof = {} values (this member's parameters \
                     have ndof = {})",
                    2 * ndof,
                    p.ndof()
                ),
            );
            return Ok(failed(ndof, store, &err));
        }
        summarize(&p, &y0, o, &mut || false)
    };
    let mut cancelled = false;
    let mut sink = |start: usize, buf: &mut Vec<Result<Summary>>| {
        for (j, s) in buf.drain(..).enumerate() {
            let s = match s {
                Ok(s) => s,
                Err(_) => {
                    cancelled = true;
                    continue;
                }
            };
            e.outcome.push(s.outcome);
            e.final_q.extend_from_slice(&s.final_q);
            e.final_qdot.extend_from_slice(&s.final_qdot);
            e.peak_r.push(s.peak_r);
            e.late_peak_r.push(s.late_peak_r);
            e.settle_time.push(s.settle_time);
            e.stored.extend_from_slice(&s.stored);
            if let Some(text) = s.error {
                e.errors.push((start + j, text));
            }
        }
    };
    run_chunked(k, &o.fill, |_, _| (), eval, &mut sink, hook)?;
    if cancelled {
        return Err(AbbError::Cancelled);
    }
    Ok(e)
}

/// Members from lists: parameters `params` (1 entry shared by all, or `k`) and starts `y0`
/// (`k × 2 ndof` values, member-major; `None`: each member's [`paper_initial_state`]).
///
/// # Errors
/// As [`run`], plus [`AbbError::InvalidOption`] naming `params` (empty, wrong count, mixed
/// ndof) or `y0` (wrong length).
pub fn run_list(
    params: &[Params],
    y0: Option<&[f64]>,
    k: usize,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble> {
    let Some(first) = params.first() else {
        return Err(AbbError::option(
            "params",
            "an empty list",
            "needs at least one parameter set",
        ));
    };
    if params.len() != 1 && params.len() != k {
        return Err(AbbError::option(
            "params",
            format!("{} entries", params.len()),
            format!("must have 1 or k = {k} entries"),
        ));
    }
    let ndof = first.ndof();
    if let Some(p) = params.iter().find(|p| p.ndof() != ndof) {
        return Err(AbbError::option(
            "params",
            format!("ndof {}", p.ndof()),
            format!("every parameter set must have the same ndof as the first ({ndof})"),
        ));
    }
    if let Some(y) = y0
        && y.len() != k * 2 * ndof
    {
        return Err(AbbError::option(
            "y0",
            format!("{} values", y.len()),
            format!("must hold k x 2 ndof = {k} x {} values", 2 * ndof),
        ));
    }
    check_size(k, ndof, o.store_times.len())?;
    let member = |i: usize| -> Result<(Params, Vec<f64>)> {
        let p = if params.len() == 1 {
            params[0]
        } else {
            params[i]
        };
        let y = match y0 {
            Some(y) => y[i * 2 * ndof..(i + 1) * 2 * ndof].to_vec(),
            None => paper_initial_state(&Model::new(&p)),
        };
        Ok((p, y))
    };
    run(k, ndof, member, o, hook)
}

/// An initial coordinate that a basin map sets (see [`StartCoord::parse`] for the names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StartCoord {
    /// Entry `i` of q (`x`, `y`, `alpha`, `beta`, `phi_1` … by name), m or rad.
    Q(usize),
    /// Entry `i` of q̇ (names with `_dot`), m/s or rad/s.
    Qdot(usize),
    /// The centroid's radius r = |(x, y)|, m (`r0` or `r`); ψ and the polar rates are kept.
    R,
    /// The angle ψ with x = r cos ψ, y = −r sin ψ, rad (`psi0` or `psi`).
    Psi,
    /// ṙ, m/s (`r_dot`).
    RDot,
    /// ψ̇, rad/s (`psi_dot`).
    PsiDot,
}

impl StartCoord {
    /// Parse a coordinate name for parameters `p`: `x`, `y`, `alpha`, `beta` (rotors that
    /// have them), `phi_1` … `phi_n`, each with a `_dot` suffix for its rate (`x_dot`,
    /// `phi_2_dot`); polar `r0`/`r`, `psi0`/`psi`, `r_dot`, `psi_dot`.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `coordinate` for an unknown name.
    pub fn parse(name: &str, p: &Params) -> Result<Self> {
        let d = p.ndof();
        let n = p.n_balls();
        let b0 = d - n;
        let (base, rate) = match name.strip_suffix("_dot") {
            Some(b) => (b, true),
            None => (name, false),
        };
        let idx = match base {
            "x" => Some(0),
            "y" => Some(1),
            "alpha" if b0 >= 4 => Some(2),
            "beta" if b0 >= 4 => Some(3),
            _ => base
                .strip_prefix("phi_")
                .and_then(|s| s.parse::<usize>().ok())
                .filter(|&i| (1..=n).contains(&i))
                .map(|i| b0 + i - 1),
        };
        match (idx, base, rate) {
            (Some(i), _, false) => Ok(StartCoord::Q(i)),
            (Some(i), _, true) => Ok(StartCoord::Qdot(i)),
            (None, "r0" | "r", false) => Ok(StartCoord::R),
            (None, "psi0" | "psi", false) => Ok(StartCoord::Psi),
            (None, "r", true) => Ok(StartCoord::RDot),
            (None, "psi", true) => Ok(StartCoord::PsiDot),
            _ => Err(AbbError::option(
                "coordinate",
                format!("{name:?}"),
                format!(
                    "must be x, y{}, phi_1 .. phi_{n} (each also with _dot), r0, psi0, r_dot or psi_dot",
                    if b0 >= 4 { ", alpha, beta" } else { "" }
                ),
            )),
        }
    }

    /// The name of this coordinate for parameters `p`, as [`StartCoord::parse`] reads it
    /// (`phi_1`, `x_dot`, `r0`, ...): what error messages call it.
    pub fn name(self, p: &Params) -> String {
        let b0 = p.ndof() - p.n_balls();
        let q = |i: usize| -> String {
            match i {
                0 => "x".into(),
                1 => "y".into(),
                2 if b0 >= 4 => "alpha".into(),
                3 if b0 >= 4 => "beta".into(),
                _ if i >= b0 => format!("phi_{}", i - b0 + 1),
                _ => format!("q{i}"),
            }
        };
        match self {
            StartCoord::Q(i) => q(i),
            StartCoord::Qdot(i) => format!("{}_dot", q(i)),
            StartCoord::R => "r0".into(),
            StartCoord::Psi => "psi0".into(),
            StartCoord::RDot => "r_dot".into(),
            StartCoord::PsiDot => "psi_dot".into(),
        }
    }

    fn is_polar(self) -> bool {
        matches!(
            self,
            StartCoord::R | StartCoord::Psi | StartCoord::RDot | StartCoord::PsiDot
        )
    }

    /// Set this coordinate to `v` in the state `y = (q, q̇)` of `ndof` degrees of freedom.
    pub fn apply(self, y: &mut [f64], ndof: usize, v: f64) {
        match self {
            StartCoord::Q(i) => y[i] = v,
            StartCoord::Qdot(i) => y[ndof + i] = v,
            _ => {
                // polar (r, ψ, ṙ, ψ̇) of (x, y, ẋ, ẏ), as abbsim_core::eom::PolarState
                let (x, yy, xd, yd) = (y[0], y[1], y[ndof], y[ndof + 1]);
                let r = x.hypot(yy);
                let (mut r, mut psi, mut r_dot, mut psi_dot) = if r > 0.0 {
                    (
                        r,
                        (-yy).atan2(x),
                        (x * xd + yy * yd) / r,
                        (yy * xd - x * yd) / (r * r),
                    )
                } else {
                    (0.0, 0.0, xd.hypot(yd), 0.0)
                };
                match self {
                    StartCoord::R => r = v,
                    StartCoord::Psi => psi = v,
                    StartCoord::RDot => r_dot = v,
                    _ => psi_dot = v,
                }
                let (s, c) = psi.sin_cos();
                y[0] = r * c;
                y[1] = -r * s;
                y[ndof] = r_dot * c - r * psi_dot * s;
                y[ndof + 1] = -r_dot * s - r * psi_dot * c;
            }
        }
    }
}

/// A basin: the starts `base` with coordinate `y.0` set to `y.1[iy]` and then `x.0` to
/// `x.1[ix]`, member `iy · len(x) + ix` (row-major, shape `(len(y), len(x))`).
#[derive(Debug, Clone, PartialEq)]
pub struct BasinSpec {
    /// Parameters of every member.
    pub params: Params,
    /// The base start `(q, q̇)`, 2 ndof values.
    pub base: Vec<f64>,
    /// Coordinate and values along x (columns).
    pub x: (StartCoord, Vec<f64>),
    /// Coordinate and values along y (rows).
    pub y: (StartCoord, Vec<f64>),
}

impl BasinSpec {
    /// Check the spec: base length, finite values, axes strictly monotonic (increasing or
    /// decreasing, as the axes of a stability map), a radius `r0` ≥ 0, two different
    /// coordinates (a polar one may not be paired with `x` or `y` or their rates).
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `y0`, `x` or `y` (and the coordinates by their names).
    pub fn validate(&self) -> Result<()> {
        let d = self.params.ndof();
        if self.base.len() != 2 * d || self.base.iter().any(|v| !v.is_finite()) {
            return Err(AbbError::option(
                "y0",
                format!("{} values", self.base.len()),
                format!("must be 2 ndof = {} finite values", 2 * d),
            ));
        }
        for (name, (coord, vals)) in [("x", &self.x), ("y", &self.y)] {
            let cname = coord.name(&self.params);
            if vals.is_empty() || vals.iter().any(|v| !v.is_finite()) {
                return Err(AbbError::option(
                    name,
                    format!("{cname:?} with {} values", vals.len()),
                    "must be a non-empty list of finite values",
                ));
            }
            let up = vals.windows(2).all(|w| w[1] > w[0]);
            let down = vals.windows(2).all(|w| w[1] < w[0]);
            if !(up || down) {
                let i = vals
                    .windows(2)
                    .position(|w| (w[1] - w[0]) * (vals[1] - vals[0]) <= 0.0)
                    .map_or(1, |i| i + 1);
                return Err(AbbError::option(
                    name,
                    format!(
                        "{cname:?} with values[{i}] = {} after {}",
                        vals[i],
                        vals[i - 1]
                    ),
                    "the values must be strictly monotonic (all increasing or all decreasing)",
                ));
            }
            if *coord == StartCoord::R
                && let Some(v) = vals.iter().find(|v| **v < 0.0)
            {
                return Err(AbbError::option(
                    name,
                    format!("\"r0\" with a value {v}"),
                    "the radius r0 must be >= 0 m (turn the start with psi0 instead)",
                ));
            }
        }
        let (a, b) = (self.x.0, self.y.0);
        let cartesian = |c: StartCoord| matches!(c, StartCoord::Q(0 | 1) | StartCoord::Qdot(0 | 1));
        if a == b || (a.is_polar() && cartesian(b)) || (b.is_polar() && cartesian(a)) {
            let (an, bn) = (a.name(&self.params), b.name(&self.params));
            let why = if a == b {
                "the two coordinates must differ (both axes set the same one)"
            } else {
                "the polar coordinates (r0, psi0, r_dot, psi_dot) cannot be paired with x, y or \
                 their rates (both set the centroid)"
            };
            return Err(AbbError::option(
                "y",
                format!("{bn:?} with x = {an:?}"),
                why,
            ));
        }
        Ok(())
    }

    /// Number of members len(x) · len(y).
    pub fn len(&self) -> usize {
        self.x.1.len() * self.y.1.len()
    }

    /// `true` for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The start of member `i` (row-major).
    pub fn start(&self, i: usize) -> Vec<f64> {
        let d = self.params.ndof();
        let nx = self.x.1.len();
        let mut y = self.base.clone();
        self.y.0.apply(&mut y, d, self.y.1[i / nx]);
        self.x.0.apply(&mut y, d, self.x.1[i % nx]);
        y
    }
}

/// The basin ensemble over `spec`, members `range` of its row-major order (all members for
/// `0 .. spec.len()`; a sub-range is one chunk of a distributed map).
///
/// # Errors
/// As [`run`], plus [`BasinSpec::validate`]'s errors and an out-of-bounds `range`.
pub fn basin(
    spec: &BasinSpec,
    range: std::ops::Range<usize>,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble> {
    spec.validate()?;
    if range.start > range.end || range.end > spec.len() {
        return Err(AbbError::option(
            "range",
            format!("{}..{}", range.start, range.end),
            format!("must lie within 0..{}", spec.len()),
        ));
    }
    let p = spec.params;
    let start = range.start;
    run(
        range.len(),
        p.ndof(),
        |i| Ok((p, spec.start(start + i))),
        o,
        hook,
    )
}
