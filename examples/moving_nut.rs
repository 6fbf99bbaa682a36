//! Paper 002's headline, "a Bode plot from a white-noise excitation with the nut moving": the
//! default drive's table travels from 50 to 340 mm at 0.1 m/s while a band-limited random
//! motor torque excites it; Welch's H1 (torque → motor angle) over the moving record is drawn
//! next to the linear FRFs at the start, middle and end positions. The first axial–torsional
//! mode falls from about 307 to 272 Hz over the travel, so the moving estimate is smeared
//! between the stationary peaks.
//!
//! Two runs, in parallel, on the same feed motion (feed-forward of the rigid-body inertia during
//! a 10 mm acceleration, then of the guideway's viscous drag):
//!
//! * **noise**: with a tracking PD loop at 3 Hz (ζ = 0.7) closed around the feed motion, so
//!   that the noise does not push the table off its course (the FRF from the *applied* torque
//!   is the open-loop one, `y = G·u` whatever makes `u`); 0.3 N·m rms, 20–1500 Hz, faded in over 0.2 s; H1 with a Hann window, 8192-point
//!   segments (Δf = 2.44 Hz, 0.41 s or 41 mm of travel each), 50 % overlap, linear detrend
//!   (removes the feed motion's ramp of the angle), over the record after the acceleration.
//!   Its reference is the *travel-averaged* linear FRF: for a system that changes slowly
//!   against its modes' decay (here 1.2 % of the frequency per 1/(ζω)), the cross spectrum of a
//!   segment is `G(x(t))·S_uu` averaged over the segment with the window's weight `w²`, so H1
//!   estimates `Σ_k W_k G(x_k) / Σ_k W_k`, `W_k` the sum of `w²` of the segments over sample k
//!   (the frozen-time approximation). The estimator's own Hann smoothing (Δf against the
//!   mode's half-power bandwidth of about 7 Hz) comes on top of it.
//! * **kicks**: open loop (the loop's velocity feedback is a damper on the rotor: it raised
//!   the ring-downs' damping from 1.8 to 2.2 % and their frequency by 0.09 %); a 5 N·m, 0.4 ms
//!   half-sine torque impulse every 25 ms (alternating in sign, so that the feed speed stays);
//!   each 20 ms ring-down (2 mm of travel) of the transmission's elastic deflection
//!   `p·θ_motor − x_table` is fitted by damped exponentials ([`RingDownTracker`], as in
//!   `tests/sim_moving_nut.rs`), the strongest component below 800 Hz being the first
//!   axial–torsional mode; it is compared with the linear model's at the window's mid position
//!   (the lowest mode with ≥ 25 % of its kinetic energy in the rotor, table x, screw axial and
//!   torsion). Windows where another mode with ≥ 2 % of that energy lies within 6 % (the screw's
//!   lateral modes crossing it near 230–250 mm) are marked as veering.
//!
//! The step is h = 50 µs (fs = 20 kHz); the integrator is the trapezoidal rule, so the linear
//! FRFs are evaluated at its Tustin frequency ([`tustin_frequency_hz`], 0.07 % at 300 Hz) and the
//! fitted poles mapped back ([`tustin_to_continuous`]).
//!
//! Writes to `out/moving_nut/`: `bode.svg` (20–1000 Hz), `bode_zoom.svg` (|H|, 250–340 Hz) and `frf.csv` (frequency, the moving H1 and its
//! coherence, the travel-averaged linear FRF, the linear FRFs at 50, 195 and 340 mm: re/im each),
//! `tracked.svg` and `tracked.csv` (window mid position, estimated and linear frequency,
//! deviation, damping, veering flag).
//!
//! `cargo run --release --example moving_nut`

use feeddrive::excite::{
    tustin_frequency_hz, tustin_to_continuous, BandLimitedRandom, Detrend, Excitation,
    RingDownTracker, Welch, Window,
};
use feeddrive::linear::{Channel, LinearDrive, LinearOptions, Mode};
use feeddrive::model::{samples::default_drive, DriveModel};
use feeddrive::report::{self, BodeSeries, XySeries};
use feeddrive::sim::{FeedDrive, SimOptions};
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::path::Path;

type AnyError = Box<dyn std::error::Error + Send + Sync>;

