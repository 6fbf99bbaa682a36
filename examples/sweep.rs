//! Excitation sweep of the default drive at 50/200/350 mm (paper 000, section 4): a
//! periodic random motor torque (one period of band-limited noise, repeated) drives the
//! time-domain drive (held in place by a weak position loop, so that its rigid-body mode does
//! not wander out of the travel); the applied torque and the motor angle are recorded and,
//! once the transient has died out, the FRF estimated with Welch's H1 over whole periods with a
//! rectangular window (leakage-free: every line exact, as in `tests/sim_acceptance.rs`); the
//! linear model's FRF of the same drive is drawn next to it in one Bode plot per position.
//!
//! Why not a long random record with a Hann window: at Δf = 1.5 Hz its resolution bias
//! flattened the lightly damped peaks (the 271 Hz axial–torsional peak at 350 mm came out with
//! coherence 0.93 and was not listed) and its leakage ripple split single peaks in two
//! (489.8/492.5 Hz at 350 mm against one linear peak at 490.9 Hz).
//!
//! Writes `out/sweep/frf_<mm>mm.csv` (time-domain H1 and the linear FRF, the FRF CSV of docs/formats.md with
//! an extra `source` column in a second file) and `out/sweep/bode_<mm>mm.svg`, and prints the
//! peaks per position in the layout of paper 000, Table 2.
//!
//! `cargo run --release --example sweep`

use feeddrive::linear::{Channel, LinearDrive, LinearOptions};
use feeddrive::report::{self, BodeSeries};
use feeddrive::sim::RandomTest;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use num_complex::Complex64;
use rayon::prelude::*;
use std::path::Path;

const DT: f64 = 2e-5;

/// Position [m], time-domain peaks [Hz], linear peaks [Hz].
type Peaks = (f64, Vec<f64>, Vec<f64>);
type AnyError = Box<dyn std::error::Error + Send + Sync>;
/// One period of the excitation and one Welch segment: Δf = 50 kHz / 32768 = 1.53 Hz.
const N_FFT: usize = 1 << 15;
/// Periods run for the transient (1.97 s: the hold loop's 76 ms and the lightest screw mode's
/// 1/(ζω) ≈ 0.34 s die out several times over) and periods averaged.
const SETTLE: usize = 3;
const AVERAGED: usize = 2;

