//! The one `abbsim` command line: `abbsim <command> [options]`; `abbsim --help` lists them.
//!
//! [`run`] (and [`run_with`], which takes the caller's [`Host`]) holds every subcommand. Two
//! entry points call it, so they accept the same commands and options and write the same files:
//!
//! - the cargo binary `abbsim` (`cargo run -p abbsim-cli --bin abbsim -- ...`), with
//!   [`Host::standalone`];
//! - the Python extension (`abbsim._abbsim._cli_main`), behind the console script `abbsim` that
//!   `pip install .` installs and `python -m abbsim`. Its host releases the GIL, polls Python's
//!   signal handlers from [`Host::cancel`] (so Ctrl-C interrupts long subcommands) and draws the
//!   figures of `reproduce` with the package's matplotlib code.
//!
//! `reproduce`'s options are parsed and validated here ([`cmd_reproduce`]); its work (maps,
//! responses, run-up, Campbell, basin, matplotlib figures, summary) is the Python package's
//! `abbsim._reproduce`, reached through [`Host::reproduce`]. The cargo binary runs it with the
//! Python that has abbsim installed (`$ABBSIM_PYTHON`, default `python3`), or says that
//! `reproduce` needs `pip install '.[plot]'`.
//!
//! Each subcommand lives in its own file (`cmd_*.rs`) with its `Args` and `run`. Errors are
//! printed as `error: ...` on stderr with exit code 2; output files are written only where
//! asked (`--out`), and never on a bad option: sizes and output paths are checked before any
//! work. clap and indicatif are used only here, never by the analyses.

/// `println!` that ignores a closed stdout (e.g. `abbsim stability | head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

mod cmd_basin;
mod cmd_campbell;
mod cmd_continue;
mod cmd_figures;
mod cmd_map;
mod cmd_onset;
mod cmd_params;
pub mod cmd_reproduce;
mod cmd_runup;
mod cmd_simulate;
mod cmd_stability;
pub mod figures;
mod progress;
mod system_arg;

use std::ffi::OsString;
use std::io::Write as _;

use abbsim_core::AbbError;
use abbsim_sweep::write::WriteError;
use clap::{Parser, Subcommand};

pub use cmd_reproduce::ReproduceOptions;

/// Dynamics and stability of automatic ball balancers on flexible rotors.
#[derive(Parser)]
#[command(
    name = "abbsim",
    version,
    about = "Dynamics and stability of automatic ball balancers on flexible rotors."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the paper's baseline parameters (SI) and their ratios.
    Params(cmd_params::Args),
    /// Stability map over two parameters: CSV, NPY, JSON metadata and a PNG.
    Map(cmd_map::Args),
    /// The five stability maps of the paper's figures 3 and 4.
    Figures(cmd_figures::Args),
    /// Stability of the balanced state at one parameter set: verdict, abscissa, eigenvalues.
    Stability(cmd_stability::Args),
    /// Every unstable/stable transition along omega/omega0.
    Onset(cmd_onset::Args),
    /// Campbell diagram (whirl frequencies, whirl, damping) and critical speeds, CSV and PNG.
    Campbell(cmd_campbell::Args),
    /// Time response from the paper's initial state (or a given one), as CSV and PNG.
    Simulate(cmd_simulate::Args),
    /// Run-up through the critical speeds: a spin ramp then a hold, as CSV and PNG.
    Runup(cmd_runup::Args),
    /// Basin of attraction over two initial coordinates: outcome per start, CSV, NPY, JSON, PNG.
    Basin(cmd_basin::Args),
    /// Equilibrium branch in one parameter: CSV of the branch, JSON of its special points, PNG.
    Continue(cmd_continue::Args),
    /// The paper's figures 3-7 (matplotlib), run-up, Campbell, basin and summary.md/json.
    Reproduce(cmd_reproduce::Args),
}

/// Any failure of a subcommand.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A parameter, an option or a computation failed.
    #[error(transparent)]
    Abb(#[from] AbbError),
    /// An output file could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The host's part of a subcommand (e.g. `reproduce`'s figures) failed; the message says
    /// why.
    #[error("{0}")]
    Host(String),
    /// The host asked to stop (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
}

/// Exit code of a failed subcommand (bad option, failed computation, unwritable file).
pub const EXIT_ERROR: i32 = 2;

/// Exit code after an interruption (128 + SIGINT, as a shell reports it).
pub const EXIT_INTERRUPTED: i32 = 130;