/// Step [s].
const H: f64 = 5e-5;
/// Start and end of the travel [m], feed speed [m/s], acceleration distance [m].
const X0: f64 = 0.05;
const X1: f64 = 0.34;
const V_FEED: f64 = 0.1;
const S_ACC: f64 = 0.01;
/// Welch segment: Δf = 20 kHz / 8192 = 2.44 Hz.
const N_FFT: usize = 8192;
/// Impulse period [s], half-sine width [s], peak torque [N·m], ring-down window [s] (from
/// 1 ms after the impulse's end) and the pencil's threshold (see `tests/sim_moving_nut.rs`).
const PERIOD: f64 = 0.025;
const WIDTH: f64 = 4e-4;
const KICK: f64 = 5.0;
const WINDOW: f64 = 0.02;
const TOL: f64 = 3e-2;

/// The feed motion: reference angle and speed of the motor [rad, rad/s] and feed-forward
/// torque [N·m] at `t`, and the samples of the run.
struct Feed {
    p: f64,
    alpha: f64,
    t_acc: f64,
    inertia: f64,
    t_hold: f64,
    kp: f64,
    kd: f64,
    /// Steps at most: 1.2 × the planned time (the runs end at `X1`).
    n: usize,
}

impl Feed {
    fn new(model: &DriveModel, lin: &LinearDrive) -> Result<Self, AnyError> {
        let sys = lin.at(X0)?;
        let modal = sys.modes_below(1000.0)?;
        // rigid-body inertia seen by the motor: |θ/T(1 Hz)| = 1/(ω² J)
        let h1 = sys.frf(
            &modal,
            &Channel::parse("motor.torque")?,
            &Channel::parse("motor.angle")?,
            &[1.0],
        )?[0]
            .norm();
        let inertia = 1.0 / (TAU * TAU * h1);
        let p = model.screw.lead_per_rad();
        let alpha = V_FEED * V_FEED / (2.0 * S_ACC * p);
        let t_acc = V_FEED / (p * alpha);
        let wc = TAU * 3.0;
        let t_end = t_acc + (X1 - X0 - S_ACC) / V_FEED;
        Ok(Feed {
            p,
            alpha,
            t_acc,
            inertia,
            t_hold: model.guideway.axial_damping * V_FEED * p,
            kp: inertia * wc * wc,
            kd: 2.0 * 0.7 * wc * inertia,
            n: (1.2 * t_end / H).ceil() as usize,
        })
    }

    /// Torque [N·m] at `t` from the motor's angle and speed: feed-forward, and the hold loop
    /// if `hold`.
    fn torque(&self, t: f64, angle: f64, speed: f64, hold: bool) -> f64 {
        let (theta, omega, ff) = if t < self.t_acc {
            (
                0.5 * self.alpha * t * t,
                self.alpha * t,
                self.inertia * self.alpha,
            )
        } else {
            let w = V_FEED / self.p;
            (
                0.5 * self.alpha * self.t_acc * self.t_acc + w * (t - self.t_acc),
                w,
                self.t_hold,
            )
        };
        if hold {
            ff + self.kp * (theta - angle) + self.kd * (omega - speed)
        } else {
            ff
        }
    }
}

/// One run: the applied torque, the motor angle, the elastic deflection and the table position
/// after each step, with `extra(k)` added to the feed torque at step `k`; with the hold loop
/// closed if `hold`.
struct Record {
    torque: Vec<f64>,
    angle: Vec<f64>,
    deflection: Vec<f64>,
    x_t: Vec<f64>,
}

fn run(
    model: &DriveModel,
    feed: &Feed,
    hold: bool,
    extra: &dyn Fn(usize) -> f64,
    bar: &indicatif::ProgressBar,
) -> Result<Record, AnyError> {
    let mut d = FeedDrive::new(model, X0, &SimOptions::default())?;
    let mut r = Record {
        torque: Vec::with_capacity(feed.n),
        angle: Vec::with_capacity(feed.n),
        deflection: Vec::with_capacity(feed.n),
        x_t: Vec::with_capacity(feed.n),
    };
    for k in 0..feed.n {
        if d.table_position() >= X1 {
            return Ok(r);
        }
        if k % 1000 == 999 {
            bar.inc(1000);
        }
        let t = k as f64 * H;
        let u =
            feed.torque(t, d.output("motor.angle")?, d.output("motor.angvel")?, hold) + extra(k);
        d.set_input("motor.torque", u)?;
        d.step(H)?;
        let angle = d.output("motor.angle")?;
        r.torque.push(u);
        r.angle.push(angle);
        r.deflection
            .push(feed.p * angle - d.output("table.disp.x")?);
        r.x_t.push(d.table_position());
    }
    Err(format!(
        "the table reached only {:.1} mm, not {:.0} mm, in {:.2} s",
        d.table_position() * 1e3,
        X1 * 1e3,
        feed.n as f64 * H
    )
    .into())
}

