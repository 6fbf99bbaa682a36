//! Identification on data as a modal test delivers them (issue 10): random draws of
//! `feeddrive::identify::realistic` — 3 channels, 10–1500 Hz at 0.5 Hz, flat 1.5 % modal
//! damping, 1.5 % relative noise plus an absolute floor of 0.2 % of each FRF's maximum, a
//! mass line, a mode above the band, and two close pairs (3–5 % apart, 100× visibility
//! differences between channels) per draw. The modes are drawn, not shaped.
//!
//! Criterion (issue 10): every mode whose peak stands ≥ 4× above the floor in some channel
//! is found (within 1 % in frequency) in ≥ 95 % of the cases; spurious modes (matching no
//! true mode) at most 0.2 per draw; frequency and damping errors bounded separately for the
//! modes ≥ 20× the floor and the weak ones. Measured numbers are printed
//! (`cargo test --test identify_realistic -- --nocapture`); the documented 50-seed run is
//! `FEEDDRIVE_SEEDS=50 cargo test --test identify_realistic -- --ignored documented_run
//! --nocapture` (`docs/identify_vs_sdypy.md`; measured there: 99.8 % of 590 modes found,
//! none spurious; on seeds 5001–5100, not looked at, 99.1 % of 1163, all in 90 draws, none
//! spurious). Seeds 1–24 here: 99.2 % of 264, none spurious.

use feeddrive::identify::realistic::{draw, score, Score};
use feeddrive::identify::{estimate_noise, identify_position, IdentifyOptions};

struct Totals {
    draws: usize,
    required: usize,
    found: usize,
    spurious: usize,
    all_found: usize,
    /// Modes the data can show ([`feeddrive::identify::realistic::Score::detectable`]).
    detectable: usize,
    detectable_found: usize,
    /// Draws with every such mode found.
    detectable_whole: usize,
    close_required: usize,
    close_found: usize,
    warned: usize,
    f_err: Vec<f64>,
    z_err: Vec<f64>,
    f_err_strong: Vec<f64>,
    z_err_strong: Vec<f64>,
}

/// With `FEEDDRIVE_CSV_DIR` set, each draw is written there for `tools/crosscheck_sdypy.py`:
/// `draw_<seed>.csv` (the FRF table), `truth_<seed>.csv` and `feeddrive_<seed>.csv`.
fn write_csv(seed: u64, d: &feeddrive::identify::realistic::Draw, found: &[(f64, f64)]) {
    use std::fmt::Write;
    let Some(dir) = std::env::var_os("FEEDDRIVE_CSV_DIR") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = String::from("position_m,input,output,freq_hz,re,im\n");
    for c in &d.data.channels {
        for (f, h) in c.freq_hz.iter().zip(&c.h) {
            let _ = writeln!(
                s,
                "{},{},{},{},{:e},{:e}",
                d.data.position_m, c.input, c.output, f, h.re, h.im
            );
        }
    }
    std::fs::write(dir.join(format!("draw_{seed}.csv")), s).unwrap();
    let mut t = String::from("freq_hz,damping_ratio,best_over_floor\n");
    for m in &d.modes {
        let _ = writeln!(
            t,
            "{},{},{}",
            m.freq_hz,
            m.damping_ratio,
            m.best_over_floor()
        );
    }
    std::fs::write(dir.join(format!("truth_{seed}.csv")), t).unwrap();
    let mut t = String::from("freq_hz,damping_ratio\n");
    for (f, z) in found {
        let _ = writeln!(t, "{f},{z}");
    }
    std::fs::write(dir.join(format!("feeddrive_{seed}.csv")), t).unwrap();
}

/// Draw `seed` and identify it at the default options: the draw, the result, and the
/// identified (frequency \[Hz\], damping ratio) pairs.
fn identified(
    seed: u64,
) -> (
    feeddrive::identify::realistic::Draw,
    feeddrive::identify::PositionModal,
    Vec<(f64, f64)>,
) {
    let d = draw(seed, 0.2);
    let r = identify_position(&d.data, &IdentifyOptions::default()).unwrap();
    let ident = r
        .modes
        .iter()
        .map(|m| (m.freq_hz, m.damping_ratio))
        .collect();
    (d, r, ident)
}

