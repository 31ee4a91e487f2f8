//! The parallel fill of a stability map.
//!
//! [`fill_with`] evaluates a per-cell function on every cell of a [`Grid`] on a local rayon
//! pool of the caller's size, chunk by chunk, in an order-preserving parallel map, so the result
//! is bit-for-bit the same for any number of threads. Between chunks (on the calling thread) it
//! calls the caller's hook with the progress; the hook returns `true` to cancel, which ends the
//! fill with [`AbbError::Cancelled`]. A cell whose parameters are invalid or whose evaluation
//! fails becomes a [`CellVerdict::Failed`] cell (counted, the first error kept), never an abort.
//!
//! ```
//! use abbsim_core::{Param, Params};
//! use abbsim_sweep::fill::{fill_with, CellResult, CellVerdict, FillOptions};
//! use abbsim_sweep::grid::{Axis, Grid};
//! let x = Axis::linear(Param::OmegaRatio, 0.5, 5.0, 10).unwrap();
//! let y = Axis::linear(Param::MassRatio, 0.0, 0.05, 6).unwrap();
//! let g = Grid::new(Params::paper(), x, y).unwrap();
//! // a stand-in cell function: stable above ω/ω0 = 2
//! let cell = |p: &Params| {
//!     let w = p.ratios().omega_ratio;
//!     Ok(CellResult::new(if w > 2.0 { CellVerdict::Stable } else { CellVerdict::Unstable }, 2.0 - w))
//! };
//! let map = fill_with(&g, &FillOptions::default(), "stand-in", cell, &mut |_, _| false).unwrap();
//! assert_eq!(map.shape(), (6, 10));
//! assert_eq!(map.failures, 10);                 // the row mass_ratio = 0 is out of domain
//! assert_eq!(map.verdict_at(0, 0), CellVerdict::Failed);
//! assert_eq!(map.verdict_at(3, 9), CellVerdict::Stable);
//! ```

use abbsim_core::{AbbError, Params, Result};
use rayon::prelude::*;
use serde::Serialize;

use crate::base::MapBase;
use crate::grid::Grid;

/// Verdict of one map cell: the core's verdicts plus `Failed`.
///
/// The numeric codes (`as u8`, used in the NPY/CSV files) are fixed:
/// 0 unstable, 1 stable, 2 marginal, 3 no_equilibrium, 4 failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum CellVerdict {
    /// Some eigenvalue has a positive real part.
    Unstable = 0,
    /// Every eigenvalue (off the structural zero roots) has a negative real part.
    Stable = 1,
    /// The abscissa is zero (a root on the imaginary axis that is not structural).
    Marginal = 2,
    /// No balanced equilibrium exists (n m R < M ε).
    NoEquilibrium = 3,
    /// The parameters were invalid or the evaluation failed; see [`StabilityMap::first_failure`].
    Failed = 4,
}

impl CellVerdict {
    /// All verdicts in code order.
    pub const ALL: [CellVerdict; 5] = [
        CellVerdict::Unstable,
        CellVerdict::Stable,
        CellVerdict::Marginal,
        CellVerdict::NoEquilibrium,
        CellVerdict::Failed,
    ];

    /// `"unstable"`, `"stable"`, `"marginal"`, `"no_equilibrium"` or `"failed"`.
    pub fn name(self) -> &'static str {
        match self {
            CellVerdict::Unstable => "unstable",
            CellVerdict::Stable => "stable",
            CellVerdict::Marginal => "marginal",
            CellVerdict::NoEquilibrium => "no_equilibrium",
            CellVerdict::Failed => "failed",
        }
    }

    /// The numeric code (see the type's docs).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The verdict of a code, if it is one.
    pub fn from_code(c: u8) -> Option<Self> {
        Self::ALL.get(c as usize).copied()
    }
}

/// What a per-cell function returns for one parameter set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellResult {
    /// The verdict.
    pub verdict: CellVerdict,
    /// Spectral abscissa max Re λ in rad/s (structural zero roots excluded), NaN when the method
    /// did not compute it (fast verdicts decided by Routh–Hurwitz, no equilibrium, failures).
    pub abscissa: f64,
    /// Whether a fast verdict fell back to eigenvalues.
    pub fell_back: bool,
}

impl CellResult {
    /// A result with this verdict and abscissa (rad/s), no fallback.
    pub fn new(verdict: CellVerdict, abscissa: f64) -> Self {
        CellResult {
            verdict,
            abscissa,
            fell_back: false,
        }
    }

    fn failed() -> Self {
        CellResult::new(CellVerdict::Failed, f64::NAN)
    }
}

