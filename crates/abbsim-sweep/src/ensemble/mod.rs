//! Ensembles: many nonlinear simulations in parallel, each reduced to a summary.
//!
//! [`run`] integrates members `0 .. k` (each a parameter set and an initial state) with
//! [`abbsim_core::integrate::simulate_with_cancel`], on a local rayon pool of the caller's size,
//! one member at a time per thread with no barrier between chunks ([`crate::fill::run_streamed`],
//! order-preserving: the result is bit-for-bit the same for any thread count; the hook runs on
//! the calling thread as members complete and at least every 50 ms, for progress and
//! cancellation).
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
//!   ([`abbsim_core::Model::ball_misfit`]; for one race |Σ m R e^{iφ_i} + M ε e^{iβ}|, whatever the imbalance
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

mod basin;
mod classify;
mod options;
mod run;

pub use basin::{BasinSpec, ModelBasin, StartCoord, basin};
pub use classify::{Summary, summarize, summarize_model};
pub use options::{
    Criteria, EnsembleOptions, MAX_ENSEMBLE_BYTES, MAX_ERROR_BYTES, MAX_SAMPLES, Outcome,
    bytes_per_member, check_size,
};
pub use run::{Ensemble, run, run_list, run_model, run_model_list};