fn run(seeds: std::ops::Range<u64>) -> Totals {
    let mut t = Totals {
        draws: 0,
        required: 0,
        found: 0,
        spurious: 0,
        all_found: 0,
        detectable: 0,
        detectable_found: 0,
        detectable_whole: 0,
        close_required: 0,
        close_found: 0,
        warned: 0,
        f_err: Vec::new(),
        z_err: Vec::new(),
        f_err_strong: Vec::new(),
        z_err_strong: Vec::new(),
    };
    for seed in seeds {
        let (d, r, ident) = identified(seed);
        write_csv(seed, &d, &ident);
        let s: Score = score(&d.modes, &ident, 4.0);
        let close: Vec<_> = d
            .modes
            .iter()
            .filter(|m| m.close && m.best_over_floor() >= 4.0)
            .collect();
        t.close_required += close.len();
        t.close_found += close
            .iter()
            .filter(|m| !s.missed.iter().any(|x| x.0 == m.freq_hz))
            .count();
        t.draws += 1;
        t.required += s.required;
        t.found += s.found;
        t.spurious += s.spurious;
        t.all_found += usize::from(s.found == s.required);
        t.detectable += s.detectable;
        t.detectable_found += s.detectable_found;
        t.detectable_whole += usize::from(s.detectable_found == s.detectable);
        t.warned += usize::from(!r.warnings.is_empty());
        for &(f, z, p) in &s.errors {
            if p >= 20.0 {
                t.f_err_strong.push(f.abs());
                t.z_err_strong.push(z.abs());
            } else {
                t.f_err.push(f.abs());
                t.z_err.push(z.abs());
            }
        }
        println!(
            "seed {seed}: {}/{} found, {} spurious, {} identified; missed {:?}; warnings {}",
            s.found,
            s.required,
            s.spurious,
            r.modes.len(),
            s.missed
                .iter()
                .map(|(f, p)| format!("{f:.1} Hz ({p:.1}× floor)"))
                .collect::<Vec<_>>(),
            r.warnings.len()
        );
        if s.spurious > 0 {
            for m in &r.modes {
                if !d
                    .modes
                    .iter()
                    .any(|t| (t.freq_hz / m.freq_hz - 1.0).abs() < 0.01)
                {
                    println!(
                        "   spurious {:.2} Hz ζ {:.2} % over noise {:?}",
                        m.freq_hz,
                        m.damping_ratio * 100.0,
                        m.channels
                            .iter()
                            .map(|c| (c.peak_over_noise * 10.0).round() / 10.0)
                            .collect::<Vec<_>>()
                    );
                }
            }
        }
        for w in &r.warnings {
            println!("   warning: {w}");
        }
    }
    t
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn report(t: &mut Totals) {
    println!(
        "{} draws: {} of {} modes ≥ 4× the floor found ({:.1} %), all found in {} draws ({:.0} %); close-pair modes {} of {}; {} spurious ({:.2} per draw); {} draws with warnings",
        t.draws,
        t.found,
        t.required,
        100.0 * t.found as f64 / t.required as f64,
        t.all_found,
        100.0 * t.all_found as f64 / t.draws as f64,
        t.close_found,
        t.close_required,
        t.spurious,
        t.spurious as f64 / t.draws as f64,
        t.warned
    );
    println!(
        "modes the data can show (no other true mode within 1 %, ≥ 4× the whole noise, relative part and floor): {} of {} found ({:.1} %), all found in {} draws ({:.1} %)",
        t.detectable_found,
        t.detectable,
        100.0 * t.detectable_found as f64 / t.detectable as f64,
        t.detectable_whole,
        100.0 * t.detectable_whole as f64 / t.draws as f64
    );
    for (label, f, z) in [
        ("≥ 20× the floor", &mut t.f_err_strong, &mut t.z_err_strong),
        ("4–20× the floor", &mut t.f_err, &mut t.z_err),
    ] {
        println!(
            "errors of the found modes {label} ({}): frequency median {:.4} %, 95 % {:.4} %, max {:.4} %; damping median {:.2} %, 95 % {:.2} %, max {:.2} %",
            f.len(),
            quantile(f, 0.5) * 100.0,
            quantile(f, 0.95) * 100.0,
            quantile(f, 1.0) * 100.0,
            quantile(z, 0.5) * 100.0,
            quantile(z, 0.95) * 100.0,
            quantile(z, 1.0) * 100.0,
        );
    }
}

/// The noise estimated from the data is the noise put in: floor within 15 %, relative part
/// within 60 % (measured: up to +51 %; the floor dominates most lines, the relative part only the peaks).
#[test]
fn noise_is_estimated_from_the_data() {
    for seed in 1..=10 {
        let d = draw(seed, 0.2);
        for (c, fl) in d.data.channels.iter().zip(&d.floor) {
            let m = estimate_noise(&c.h);
            println!(
                "seed {seed} {}: floor {:.3} of true, relative {:.3} %",
                c.name(),
                m.floor / fl,
                m.relative * 100.0
            );
            assert!((m.floor / fl - 1.0).abs() < 0.15, "{m:?} vs floor {fl}");
            assert!((m.relative / 0.015 - 1.0).abs() < 0.6, "{m:?}");
        }
    }
}

/// Issue 10's identification criterion over 24 random draws: measured 262 of 264 modes,
/// all found in 22 of the 24 draws, no spurious mode (before the sub-bands held their
/// neighbours' modes: 257 of 264, the check was ≥ 95 % of the modes).
#[test]
fn every_mode_four_times_over_the_floor_is_found() {
    let mut t = run(1..25);
    report(&mut t);
    assert!(
        t.found as f64 >= 0.98 * t.required as f64,
        "{} of {}",
        t.found,
        t.required
    );
    assert!(
        t.all_found >= 20,
        "all modes found in {} draws",
        t.all_found
    );
    assert!(
        t.spurious as f64 <= 0.1 * t.draws as f64,
        "{} spurious",
        t.spurious
    );
    // 95 % of the modes ≥ 20× the floor: frequency within 0.1 %, damping within 10 %
    // (measured on seeds 1–24: 0.055 % and 5.9 %; 0.066 % and 5.5 % before)
    assert!(quantile(&mut t.f_err_strong, 0.95) < 1e-3);
    assert!(quantile(&mut t.z_err_strong, 0.95) < 0.10);
    // of the weak ones (4–20×): 0.6 % and 35 % (measured 0.26 % and 24 %; 0.50 % and 40 %
    // before the sub-bands held their neighbours' modes)
    assert!(quantile(&mut t.f_err, 0.95) < 6e-3);
    assert!(quantile(&mut t.z_err, 0.95) < 0.35);
}

/// The documented draws a rule of `src/identify/augment.rs` or `modal.rs` cites, each whole:
/// 1006 (a 31.1/32.0 Hz pair 0.9 Hz apart), 1039 (a stray pole refined onto a missed mode),
/// 1003 (a broad pole at the band's top, standing for a mode beyond it, bent a 935 Hz mode
/// while the damping bound was loose), 2021 (a new pole held at its window's fit), 2083 (the
/// flank of a mode above the band drew every proposal, until the top sub-band could hold a
/// pole beyond it), 2050 (a 53.7 Hz mode 5.2× the floor in one channel, diluted in the sum
/// of three until a window counts one channel alone), 4051 and 4060 (pairs 0.6 and 0.5 Hz
/// apart in different channels, two modes by their patterns), 4058 (a shadow pole beside a
/// 1408.6 Hz mode 497× the floor, one mode). Each: every mode ≥ 4× the floor found, none
/// spurious.
#[test]
fn the_draws_the_rules_cite_are_identified_whole() {
    for seed in [1003, 1006, 1039, 2021, 2050, 2083, 4051, 4058, 4060] {
        let (d, _, ident) = identified(seed);
        let s = score(&d.modes, &ident, 4.0);
        assert!(
            s.found == s.required && s.spurious == 0,
            "seed {seed}: {} of {} found, {} spurious, missed {:?}",
            s.found,
            s.required,
            s.spurious,
            s.missed
        );
    }
}

/// The documented run: `FEEDDRIVE_SEEDS` draws (default 50) from seed `FEEDDRIVE_FIRST_SEED`
/// (default 1001).
#[test]
#[ignore = "documented run, see the module doc"]
fn documented_run() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (n, first) = (
        env("FEEDDRIVE_SEEDS", 50),
        env("FEEDDRIVE_FIRST_SEED", 1001),
    );
    let mut t = run(first..first + n);
    report(&mut t);
}