/// Peaks of |H|·f² in [lo, hi] Hz that stand 20 % above the lowest value within ±8 % in
/// frequency on both sides (resonances, not ripples), where the coherence (if given) exceeds
/// 0.95 on the peak line and both neighbours.
fn peaks(f: &[f64], h: &[Complex64], coh: Option<&[f64]>, lo: f64, hi: f64) -> Vec<f64> {
    let m: Vec<f64> = h.iter().zip(f).map(|(z, f)| z.norm() * f * f).collect();
    let good = |i: usize| coh.is_none_or(|c| c[i - 1] > 0.95 && c[i] > 0.95 && c[i + 1] > 0.95);
    (1..f.len() - 1)
        .filter(|&i| f[i] >= lo && f[i] <= hi && m[i] > m[i - 1] && m[i] > m[i + 1] && good(i))
        .filter(|&i| {
            let side = |r: &mut dyn Iterator<Item = usize>| {
                r.take_while(|&j| (f[j] - f[i]).abs() <= 0.08 * f[i])
                    .map(|j| m[j])
                    .fold(f64::INFINITY, f64::min)
            };
            let left = side(&mut (0..i).rev());
            let right = side(&mut (i + 1..f.len()));
            m[i] > 1.2 * left && m[i] > 1.2 * right
        })
        .map(|i| {
            // parabolic interpolation of the peak of |H|·f² (accelerance-like, no 1/f² slope)
            let (a, b, c) = (m[i - 1], m[i], m[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            f[i] + d * (f[i + 1] - f[i])
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let model = feeddrive::model::samples::default_drive();
    let out = Path::new("out/sweep");
    let positions = [0.05, 0.2, 0.35];
    let n = N_FFT * (SETTLE + AVERAGED);
    // one progress bar per position (on stderr; hidden when it is not a terminal)
    let bars = MultiProgress::new();
    let style = ProgressStyle::with_template(
        "{prefix:>7} [{bar:40}] {percent:>3} % of {len} steps, {elapsed} (eta {eta})",
    )?
    .progress_chars("=> ");
    let bar_of: Vec<ProgressBar> = positions
        .iter()
        .map(|x| {
            let b = bars.add(ProgressBar::new(n as u64));
            b.set_style(style.clone());
            b.set_prefix(format!("{:.0} mm", x * 1e3));
            b
        })
        .collect();
    let results: Vec<Result<Peaks, String>> = positions
        .par_iter()
        .zip(bar_of.par_iter())
        .map(|(&x, bar)| {
            let run = || -> Result<Peaks, AnyError> {
                // the drive held by a weak position loop (3 Hz, as a servo holds an axis in a
                // test: open loop its rigid-body mode wanders out of the travel; the noise
                // starts at 20 Hz for the same reason), the noise faded in over 0.2 s; H1 from
                // the applied torque is the open-loop FRF
                let test = RandomTest {
                    input: "motor.torque".into(),
                    output: "motor.angle".into(),
                    rms: 0.3,
                    band_hz: (20.0, 1500.0),
                    dt: DT,
                    n_fft: N_FFT,
                    settle: SETTLE,
                    averaged: AVERAGED,
                    hold_hz: 3.0,
                    fade_s: 0.2,
                    seed: 7,
                };
                let est = test.run(&model, x, &|k| bar.inc(k))?.band(20.0, 1000.0);
                bar.finish();
                let lin = LinearDrive::new(&model, &LinearOptions::default())?;
                let sys = lin.at(x)?;
                let modal = sys.modes_below(0.0)?;
                let (ci, co) = (
                    Channel::parse("motor.torque")?,
                    Channel::parse("motor.angle")?,
                );
                let h_lin = sys.frf(&modal, &ci, &co, &est.freq_hz)?;
                let mm = (x * 1e3).round();
                let rows_td =
                    report::frf_rows(x, "motor.torque", "motor.angle", &est.freq_hz, &est.h);
                let rows_lin =
                    report::frf_rows(x, "motor.torque", "motor.angle", &est.freq_hz, &h_lin);
                report::write_atomic(
                    &out.join(format!("frf_time_domain_{mm}mm.csv")),
                    report::frf_csv(&rows_td).as_bytes(),
                )?;
                report::write_atomic(
                    &out.join(format!("frf_linear_{mm}mm.csv")),
                    report::frf_csv(&rows_lin).as_bytes(),
                )?;
                report::bode_svg(
                    &out.join(format!("bode_{mm}mm.svg")),
                    &format!("motor.angle / motor.torque at x_t = {mm} mm"),
                    "rad/(N·m)",
                    &[
                        BodeSeries {
                            label: "linear model".into(),
                            freq_hz: est.freq_hz.clone(),
                            h: h_lin.clone(),
                            dashed: false,
                        },
                        BodeSeries {
                            label: "time domain, H1 (periodic random)".into(),
                            freq_hz: est.freq_hz.clone(),
                            h: est.h.clone(),
                            dashed: true,
                        },
                    ],
                )?;
                Ok((
                    x,
                    peaks(&est.freq_hz, &est.h, Some(&est.coherence), 100.0, 1000.0),
                    peaks(&est.freq_hz, &h_lin, None, 100.0, 1000.0),
                ))
            };
            run().map_err(|e| e.to_string())
        })
        .collect();
    println!("peaks of motor.angle / motor.torque, 100–1000 Hz [Hz] (paper 000 Table 2 measured: 122/210/722, 123/211/723, 124/215/724)");
    println!("position   time domain (H1, coherence > 0.95)    linear model");
    for r in results {
        let (x, td, lin) = r?;
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|f| format!("{f:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!("{:>5.0} mm   {:<36}  {}", x * 1e3, fmt(&td), fmt(&lin));
    }
    println!(
        "wrote {} (wall time {:.1} s)",
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
