//! The ensemble run: members in parallel chunks ([`run`], [`run_list`]) into an [`Ensemble`].

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};

use abbsim_core::integrate::paper_initial_state;
use abbsim_core::{AbbError, Model, Params, Result};

use super::classify::{Summary, failed, summarize_model};
use super::options::{EnsembleOptions, Outcome, check_size};
use crate::fill::run_streamed;

thread_local! {
    /// The model of the previous member run on this thread, with its parameters (the key,
    /// compared bit for bit, so the results do not depend on which thread ran which member).
    static MEMBER_MODEL: RefCell<Option<(Params, Model)>> = const { RefCell::new(None) };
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

/// Run `k` members: `member(i)` gives the parameters and initial state `(q, q̇)` of member `i`
/// (an `Err` makes it Failed). Every member must have `ndof` degrees of freedom (one that
/// does not is Failed). `hook(done, k)` runs as members complete and at least every 50 ms
/// ([`run_streamed`]); `true` cancels.
///
/// # Errors
/// [`AbbError::InvalidOption`] for invalid options or a request larger than
/// [`super::MAX_ENSEMBLE_BYTES`]; [`AbbError::Cancelled`] when the hook cancels.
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
    let eval = |i: usize, stop: &AtomicBool| -> Result<Summary> {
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
        // a cancelled run stops its running members too (within one integrator step); members
        // with the parameters of the thread's previous member share its model (a basin's or
        // a one-parameter-set list's members all do): the model and its lazily compiled tape
        // are built once per thread, not per member
        MEMBER_MODEL.with(|cell| {
            let mut slot = cell.borrow_mut();
            let model = match &mut *slot {
                Some((k, m))
                    if k.same_but_omega(&p) && k.omega().to_bits() == p.omega().to_bits() =>
                {
                    m
                }
                other => &mut other.insert((p, Model::new(&p))).1,
            };
            summarize_model(model, &y0, o, &mut || stop.load(Ordering::Relaxed))
        })
    };
    run_members(k, ndof, eval, o, hook)
}