/// Debugging aid: `FEEDDRIVE_SEED=12 cargo test --test identify_realistic -- --ignored one_seed --nocapture`.
#[test]
#[ignore = "debugging aid"]
fn one_seed() {
    let seed: u64 = std::env::var("FEEDDRIVE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let d = draw(seed, 0.2);
    for m in &d.modes {
        println!(
            "true {:.2} Hz over floor {:?}{}",
            m.freq_hz,
            m.peak_over_floor
                .iter()
                .map(|p| (p * 10.0).round() / 10.0)
                .collect::<Vec<_>>(),
            if m.close { " close" } else { "" }
        );
    }
    let mut o = IdentifyOptions::default();
    if let Ok(b) = std::env::var("FEEDDRIVE_BAND") {
        let v: Vec<f64> = b.split(',').map(|x| x.parse().unwrap()).collect();
        o.band = Some((v[0], v[1]));
    }
    if std::env::var_os("FEEDDRIVE_UNIFORM").is_some() {
        o.weighting = feeddrive::identify::Weighting::Uniform;
    }
    if let Ok(n) = std::env::var("FEEDDRIVE_ORDER") {
        o.max_order = n.parse().unwrap();
    }
    let r = identify_position(&d.data, &o).unwrap();
    for m in &r.modes {
        println!(
            "found {:.2} Hz ζ {:.3} % stable {} over noise {:?}",
            m.freq_hz,
            m.damping_ratio * 100.0,
            m.stable_count,
            m.channels
                .iter()
                .map(|c| (c.peak_over_noise * 10.0).round() / 10.0)
                .collect::<Vec<_>>()
        );
    }
    if std::env::var_os("FEEDDRIVE_DIAGRAM").is_some() {
        for p in &r.diagram.poles {
            if p.freq_hz > 340.0 && p.freq_hz < 480.0 {
                println!(
                    "  order {} {:.2} Hz ζ {:.3} % {:?}",
                    p.order,
                    p.freq_hz,
                    p.damping_ratio * 100.0,
                    p.status
                );
            }
        }
    }
    for f in &r.fit {
        println!(
            "fit {}: {:.2}× noise, {:?}",
            f.channel, f.rms_over_noise, f.noise
        );
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
}
