//! The `flexarm` command-line tool: impulsive and finite motion of a flexible arm.
//!
//! `main` returns an exit code from `run() -> anyhow::Result`: 0 on success, 1 when a
//! simulation stopped early (its partial output written) or some points of a sweep
//! failed (their rows written), 2 on any other error (bad input, an output directory in
//! use by another run included), printing the error chain on one line with each cause
//! said once ([`chain`]).

mod commands;
mod format;
mod heartbeat;
mod output;
mod plot;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Impulsive and finite motion of a flexible robot arm capturing or hitting an object
/// (Kövecses & Cleghorn, J. Sound Vib. 269 (2004) 183–195).
#[derive(Debug, Parser)]
#[command(name = "flexarm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Post-event velocities: continuous (analytical) and finite-element solutions side by side.
    Impulse {
        /// Scenario file (TOML); the paper's experiment when omitted.
        scenario: Option<PathBuf>,
        /// Number of finite elements (overrides discretization.elements).
        #[arg(long)]
        elements: Option<usize>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// FE impulsive solution for several element counts against the continuous one
    /// (errors, observed orders, Richardson estimates). Without a scenario: the paper's Table 1.
    Convergence {
        /// Scenario file (TOML); the paper's experiment (Table 1) when omitted.
        scenario: Option<PathBuf>,
        /// Comma-separated element counts.
        #[arg(long, value_delimiter = ',', default_value = "5,10,15,20")]
        elements: Vec<usize>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Natural frequencies and mode shapes after the event: exact and finite-element side by side.
    Modes(commands::modes::ModesArgs),
    /// Finite motion after the event (the paper's Figs. 2–3): trajectory CSV, summary
    /// JSON and plots in the output directory. Exit status 1 if the integration stops early.
    Simulate {
        /// Scenario file (TOML); the paper's experiment when omitted.
        scenario: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out/simulate")]
        out: PathBuf,
        /// Number of finite elements (overrides discretization.elements).
        #[arg(long)]
        elements: Option<usize>,
        /// Integrator: auto (exact where the scenario allows, else radau5), exact, radau5, dopri5
        /// or dop853 (overrides simulation.integrator).
        #[arg(long, value_name = "NAME", value_parser = commands::simulate::integrator_parser())]
        integrator: Option<flexarm::dynamics::Integrator>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// The event (and with --simulate the finite motion) over a grid of scenario
    /// parameters, in parallel: sweep.csv, resumable and shardable; --merge joins the
    /// shards' outputs.
    Sweep(commands::sweep::SweepArgs),
    /// The reproduction of the paper as one self-contained HTML page (DIR/index.html).
    Report(commands::report::ReportArgs),
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Impulse {
            scenario,
            elements,
            json,
        } => commands::impulse::run(scenario.as_deref(), elements, json),
        Command::Convergence {
            scenario,
            elements,
            json,
        } => commands::convergence::run(scenario.as_deref(), &elements, json),
        Command::Modes(args) => commands::modes::run(&args),
        Command::Simulate {
            scenario,
            out,
            elements,
            integrator,
            quiet,
        } => commands::simulate::run(scenario.as_deref(), &out, elements, integrator, quiet),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Report(args) => commands::report::run(&args),
    }
}

/// A reader that closes our stdout early (`flexarm convergence | head -3`) ends the run
/// quietly with status 141 (128 + SIGPIPE), as it does a C tool: Rust ignores SIGPIPE,
/// and `print!` then panics on the EPIPE error (regression test
/// `tests/regression_broken_pipe.rs`).
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

/// The error and its causes on one line, `a: b: c`, each cause said once: a cause whose
/// text the message already holds (a library error that quotes its source, or a context
/// that repeats it) is not appended again, and neither is a line break.
fn chain(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if text.is_empty() || line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            let partial =
                e.is::<commands::simulate::Incomplete>() || e.is::<commands::sweep::PartlyFailed>();
            ExitCode::from(if partial { 1 } else { 2 })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::chain;

    const LEAF: &str = "matrix is not positive definite (pivot NaN at row 0)";

    #[test]
    fn a_cause_quoted_by_its_parent_is_said_once() {
        // Regression (issue 11): "…: matrix is not positive definite (pivot NaN at row
        // 0): matrix is not positive definite (pivot NaN at row 0)", a library error
        // whose message quoted its source.
        let e = anyhow::anyhow!(LEAF)
            .context(format!("finite-element mass matrix: {LEAF}"))
            .context("x.toml: finite-element solution");
        assert_eq!(
            chain(&e),
            format!("x.toml: finite-element solution: finite-element mass matrix: {LEAF}")
        );
        let plain = anyhow::anyhow!(LEAF).context("outer");
        assert_eq!(chain(&plain), format!("outer: {LEAF}"));
    }
}