/// What the caller of [`run_with`] provides.
pub struct Host<'a> {
    /// Polled between chunks of long work (map and basin chunks, integration steps,
    /// continuation steps, onset brackets); `true` stops the subcommand with
    /// [`CliError::Interrupted`].
    pub cancel: &'a dyn Fn() -> bool,
    /// Runs `reproduce` once its options are valid; returns the exit code.
    pub reproduce: &'a dyn Fn(&ReproduceOptions) -> Result<i32, CliError>,
}

impl Host<'static> {
    /// The cargo binary's host: never cancels (Ctrl-C ends the process), and runs
    /// `reproduce` in the Python that has the package installed.
    pub fn standalone() -> Self {
        Host {
            cancel: &|| false,
            reproduce: &cmd_reproduce::run_in_python,
        }
    }
}

impl Host<'_> {
    /// A cancel hook for the kernels (`FnMut() -> bool`).
    fn cancelled(&self) -> bool {
        (self.cancel)()
    }
}

/// Refuse an output folder `--<option> DIR` that cannot be created: DIR or the nearest of its
/// ancestors that exists must be a folder. Checked before any work, so that a bad option
/// writes nothing.
fn check_output_dir(option: &str, dir: &std::path::Path) -> Result<(), CliError> {
    let mut up = Some(dir);
    while let Some(d) = up {
        if d.as_os_str().is_empty() {
            break; // a relative path: its base is the working folder
        }
        if d.exists() {
            if !d.is_dir() {
                return Err(AbbError::option(
                    option,
                    dir.display(),
                    format!("`{}` exists and is not a folder", d.display()),
                )
                .into());
            }
            break;
        }
        up = d.parent();
    }
    Ok(())
}

/// Refuse an output file `--<option> FILE` that cannot be written: its folder must exist and
/// FILE must not be a folder. Checked before any work, so that a bad option writes nothing.
fn check_output_file(option: &str, file: &std::path::Path) -> Result<(), CliError> {
    if file.as_os_str().is_empty() || file.is_dir() {
        return Err(
            AbbError::option(option, file.display(), "must name a file, not a folder").into(),
        );
    }
    let folder = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => return Ok(()), // in the working folder
    };
    if !folder.is_dir() {
        return Err(AbbError::option(
            option,
            file.display(),
            format!("the folder `{}` does not exist", folder.display()),
        )
        .into());
    }
    Ok(())
}

/// Map [`AbbError::Cancelled`] (raised by a kernel when [`Host::cancel`] said stop) to
/// [`CliError::Interrupted`].
fn interrupted(e: AbbError) -> CliError {
    match e {
        AbbError::Cancelled => CliError::Interrupted,
        other => CliError::Abb(other),
    }
}

/// Run the command line `argv` (program name first) with the standalone host; returns the exit
/// code: 0 on success (and for `--help`/`--version`), 2 on an error (printed as `error: ...`
/// on stderr), 130 when interrupted.
pub fn run<I, T>(argv: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run_with(argv, &Host::standalone())
}

/// Run the command line `argv` (program name first) with the caller's `host`; the exit codes
/// of [`run`]. Never exits the process and never panics on input.
pub fn run_with<I, T>(argv: I, host: &Host<'_>) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(argv) {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are "errors" of clap that go to stdout with code 0
            let _ = e.print();
            return e.exit_code();
        }
    };
    let result = match cli.command {
        Command::Params(a) => cmd_params::run(a).map_err(CliError::from),
        Command::Map(a) => cmd_map::run(a, host),
        Command::Figures(a) => cmd_figures::run(a, host),
        Command::Stability(a) => cmd_stability::run(a),
        Command::Onset(a) => cmd_onset::run(a, host),
        Command::Simulate(a) => cmd_simulate::run(a, host),
        Command::Campbell(a) => cmd_campbell::run(a, host),
        Command::Runup(a) => cmd_runup::run(a, host),
        Command::Basin(a) => cmd_basin::run(a, host),
        Command::Continue(a) => cmd_continue::run(a, host),
        Command::Reproduce(a) => cmd_reproduce::run(a, host),
    };
    let _ = std::io::stdout().lock().flush();
    match result {
        Ok(code) => code,
        Err(CliError::Interrupted) => {
            let _ = writeln!(std::io::stderr().lock(), "interrupted");
            EXIT_INTERRUPTED
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr().lock(), "error: {e}");
            EXIT_ERROR
        }
    }
}
