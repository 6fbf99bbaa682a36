//! The diagnosis' rates on realistic synthetic data (`feeddrive::diagnose::trials`): every
//! hidden effect of the vocabulary at a clear and a marginal size, null data and an effect
//! outside the vocabulary, each drawn `--draws` times (random scatter, noise, decoys), with an
//! absolute noise floor and flat modal damping, at 5 positions on 3 channel pairs.
//!
//! ```sh
//! cargo run --release --example diagnose_rates -- --draws 50          # modal tables
//! cargo run --release --example diagnose_rates -- --draws 10 --frf    # FRFs, identified
//! cargo run --release --example diagnose_rates -- --draws 10 --frf --no-amplitudes
//! ```
//!
//! `--no-amplitudes` switches the FRF amplitude features off (`amplitude_tolerance` 0; on by
//! default), to see what they add. `--case NAME` (repeatable) runs only the cases of that
//! hidden effect (`none` for the null data, `flexible frame behind the thrust bearing` out of
//! the vocabulary). `--scatter F` sets the truth's parameter scatter (uniform ±F on every
//! parameter, default 0.02; 0: the truth is the baseline plus the hidden effect, to see what the
//! scatter costs a strength). `--out DIR` (default `out/diagnose_rates`).
//!
//! Prints the Markdown table of the README and writes it with every draw's outcome to
//! `out/diagnose_rates/` (`rates.md`, `outcomes.csv`).

use feeddrive::diagnose::trials::{rate_table, run, standard_cases, Outcome, TrialOptions};
use feeddrive::model::samples::default_drive;
use rayon::prelude::*;
use std::fmt::Write as _;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut draws = 50u64;
    let mut frf = false;
    let mut amplitudes = true;
    let mut out = std::path::PathBuf::from("out/diagnose_rates");
    let mut only: Vec<String> = Vec::new();
    let mut perturb = TrialOptions::default().perturb;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--draws" => {
                draws = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .filter(|&n| n > 0)
                    .ok_or("--draws: expected a count ≥ 1")?;
            }
            "--frf" => frf = true,
            "--no-amplitudes" => amplitudes = false,
            "--case" => only.push(it.next().ok_or("--case: expected a case name")?.clone()),
            "--out" => out = it.next().ok_or("--out: expected a directory")?.into(),
            "--scatter" => {
                perturb = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .filter(|x: &f64| (0.0..0.5).contains(x))
                    .ok_or("--scatter: expected the truth's parameter scatter, a fraction in [0, 0.5), e.g. 0.02")?;
            }
            other => {
                return Err(format!(
                "unknown argument `{other}`; expected --draws N, --frf, --no-amplitudes, --case NAME, --scatter F, --out DIR"
            )
                .into())
            }
        }
    }
    let model = default_drive();
    let all = standard_cases();
    let cases: Vec<_> = all
        .iter()
        .filter(|c| only.is_empty() || only.contains(&c.name))
        .cloned()
        .collect();
    if cases.is_empty() {
        let names: std::collections::BTreeSet<&str> = all.iter().map(|c| c.name.as_str()).collect();
        return Err(format!(
            "--case: no case named {only:?}; the cases are {}",
            names.into_iter().collect::<Vec<_>>().join(", ")
        )
        .into());
    }
    let mut opts = TrialOptions {
        frf,
        perturb,
        ..TrialOptions::default()
    };
    if !amplitudes {
        opts.diagnose.amplitude_tolerance = 0.0;
    }
    let jobs: Vec<(usize, u64)> = (0..cases.len())
        .flat_map(|i| (0..draws).map(move |s| (i, 1000 + s)))
        .collect();
    let bar = indicatif::ProgressBar::new(jobs.len() as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} draws, {elapsed} (eta {eta})",
        )?,
    );
    let t0 = std::time::Instant::now();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(i, s)| {
            let o = run(&model, &cases[i], s, &opts).map(|r| r.0);
            bar.inc(1);
            o
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    let table = rate_table(&cases, &outcomes);
    println!(
        "{} draws per case, {} data{}, parameter scatter ±{:.1} %, {:.0} s\n\n{table}",
        draws,
        if frf {
            "FRF (identified)"
        } else {
            "modal-table"
        },
        if frf && !amplitudes {
            ", without FRF amplitudes"
        } else {
            ""
        },
        perturb * 100.0,
        t0.elapsed().as_secs_f64()
    );
    let dir = out.as_path();
    std::fs::create_dir_all(dir)?;
    let mut csv = String::from(
        "case,size,seed,decoys,verdict,effect,ambiguous_with,fitted,fitted_sigma,right,strength_ok,covered,data_limited\n",
    );
    for o in &outcomes {
        let _ = writeln!(
            csv,
            "{},{},{},{},{:?},{},{},{},{},{},{},{},{}",
            o.case,
            o.size.label(),
            o.seed,
            o.decoys
                .iter()
                .map(|e| e.id())
                .collect::<Vec<_>>()
                .join(" "),
            o.verdict,
            o.effect,
            o.ambiguous_with.join(" "),
            o.fitted.map_or(String::new(), |f| format!("{f:.6}")),
            o.fitted_sigma.map_or(String::new(), |f| format!("{f:.6}")),
            o.right,
            o.strength_ok,
            o.covered,
            o.data_limited
        );
    }
    feeddrive::report::write_atomic(&dir.join("rates.md"), table.as_bytes())?;
    feeddrive::report::write_atomic(&dir.join("outcomes.csv"), csv.as_bytes())?;
    eprintln!("wrote {}", dir.display());
    Ok(())
}
