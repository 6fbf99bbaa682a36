//! The `feeddrive` command line, one module per command: each parses its arguments,
//! validates every path and value, calls the library and prints. `src/bin/feeddrive.rs` only
//! calls [`main`].
//!
//! Exit codes: 0 success, 2 error (1 is reserved for "discrepancy found"). Errors are
//! `anyhow` chains of the library's typed errors, printed as one line `error: …` (a cause
//! that the message already quotes is not repeated).
//!
//! Every command checks its values and output paths before it computes anything (no output
//! may overwrite an input or another output; see `docs/limits.md` for the bounds), writes all
//! its files in one [`crate::report::OutputGroup`] (all or none) and prints to standard
//! output last. A closed standard output (`| head`) ends the program quietly with exit code
//! 0; any other failure to write it (`> /dev/full`) is an error, exit code 2. Messages on
//! standard error never panic.

mod common;
pub mod diagnose;
pub mod frf;
pub mod identify;
pub mod modes;
mod progress;
pub mod synth;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use common::ModelArgs;

/// The command line: `feeddrive <command> [options]`.
#[derive(Parser)]
#[command(
    name = "feeddrive",
    version,
    about = "Virtual prototyping of ball-screw feed drives"
)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub cmd: Cmd,
}

/// The commands.
#[derive(Subcommand)]
pub enum Cmd {
    /// Natural frequencies, damping ratios and dominant motions at table positions.
    Modes(modes::Args),
    /// FRF between two channels at table positions, as CSV (and a Bode plot).
    Frf(frf::Args),
    /// Identify modes (frequency, damping, participation) from measured FRFs (LSCF with a
    /// stabilisation diagram, LSFD residues, half-power and paper-000 damping cross-checks).
    Identify(identify::Args),
    /// Find where the model and measured data disagree, name the missing effect, add it and
    /// show the gap shrink (writes diagnosis.json, report.md, frequencies.svg, Bode plots and
    /// the updated model, updated_model.urdf and updated_model.json, into --out).
    Diagnose(diagnose::Args),
    /// Write synthetic "measured" data with hidden effects (for testing diagnose): FRFs or a
    /// modal table of the model with the effects switched on, scattered parameters and noise.
    Synth(synth::Args),
}

/// Run one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.cmd {
        Cmd::Modes(a) => modes::run(a),
        Cmd::Frf(a) => frf::run(a),
        Cmd::Identify(a) => identify::run(a),
        Cmd::Diagnose(a) => diagnose::run(a),
        Cmd::Synth(a) => synth::run(a),
    }
}

/// The error message of `e`: its chain joined by `: `, leaving out a cause that an outer
/// message already quotes (thiserror messages often include their source).
#[must_use]
pub fn message(e: &anyhow::Error) -> String {
    let mut s = String::new();
    for c in e.chain() {
        let t = c.to_string();
        if t.is_empty() || s.contains(&t) {
            continue;
        }
        if !s.is_empty() {
            s.push_str(": ");
        }
        s.push_str(&t);
    }
    // last resort against a huge value echoed whole (a 50 000-character channel name):
    // a word longer than 200 characters is cut
    if s.split(' ').any(|w| w.chars().count() > 200) {
        s = s
            .split(' ')
            .map(|w| {
                if w.chars().count() > 200 {
                    crate::limits::shorten(w).into_owned()
                } else {
                    w.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join(" ");
    }
    s
}

/// The whole program: parse `std::env::args`, run, print an error and map it to exit code 2.
#[must_use]
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // usage errors exit 2, --help and --version 0; a closed stream is not a panic
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<common::StdoutClosed>().is_some() => ExitCode::SUCCESS,
        Err(e) => {
            common::note(&format!("error: {}", message(&e)));
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_skip_quoted_causes_and_cut_huge_words() {
        #[derive(Debug, thiserror::Error)]
        #[error("outer: {0}")]
        struct Outer(#[source] std::io::Error);
        let io = std::io::Error::other("disk full");
        let e = anyhow::Error::new(Outer(io)).context("writing x.csv");
        assert_eq!(message(&e), "writing x.csv: outer: disk full");
        let e = anyhow::anyhow!("bad channel {}", "x".repeat(5000));
        let m = message(&e);
        assert!(m.len() < 100 && m.ends_with("(5000 characters)"), "{m}");
    }
}
