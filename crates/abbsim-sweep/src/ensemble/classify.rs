//! One member: its run and its reduction to a [`Summary`] by the classification of the module
//! docs of [`crate::ensemble`], asking the member's model.

use abbsim_core::integrate::{simulate_spin, simulate_with_cancel};
use abbsim_core::{AbbError, Model, Params, Result};

use super::options::{EnsembleOptions, MAX_ERROR_BYTES, Outcome};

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

pub(super) fn failed(ndof: usize, store: usize, e: &AbbError) -> Summary {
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
/// the classification asks the model — its balanced state's resultants ([`abbsim_core::Model::ball_misfit`]),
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
    let run = match &o.spin {
        None => simulate_with_cancel(model, &sim, cancel),
        Some(spin) => simulate_spin(model, spin, &sim, cancel),
    };
    let sol = match run {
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