/// Kinetic-energy share of the axial–torsional motion: rotor, table x, screw axial and torsion.
fn axial_torsional_share(m: &Mode) -> f64 {
    m.share(&feeddrive::linear::AXIAL_TORSIONAL_CHAIN)
}

/// One ring-down window: mid position [m], estimated and linear frequency [Hz], estimated
/// damping ratio, veering.
struct Tracked {
    x_mm: f64,
    f_est: f64,
    f_lin: f64,
    zeta: f64,
    veering: bool,
}

fn track(lin: &LinearDrive, r: &Record) -> Result<Vec<Tracked>, AnyError> {
    let per = (PERIOD / H).round() as usize;
    let skip = ((WIDTH + 1e-3) / H).round() as usize;
    let len = (WINDOW / H).round() as usize;
    let starts: Vec<usize> = (1..)
        .map(|w| w * per + skip - 1)
        .take_while(|&s| s + len < r.deflection.len())
        .collect();
    let tracker = RingDownTracker {
        fs: 1.0 / H,
        len,
        order: 16,
        tolerance: TOL,
        band_hz: (20.0, 800.0),
        max_damping: 0.1,
    };
    let windows = tracker.track(&r.deflection, &starts)?;
    windows
        .par_iter()
        .map(|w| {
            let m = w.mode.ok_or_else(|| {
                format!("no mode below 800 Hz in the window at sample {}", w.start)
            })?;
            let s = tustin_to_continuous(m.pole, H);
            let x_mid = r.x_t[w.start + len / 2];
            let modes = lin.at(x_mid)?.modes_below(1000.0)?.modes;
            let reference = modes
                .iter()
                .find(|m| axial_torsional_share(m) >= 0.25)
                .ok_or_else(|| format!("no axial–torsional mode below 1 kHz at {x_mid} m"))?;
            let rivals = modes
                .iter()
                .filter(|m| (m.freq_hz / reference.freq_hz - 1.0).abs() < 0.06)
                .filter(|m| axial_torsional_share(m) >= 0.02)
                .count();
            Ok(Tracked {
                x_mm: x_mid * 1e3,
                f_est: s.norm() / TAU,
                f_lin: reference.freq_hz,
                zeta: -s.re / s.norm(),
                veering: rivals > 1,
            })
        })
        .collect::<Result<Vec<_>, AnyError>>()
}

/// The peak of `|H|·f²` in `[lo, hi]` Hz and the band where it stays above the peak / √2.
fn hump(f: &[f64], h: &[Complex64], lo: f64, hi: f64) -> (f64, f64, f64) {
    let m: Vec<f64> = h.iter().zip(f).map(|(z, f)| z.norm() * f * f).collect();
    let idx: Vec<usize> = (0..f.len()).filter(|&i| f[i] >= lo && f[i] <= hi).collect();
    let &ip = idx
        .iter()
        .max_by(|&&a, &&b| m[a].total_cmp(&m[b]))
        .unwrap_or(&0);
    let half = m[ip] / 2f64.sqrt();
    let mut a = ip;
    while a > 0 && m[a - 1] >= half {
        a -= 1;
    }
    let mut b = ip;
    while b + 1 < f.len() && m[b + 1] >= half {
        b += 1;
    }
    (f[ip], f[a], f[b])
}

