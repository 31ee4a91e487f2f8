//! The options of an ensemble: the outcome classes and their thresholds ([`Criteria`]), the
//! solver and sampling options ([`EnsembleOptions`]) and the memory cap.

use abbsim_core::integrate::SimOptions;
use abbsim_core::{AbbError, Result};

use crate::fill::FillOptions;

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
    /// The spin of every member: `None` (the default) each model at its constant ω; otherwise
    /// a prescribed ω(t) or a motor ([`abbsim_core::integrate::simulate_spin`]), e.g. a run-up.
    /// The classification still reads each model at its own ω: give the models at the speed
    /// the spin ends at.
    pub spin: Option<abbsim_core::Spin>,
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
            spin: None,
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

    /// Check the options as [`super::run`] does before any member runs: the integration options by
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

/// Bytes one member takes in an [`super::Ensemble`]: final q and q̇, three floats, the outcome code,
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
