//! The `abbsim` command-line tool.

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
    Params,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Params => {
            let p = abbsim_core::Params::paper();
            let d = p.dimensional();
            #[allow(clippy::print_stdout)]
            {
                println!("{d:#?}");
                println!("omega0 = {} rad/s", p.omega0());
                println!("{:#?}", p.ratios());
            }
        }
    }
    std::process::ExitCode::SUCCESS
}