/// The first failed cell of a map, with its error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellFailure {
    /// Row (y index).
    pub iy: usize,
    /// Column (x index).
    pub ix: usize,
    /// The error's message.
    pub message: String,
}

/// Options of a fill.
#[derive(Debug, Clone, PartialEq)]
pub struct FillOptions {
    /// Worker threads of the local pool; `None` = the number of available cores. The result does
    /// not depend on it. Must be 1 to [`MAX_THREADS`].
    pub threads: Option<usize>,
    /// Largest number of cells per chunk: the hook (progress, cancellation) runs between
    /// chunks. Default 4096.
    pub chunk: usize,
    /// Grow the chunks from a few cells per thread up to `chunk`, doubling while a chunk takes
    /// less than [`CHUNK_SECONDS`], so that the hook also runs often when cells are expensive
    /// (many balls). Only when the hook runs depends on it, never the map. Default true; false
    /// gives chunks of exactly `chunk` cells.
    pub adaptive: bool,
}

/// Wall time per chunk that the adaptive chunking aims below, s.
pub const CHUNK_SECONDS: f64 = 0.05;

/// Largest thread count accepted.
pub const MAX_THREADS: usize = 1024;

impl Default for FillOptions {
    fn default() -> Self {
        FillOptions {
            threads: None,
            chunk: 4096,
            adaptive: true,
        }
    }
}

impl FillOptions {
    /// The options with this thread count (`None` = all cores).
    pub fn threads(mut self, n: Option<usize>) -> Self {
        self.threads = n;
        self
    }

    /// The thread count this fill will use.
    ///
    /// # Errors
    /// [`AbbError::InvalidOption`] naming `threads` for 0 or more than [`MAX_THREADS`], and
    /// naming `chunk` for a chunk of 0 cells.
    pub fn resolved_threads(&self) -> Result<usize> {
        if self.chunk == 0 {
            return Err(AbbError::option("chunk", 0, "must be >= 1 cell"));
        }
        match self.threads {
            None => Ok(std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)),
            Some(n) if (1..=MAX_THREADS).contains(&n) => Ok(n),
            Some(n) => Err(AbbError::option(
                "threads",
                n,
                format!("must be from 1 to {MAX_THREADS}"),
            )),
        }
    }

    /// A rayon pool of the resolved size.
    pub(crate) fn pool(&self) -> Result<rayon::ThreadPool> {
        let n = self.resolved_threads()?;
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| AbbError::option("threads", n, format!("cannot start the pool: {e}")))
    }
}

/// A filled stability map.
///
/// `verdict` and `abscissa` are row-major with shape `(grid.y.len(), grid.x.len())`: the cell
/// `(iy, ix)` (parameters `grid.cell_params(iy, ix)`) is at index `iy * grid.x.len() + ix`.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityMap<B: MapBase = Params> {
    /// The grid.
    pub grid: Grid<B>,
    /// Name of the per-cell method (`"fast"`, `"full"`, or the caller's label).
    pub method: String,
    /// Verdict per cell, row-major.
    pub verdict: Vec<CellVerdict>,
    /// Spectral abscissa per cell, rad/s, row-major; NaN where not computed.
    pub abscissa: Vec<f64>,
    /// Number of Failed cells.
    pub failures: usize,
    /// The first Failed cell in row-major order, with its error.
    pub first_failure: Option<CellFailure>,
    /// Number of fast verdicts that fell back to eigenvalues.
    pub fallbacks: usize,
}

impl<B: MapBase> StabilityMap<B> {
    /// `(rows, columns)` = `(len(y), len(x))`.
    pub fn shape(&self) -> (usize, usize) {
        self.grid.shape()
    }
    /// Verdict of cell `(iy, ix)`.
    pub fn verdict_at(&self, iy: usize, ix: usize) -> CellVerdict {
        self.verdict[iy * self.grid.x.len() + ix]
    }
    /// Abscissa of cell `(iy, ix)`, rad/s.
    pub fn abscissa_at(&self, iy: usize, ix: usize) -> f64 {
        self.abscissa[iy * self.grid.x.len() + ix]
    }
    /// Number of cells with each verdict, in code order.
    pub fn counts(&self) -> [usize; 5] {
        let mut c = [0; 5];
        for v in &self.verdict {
            c[v.code() as usize] += 1;
        }
        c
    }
}