/// Run `k` members of one model (a system's, [`abbsim_core::System::model`]) from the starts
/// `start(i)` (`(q, q̇)`, 2 ndof values; a start of another length makes its member Failed).
/// As [`run`] otherwise.
///
/// # Errors
/// As [`run`].
pub fn run_model<S>(
    model: &Model,
    k: usize,
    start: S,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble>
where
    S: Fn(usize) -> Vec<f64> + Sync,
{
    o.validate()?;
    let ndof = model.ndof();
    let store = o.store_times.len();
    let eval = |i: usize, stop: &AtomicBool| -> Result<Summary> {
        let y0 = start(i);
        if y0.len() != 2 * ndof {
            let err = AbbError::option(
                "y0",
                format!("length {}", y0.len()),
                format!("every member must have 2 ndof = {} values", 2 * ndof),
            );
            return Ok(failed(ndof, store, &err));
        }
        summarize_model(model, &y0, o, &mut || stop.load(Ordering::Relaxed))
    };
    run_members(k, ndof, eval, o, hook)
}

/// The streamed run ([`run_streamed`]) of `k` member summaries `eval(i, stop)` into an
/// [`Ensemble`]; `stop` is set when the hook cancels, and a running member's integration polls
/// it (a cancel stops the running members within an integrator step).
fn run_members<E>(
    k: usize,
    ndof: usize,
    eval: E,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble>
where
    E: Fn(usize, &AtomicBool) -> Result<Summary> + Sync,
{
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
    let stop = AtomicBool::new(false);
    let eval = |i: usize| eval(i, &stop);
    let mut cancelled = false;
    let mut sink = |i: usize, s: Result<Summary>| {
        let s = match s {
            Ok(s) => s,
            Err(_) => {
                cancelled = true;
                return;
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
            e.errors.push((i, text));
        }
    };
    let mut watch = |done: usize, total: usize| {
        let c = hook(done, total);
        if c {
            stop.store(true, Ordering::Relaxed);
        }
        c
    };
    run_streamed(k, &o.fill, eval, &mut sink, &mut watch)?;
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

/// Members from a list of models (systems' models, [`abbsim_core::System::model`]), as
/// [`run_list`] for parameter sets: `models` (1 entry shared by all, or `k`) and starts `y0`
/// (`k × 2 ndof` values, member-major; `None`: each member's [`paper_initial_state`], the
/// paper's start placed on the model's first race node). Member `i` is
/// `simulate(models[i], y0[i])`, bit for bit.
///
/// # Errors
/// As [`run_list`], naming `params` for an empty list, a wrong count or mixed ndof.
pub fn run_model_list(
    models: &[Model],
    y0: Option<&[f64]>,
    k: usize,
    o: &EnsembleOptions,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Ensemble> {
    let Some(first) = models.first() else {
        return Err(AbbError::option(
            "params",
            "an empty list",
            "needs at least one system",
        ));
    };
    if models.len() != 1 && models.len() != k {
        return Err(AbbError::option(
            "params",
            format!("{} entries", models.len()),
            format!("must have 1 or k = {k} entries"),
        ));
    }
    let ndof = first.ndof();
    if let Some(m) = models.iter().find(|m| m.ndof() != ndof) {
        return Err(AbbError::option(
            "params",
            format!("ndof {}", m.ndof()),
            format!("every system must have the same ndof as the first ({ndof})"),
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
    o.validate()?;
    check_size(k, ndof, o.store_times.len())?;
    let model_of = |i: usize| if models.len() == 1 { first } else { &models[i] };
    let eval = |i: usize, stop: &AtomicBool| -> Result<Summary> {
        let model = model_of(i);
        let y = match y0 {
            Some(y) => y[i * 2 * ndof..(i + 1) * 2 * ndof].to_vec(),
            None => paper_initial_state(model),
        };
        summarize_model(model, &y, o, &mut || stop.load(Ordering::Relaxed))
    };
    run_members(k, ndof, eval, o, hook)
}

#[cfg(test)]
mod tests {
    use super::*;
    use abbsim_core::integrate::{Method, SimOptions};
    use abbsim_core::system::System;
    use abbsim_core::{Param, integrate::simulate_with_cancel};

    fn opts() -> EnsembleOptions {
        let mut sim = SimOptions::new(0.01);
        sim.method = Method::Dop853;
        let mut o = EnsembleOptions::new(sim);
        o.samples = 11;
        o
    }

    /// A list of systems' models: member i is the simulation of model i from its default start,
    /// bit for bit, whatever the thread count; a shared model with given starts equals
    /// `run_model`; a wrong count, mixed ndof and a wrong start length are refused by name.
    #[test]
    fn cross_method_model_list_members_are_simulations() {
        let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
        let models: Vec<Model> = [0.008, 0.01, 0.012]
            .iter()
            .map(|m| {
                let q = p.with(Param::MassBall, *m).unwrap();
                System::from_params(&q).unwrap().model().unwrap()
            })
            .collect();
        let o = opts();
        let e = run_model_list(&models, None, 3, &o, &mut |_, _| false).unwrap();
        for (i, m) in models.iter().enumerate() {
            let mut so = o.sim.clone();
            so.y0 = Some(paper_initial_state(m));
            let sol = simulate_with_cancel(m, &so, &mut || false).unwrap();
            let d = m.ndof();
            assert_eq!(
                &e.final_q[i * d..(i + 1) * d],
                sol.q.last().unwrap().as_slice()
            );
        }
        // bit for bit (Debug prints every f64 exactly; NaN settle times compare equal there)
        let bits = |e: &Ensemble| format!("{e:?}");
        let mut o1 = o.clone();
        o1.fill = o1.fill.threads(Some(1));
        assert_eq!(
            bits(&run_model_list(&models, None, 3, &o1, &mut |_, _| false).unwrap()),
            bits(&e)
        );
        let starts: Vec<f64> = (0..2)
            .flat_map(|_| paper_initial_state(&models[1]))
            .collect();
        let shared = run_model_list(&models[1..2], Some(&starts), 2, &o, &mut |_, _| false);
        let one = run_model(
            &models[1],
            2,
            |i| starts[i * 12..(i + 1) * 12].to_vec(),
            &o,
            &mut |_, _| false,
        );
        assert_eq!(bits(&shared.unwrap()), bits(&one.unwrap()));
        let err = |r: Result<Ensemble>| r.unwrap_err().to_string();
        assert!(err(run_model_list(&[], None, 1, &o, &mut |_, _| false)).contains("params"));
        assert!(
            err(run_model_list(&models[..2], None, 3, &o, &mut |_, _| false)).contains("2 entries")
        );
        assert!(
            err(run_model_list(
                &models,
                Some(&[0.0; 5]),
                3,
                &o,
                &mut |_, _| false
            ))
            .contains("y0")
        );
    }

    /// A basin of a preset's system model has the starts of the preset's basin, and outcomes
    /// equal to it; its checks refuse what `BasinSpec::validate` refuses.
    #[test]
    fn cross_method_model_basin_equals_params_basin() {
        use crate::ensemble::{BasinSpec, ModelBasin, StartCoord, basin};
        let p = Params::paper().with(Param::OmegaRatio, 3.0).unwrap();
        let model = System::from_params(&p).unwrap().model().unwrap();
        let base = paper_initial_state(&model);
        let x = (StartCoord::Q(4), vec![0.0, 2.0]);
        let y = (StartCoord::Q(5), vec![1.0, 3.0]);
        let mb = ModelBasin {
            model: &model,
            base: base.clone(),
            x: x.clone(),
            y: y.clone(),
        };
        let spec = BasinSpec {
            params: p,
            base,
            x,
            y,
        };
        let name = |c: StartCoord| c.name(&p);
        mb.validate(&name).unwrap();
        assert_eq!(mb.len(), 4);
        for i in 0..4 {
            assert_eq!(mb.start(i), spec.start(i));
        }
        let o = opts();
        let a = mb.run(0..4, &o, &mut |_, _| false).unwrap();
        let b = basin(&spec, 0..4, &o, &mut |_, _| false).unwrap();
        assert_eq!(a.outcome, b.outcome);
        assert!(mb.run(2..5, &o, &mut |_, _| false).is_err());
        let same = ModelBasin {
            y: (StartCoord::Q(4), vec![1.0, 3.0]),
            ..mb.clone()
        };
        assert!(
            same.validate(&name)
                .unwrap_err()
                .to_string()
                .contains("must differ")
        );
    }
}
