//! The `abbsim` command-line tool: `abbsim <command> [options]`; `abbsim --help` lists them.
//!
//! Each subcommand lives in its own file (`cmd_*.rs`) with its `Args` and `run`.

mod cmd_params;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Dynamics and stability of automatic ball balancers on flexible rotors.
#[derive(Parser)]
#[command(name = "abbsim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the paper's baseline parameters (SI) and their ratios.
    Params(cmd_params::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Params(a) => cmd_params::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {e}");
            }
            ExitCode::from(2)
        }
    }
}