/// Map a per-cell error to a cell: `NoEquilibrium` is a verdict, everything else is Failed.
#[inline(always)]
fn cell_of(r: Result<CellResult>) -> (CellResult, bool) {
    match r {
        Ok(c) => (c, c.verdict == CellVerdict::Failed),
        Err(AbbError::NoEquilibrium { .. }) => {
            (CellResult::new(CellVerdict::NoEquilibrium, f64::NAN), false)
        }
        Err(_) => (CellResult::failed(), true),
    }
}

/// Fill a map with a per-cell function.
///
/// `cell` maps one parameter set to its result; an `Err` becomes a Failed cell (except
/// [`AbbError::NoEquilibrium`], which becomes the NoEquilibrium verdict). `hook(done, total)`
/// runs on the calling thread after every chunk; returning `true` cancels.
///
/// # Errors
/// [`AbbError::InvalidOption`] for invalid options, [`AbbError::Cancelled`] when the hook
/// cancels. Cell failures are data, not errors.
pub fn fill_with<B, F>(
    grid: &Grid<B>,
    opts: &FillOptions,
    method: &str,
    cell: F,
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<StabilityMap<B>>
where
    B: MapBase,
    F: Fn(&B) -> Result<CellResult> + Sync,
{
    let nx = grid.x.len();
    let total = grid.cells();
    let xs = grid.x.values();
    let xp = grid.x.param();
    let mut verdict = Vec::with_capacity(total);
    let mut abscissa = Vec::with_capacity(total);
    let mut failures = 0;
    let mut fallbacks = 0;
    let mut first_failure = None;
    // each row's parameters once per chunk, with the x-independent work of `with` done once
    // (`MapBase::row`, for parameters `Params::sweep`: the same parameters and errors as
    // `row.with(xp, x)`, bit for bit)
    let rows_of = |start: usize, end: usize| -> (usize, Vec<Result<B::Row>>) {
        let (iy0, iy1) = (start / nx, (end - 1) / nx);
        (
            iy0,
            (iy0..=iy1)
                .map(|iy| grid.row_params(iy).map(|row| row.row(xp)))
                .collect(),
        )
    };
    let eval = |(iy0, rows): &(usize, Vec<Result<B::Row>>), i: usize| {
        let (iy, ix) = (i / nx, i % nx);
        let r = rows[iy - iy0]
            .as_ref()
            .map_err(Clone::clone)
            .and_then(|row| B::row_at(row, xs[ix]))
            .and_then(|p| cell(&p));
        cell_of(r)
    };
    let mut sink = |start: usize, buf: &mut Vec<(CellResult, bool)>| {
        for (k, (c, failed)) in buf.drain(..).enumerate() {
            verdict.push(c.verdict);
            abscissa.push(c.abscissa);
            fallbacks += usize::from(c.fell_back);
            if failed {
                failures += 1;
                if first_failure.is_none() {
                    let i = start + k;
                    let (iy, ix) = (i / nx, i % nx);
                    let message = match grid.cell_params(iy, ix).and_then(|p| cell(&p)) {
                        Err(e) => e.to_string(),
                        Ok(_) => "the cell function reported a failed verdict".to_string(),
                    };
                    first_failure = Some(CellFailure { iy, ix, message });
                }
            }
        }
    };
    run_chunked(total, opts, rows_of, eval, &mut sink, hook)?;
    Ok(StabilityMap {
        grid: grid.clone(),
        method: method.to_string(),
        verdict,
        abscissa,
        failures,
        first_failure,
        fallbacks,
    })
}

/// The chunked, order-preserving parallel map behind every fill (stability maps, ensembles).
///
/// Items `0 .. total` are evaluated in chunks on a local rayon pool of `opts`' size: for the
/// chunk `start .. end`, `prepare(start, end)` builds a shared context on the calling thread,
/// `eval(&context, i)` runs in parallel for each item (collected in index order, so the
/// results do not depend on the thread count), then `sink(start, &mut results)` consumes them
/// on the calling thread (it should drain the buffer), and `hook(end, total)` runs: returning
/// `true` cancels. Chunks are sized as documented on [`FillOptions`] (adaptive growth up to
/// `opts.chunk`).
///
/// # Errors
/// [`AbbError::InvalidOption`] for invalid options, [`AbbError::Cancelled`] when the hook
/// cancels.
pub fn run_chunked<C, T, P, E>(
    total: usize,
    opts: &FillOptions,
    prepare: P,
    eval: E,
    sink: &mut dyn FnMut(usize, &mut Vec<T>),
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<()>
where
    C: Sync,
    T: Send,
    P: Fn(usize, usize) -> C,
    E: Fn(&C, usize) -> T + Sync,
{
    let pool = opts.pool()?;
    let threads = opts.resolved_threads()?;
    let mut buf: Vec<T> = Vec::with_capacity(opts.chunk.min(total));
    let mut size = if opts.adaptive {
        threads.min(opts.chunk)
    } else {
        opts.chunk
    };
    let mut start = 0;
    while start < total {
        let end = (start + size).min(total);
        let t0 = std::time::Instant::now();
        let ctx = prepare(start, end);
        pool.install(|| {
            (start..end)
                .into_par_iter()
                .map(|i| eval(&ctx, i))
                .collect_into_vec(&mut buf)
        });
        sink(start, &mut buf);
        if opts.adaptive && size < opts.chunk && t0.elapsed().as_secs_f64() < CHUNK_SECONDS {
            size = (2 * size).min(opts.chunk);
        }
        start = end;
        if hook(start, total) {
            return Err(AbbError::Cancelled);
        }
    }
    Ok(())
}

/// How often [`run_streamed`] calls the hook while no item completes, s.
pub const HOOK_SECONDS: f64 = 0.05;

/// The order-preserving parallel map for expensive items of uneven cost (ensemble members,
/// basin starts): no barrier between chunks. The pool's threads take items `0 .. total` one at a
/// time, in order, from a shared counter (at most `opts.chunk` ahead of the first item not yet
/// delivered, which bounds what waits out of order); the calling thread hands the results to
/// `sink(i, item)` in index order and calls `hook(done, total)` whenever items are delivered
/// and at least every [`HOOK_SECONDS`] (`done` never decreases; `true` cancels: no new item
/// starts, the running ones finish and are dropped). Each item is `eval(i)` alone, so the
/// results are bit-for-bit the same for any number of threads.
///
/// [`run_chunked`] keeps a barrier per chunk, which is right for cheap cells (a map's) but loses
/// the spread of the item times in every chunk: with ensemble members of 20–100 ms and chunks
/// of a few members it scaled 1.6–1.7× on 2 threads.
///
/// # Errors
/// [`AbbError::InvalidOption`] for invalid options, [`AbbError::Cancelled`] when the hook
/// cancels.
pub fn run_streamed<T, E>(
    total: usize,
    opts: &FillOptions,
    eval: E,
    sink: &mut dyn FnMut(usize, T),
    hook: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<()>
where
    T: Send,
    E: Fn(usize) -> T + Sync,
{
    use std::collections::BTreeMap;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::mpsc;
    use std::time::{Duration, Instant};

    let pool = opts.pool()?;
    let threads = opts.resolved_threads()?;
    if total == 0 {
        return if hook(0, 0) {
            Err(AbbError::Cancelled)
        } else {
            Ok(())
        };
    }
    let window = opts.chunk.max(threads);
    let next = AtomicUsize::new(0);
    let delivered = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let tick = Duration::from_secs_f64(HOOK_SECONDS);
    let mut cancelled = false;
    let (tx, rx) = mpsc::channel::<(usize, T)>();
    let (next, delivered, stop, eval) = (&next, &delivered, &stop, &eval);
    pool.in_place_scope(|s| {
        for _ in 0..threads.min(total) {
            let tx = tx.clone();
            s.spawn(move |_| {
                loop {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= total {
                        return;
                    }
                    // at most `window` items ahead of the first undelivered one
                    while i >= delivered.load(Ordering::Acquire) + window {
                        if stop.load(Ordering::Relaxed) {
                            return;
                        }
                        std::thread::sleep(Duration::from_millis(1));
                    }
                    if tx.send((i, eval(i))).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut pending: BTreeMap<usize, T> = BTreeMap::new();
        let mut front = 0;
        let mut last_hook = Instant::now();
        loop {
            let before = front;
            let disconnected = match rx.recv_timeout(tick) {
                Ok((i, item)) => {
                    pending.insert(i, item);
                    while let Some(item) = pending.remove(&front) {
                        sink(front, item);
                        front += 1;
                    }
                    delivered.store(front, Ordering::Release);
                    false
                }
                Err(mpsc::RecvTimeoutError::Timeout) => false,
                Err(mpsc::RecvTimeoutError::Disconnected) => true,
            };
            if front > before || last_hook.elapsed() >= tick || disconnected {
                last_hook = Instant::now();
                if !cancelled && hook(front, total) {
                    cancelled = true;
                    stop.store(true, Ordering::Relaxed);
                }
            }
            if disconnected || cancelled {
                // the workers see `stop` before their next item; the scope waits for them
                return;
            }
        }
    });
    if cancelled {
        return Err(AbbError::Cancelled);
    }
    Ok(())
}