fn main() -> Result<(), AnyError> {
    let t0 = std::time::Instant::now();
    let model = default_drive();
    let lin = LinearDrive::new(&model, &LinearOptions::default())?;
    let feed = Feed::new(&model, &lin)?;
    let fs = 1.0 / H;
    let out = Path::new("out/moving_nut");

    let noise = BandLimitedRandom::new(20.0, 1500.0, 0.3, 7)?.generate(fs, feed.n)?;
    let fade = 0.2 / H;
    let per = (PERIOD / H).round() as usize;
    let width = (WIDTH / H).round() as usize;
    // progress of both runs in steps (drawn only on a terminal)
    let bar = indicatif::ProgressBar::new(2 * feed.n as u64).with_style(
        indicatif::ProgressStyle::with_template("{bar:40} {percent} % of the steps, {elapsed}")?,
    );
    let (noisy, kicked) = rayon::join(
        || {
            run(
                &model,
                &feed,
                true,
                &|k| (k as f64 / fade).min(1.0) * noise[k],
                &bar,
            )
        },
        || {
            run(
                &model,
                &feed,
                false,
                &|k| {
                    let (w, j) = (k / per, k % per);
                    let sign = if w % 2 == 0 { 1.0 } else { -1.0 };
                    if j < width {
                        sign * KICK * (PI * j as f64 / width as f64).sin()
                    } else {
                        0.0
                    }
                },
                &bar,
            )
        },
    );
    bar.finish_and_clear();
    let (noisy, kicked) = (noisy?, kicked?);
    let t_sim = t0.elapsed().as_secs_f64();

    // --- the Bode plot from the moving record
    let skip = ((feed.t_acc + 0.05) / H).round() as usize;
    let welch = Welch::new(N_FFT)
        .with_window(Window::Hann)
        .with_detrend(Detrend::Linear);
    let est = welch
        .h1(fs, &noisy.torque[skip..], &noisy.angle[skip..])?
        .band(20.0, 1000.0);
    let warped: Vec<f64> = est
        .freq_hz
        .iter()
        .map(|&f| tustin_frequency_hz(f, H))
        .collect();
    let (ci, co) = (
        Channel::parse("motor.torque")?,
        Channel::parse("motor.angle")?,
    );
    // W_k: the Hann weights w² of the segments over sample k, binned on a 5 mm grid
    let record = noisy.torque.len() - skip;
    let hop = N_FFT / 2;
    let segments = (record - N_FFT) / hop + 1;
    let w: Vec<f64> = (0..N_FFT)
        .map(|j| (PI * j as f64 / N_FFT as f64).sin().powi(4))
        .collect();
    let grid: Vec<f64> = (0..)
        .map(|i| X0 + 0.005 * i as f64)
        .take_while(|&x| x <= X1 + 0.0075)
        .collect();
    let mut weight = vec![0.0; grid.len()];
    for s in 0..segments {
        for (j, wj) in w.iter().enumerate() {
            let x = noisy.x_t[skip + s * hop + j];
            let g = (((x - X0) / 0.005).round() as usize).min(grid.len() - 1);
            weight[g] += wj;
        }
    }
    let frf_at = |x: f64| -> Result<Vec<Complex64>, AnyError> {
        let sys = lin.at(x)?;
        let modal = sys.modes_below(1000.0)?;
        Ok(sys.frf(&modal, &ci, &co, &warped)?)
    };
    let used: Vec<(f64, f64)> = grid
        .iter()
        .zip(&weight)
        .filter(|(_, &w)| w > 0.0)
        .map(|(&x, &w)| (x, w))
        .collect();
    let frfs = used
        .par_iter()
        .map(|&(x, _)| frf_at(x))
        .collect::<Result<Vec<_>, AnyError>>()?;
    let w_sum: f64 = used.iter().map(|u| u.1).sum();
    let h_avg: Vec<Complex64> = (0..warped.len())
        .map(|i| {
            used.iter()
                .zip(&frfs)
                .map(|(u, h)| h[i] * u.1)
                .sum::<Complex64>()
                / w_sum
        })
        .collect();
    let (x_a, x_m) = (noisy.x_t[skip], 0.5 * (noisy.x_t[skip] + X1));
    let stations = [X0, x_m, X1];
    let h_st = stations
        .par_iter()
        .map(|&x| frf_at(x))
        .collect::<Result<Vec<_>, AnyError>>()?;
    let mm = |x: f64| (x * 1e3).round();

    let mut series: Vec<BodeSeries> = stations
        .iter()
        .zip(&h_st)
        .map(|(&x, h)| BodeSeries {
            label: format!("linear, nut at {} mm", mm(x)),
            freq_hz: est.freq_hz.clone(),
            h: h.clone(),
            dashed: false,
        })
        .collect();
    series.push(BodeSeries {
        label: format!("linear, averaged over {}–{} mm", mm(x_a), mm(X1)),
        freq_hz: est.freq_hz.clone(),
        h: h_avg.clone(),
        dashed: true,
    });
    series.push(BodeSeries {
        label: format!("time domain, H1 with the nut moving at {V_FEED} m/s"),
        freq_hz: est.freq_hz.clone(),
        h: est.h.clone(),
        dashed: false,
    });
    let title = format!(
        "motor.angle / motor.torque, white noise, nut moving {}→{} mm",
        mm(x_a),
        mm(X1)
    );
    report::bode_svg(&out.join("bode.svg"), &title, "rad/(N·m)", &series)?;
    // the axial–torsional region on linear axes (magnitude only)
    let zoom: Vec<XySeries> = series
        .iter()
        .map(|s| XySeries {
            label: s.label.clone(),
            points: s
                .freq_hz
                .iter()
                .zip(&s.h)
                .filter(|(f, _)| (250.0..=340.0).contains(*f))
                .map(|(&f, z)| (f, 20.0 * z.norm().log10()))
                .collect(),
            dashed: s.dashed,
            markers: false,
        })
        .collect();
    report::xy_svg(
        &out.join("bode_zoom.svg"),
        &title,
        "frequency [Hz]",
        "|H| [dB re 1 rad/(N·m)]",
        &zoom,
    )?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut head = vec![
        "freq_hz".to_string(),
        "moving_re".into(),
        "moving_im".into(),
        "moving_coherence".into(),
        "travel_avg_re".into(),
        "travel_avg_im".into(),
    ];
    for &x in &stations {
        head.push(format!("linear_{}mm_re", mm(x)));
        head.push(format!("linear_{}mm_im", mm(x)));
    }
    csv.write_record(&head)?;
    for i in 0..est.freq_hz.len() {
        let mut row = vec![
            est.freq_hz[i],
            est.h[i].re,
            est.h[i].im,
            est.coherence[i],
            h_avg[i].re,
            h_avg[i].im,
        ];
        for h in &h_st {
            row.extend([h[i].re, h[i].im]);
        }
        csv.write_record(row.iter().map(|v| format!("{v:e}")))?;
    }
    report::write_atomic(&out.join("frf.csv"), &csv.into_inner()?)?;

    // --- the tracked frequency
    let tracked = track(&lin, &kicked)?;
    let pts = |f: &dyn Fn(&Tracked) -> f64| -> Vec<(f64, f64)> {
        tracked.iter().map(|t| (t.x_mm, f(t))).collect()
    };
    let veer: Vec<(f64, f64)> = tracked
        .iter()
        .filter(|t| t.veering)
        .map(|t| (t.x_mm, t.f_est))
        .collect();
    let mut xy = vec![
        XySeries {
            label: "linear model at the nut's position".into(),
            points: pts(&|t| t.f_lin),
            dashed: false,
            markers: false,
        },
        XySeries {
            label: "ring-down estimate (20 ms windows)".into(),
            points: pts(&|t| t.f_est),
            dashed: true,
            markers: true,
        },
    ];
    if !veer.is_empty() {
        xy.push(XySeries {
            label: "in the veering zone (lateral modes crossing)".into(),
            points: veer,
            dashed: false,
            markers: true,
        });
    }
    report::xy_svg(
        &out.join("tracked.svg"),
        &format!("first axial–torsional frequency, nut moving at {V_FEED} m/s"),
        "nut position x_t [mm]",
        "frequency [Hz]",
        &xy,
    )?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record([
        "position_mm",
        "estimate_hz",
        "linear_hz",
        "deviation_percent",
        "damping_ratio",
        "veering",
    ])?;
    for t in &tracked {
        csv.write_record([
            format!("{:.3}", t.x_mm),
            format!("{:.4}", t.f_est),
            format!("{:.4}", t.f_lin),
            format!("{:+.4}", 100.0 * (t.f_est / t.f_lin - 1.0)),
            format!("{:.5}", t.zeta),
            t.veering.to_string(),
        ])?;
    }
    report::write_atomic(&out.join("tracked.csv"), &csv.into_inner()?)?;

    // --- summary
    let dev = |t: &Tracked| 100.0 * (t.f_est / t.f_lin - 1.0);
    let worst = |veering: bool| {
        tracked
            .iter()
            .filter(|t| t.veering == veering)
            .max_by(|a, b| dev(a).abs().total_cmp(&dev(b).abs()))
    };
    let (first, last) = (&tracked[0], &tracked[tracked.len() - 1]);
    println!(
        "{} and {} steps, two runs in {t_sim:.1} s; H1 from {} Hann segments of {N_FFT} ({:.2} Hz lines), nut moving {}→{} mm",
        noisy.torque.len(),
        kicked.torque.len(),
        segments,
        fs / N_FFT as f64,
        mm(x_a),
        mm(X1)
    );
    println!(
        "tracked first axial–torsional frequency: {:.1} Hz at {:.0} mm → {:.1} Hz at {:.0} mm ({} windows)",
        first.f_est,
        first.x_mm,
        last.f_est,
        last.x_mm,
        tracked.len()
    );
    if let Some(t) = worst(false) {
        println!(
            "  worst deviation from the linear model outside the veering zone: {:+.3} % at {:.1} mm",
            dev(t),
            t.x_mm
        );
    }
    if let Some(t) = worst(true) {
        println!(
            "  in the veering zone ({} windows, {:.0}–{:.0} mm): worst {:+.3} % at {:.1} mm",
            tracked.iter().filter(|t| t.veering).count(),
            tracked
                .iter()
                .filter(|t| t.veering)
                .map(|t| t.x_mm)
                .fold(f64::INFINITY, f64::min),
            tracked
                .iter()
                .filter(|t| t.veering)
                .map(|t| t.x_mm)
                .fold(0.0, f64::max),
            dev(t),
            t.x_mm
        );
    }
    let band = (240.0, 340.0);
    for (label, h) in [
        (format!("linear at {} mm", mm(X0)), &h_st[0]),
        (format!("linear at {} mm", mm(x_m)), &h_st[1]),
        (format!("linear at {} mm", mm(X1)), &h_st[2]),
        ("linear, travel-averaged".to_string(), &h_avg),
        ("moving H1".to_string(), &est.h),
    ] {
        let (fp, fa, fb) = hump(&est.freq_hz, h, band.0, band.1);
        let i = est.freq_hz.iter().position(|&f| f == fp).unwrap_or(0);
        println!(
            "  {label:<26} axial–torsional peak of |H|·f² at {fp:6.1} Hz, −3 dB band {fa:6.1}–{fb:6.1} Hz, |H| {:6.1} dB",
            20.0 * h[i].norm().log10()
        );
    }
    let (lo, hi) = (band.0, band.1);
    let in_band = |i: &usize| est.freq_hz[*i] >= lo && est.freq_hz[*i] <= hi;
    // random error of |H1| (Bendat & Piersol, Random Data, 4th ed., Table 9.6):
    // ε = √(1 − γ²) / (|γ| √(2 n_d)), n_d the number of averages
    let (mut worst_db, mut at) = (0.0f64, 0.0);
    let (mut coh_min, mut lines, mut within) = (1.0f64, 0, 0);
    for i in (0..est.freq_hz.len()).filter(in_band) {
        let ratio = est.h[i].norm() / h_avg[i].norm();
        let db = 20.0 * ratio.log10();
        if db.abs() > worst_db.abs() {
            (worst_db, at) = (db, est.freq_hz[i]);
        }
        let g2 = est.coherence[i];
        coh_min = coh_min.min(g2);
        let eps = (1.0 - g2).max(0.0).sqrt() / (g2.sqrt() * (2.0 * segments as f64).sqrt());
        lines += 1;
        if ratio.ln().abs() <= 2.0 * eps {
            within += 1;
        }
    }
    println!(
        "  moving H1 against the travel-averaged linear FRF, {lo}–{hi} Hz: worst {worst_db:+.2} dB at {at:.1} Hz; coherence down to {coh_min:.3}; {within} of {lines} lines within 2ε (random error of H1)"
    );
    println!(
        "wrote {} (wall time {:.1} s)",
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
