//! Command-line interface: one file per subcommand. Run bare, `modescope`
//! opens the app on the built-in example model.

use clap::{Parser, Subcommand};

pub mod solve;

/// modescope: modes of rigid-body positioning systems, and why a model
/// disagrees with the shaker test.
#[derive(Debug, Parser)]
#[command(name = "modescope", version, about)]
pub struct Cli {
    /// What to do; with none, the app opens on the built-in example.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Natural frequencies and mode shapes of a model (and its static
    /// solution under gravity).
    Solve(solve::SolveArgs),
}

/// Parses the process arguments and runs the command.
pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Solve(args)) => solve::run(&args),
        None => open_app(None),
    }
}

fn open_app(_path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    anyhow::bail!("this build has no app yet; use a subcommand (see --help)")
}
