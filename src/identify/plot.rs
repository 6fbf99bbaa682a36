//! The stabilisation diagram as SVG (plotters, SVG backend only): poles per order over
//! frequency, the identified modes as vertical lines, and the FRF magnitudes behind them.

use super::{PoleStatus, PositionFrfs, PositionModal};
use crate::report::{write_atomic, ReportError};
use plotters::prelude::*;
use std::path::Path;

fn perr(path: &Path, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        file: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The tolerances of the diagram's markers: the analysts' (PolyMAX diagrams, Peeters et al.
/// 2004): 0.5 % in frequency, 5 % in damping, MAC 0.98, whatever the selection's
/// ([`super::IdentifyOptions::freq_tol`]).
pub const DISPLAY_TOLERANCES: super::Tolerances = super::Tolerances {
    freq_tol: 0.005,
    damping_tol: 0.05,
    min_mac: 0.98,
};

/// The marker class of pole `k` of `poles` by [`DISPLAY_TOLERANCES`]: against the nearest pole
/// of the previous order present, with the MAC the diagram holds for that pair (not a number:
/// one channel, judged without shape).
fn display_status(poles: &[super::DiagramPole], orders: &[usize], k: usize) -> PoleStatus {
    let t = DISPLAY_TOLERANCES;
    let p = &poles[k];
    let Some(prev) = orders.iter().copied().filter(|&o| o < p.order).max() else {
        return PoleStatus::New;
    };
    let near = poles.iter().filter(|q| q.order == prev).min_by(|a, b| {
        (a.freq_hz - p.freq_hz)
            .abs()
            .total_cmp(&(b.freq_hz - p.freq_hz).abs())
    });
    let Some(q) = near.filter(|q| (q.freq_hz / p.freq_hz - 1.0).abs() < t.freq_tol) else {
        return PoleStatus::New;
    };
    let damping = (q.damping_ratio / p.damping_ratio - 1.0).abs() < t.damping_tol;
    // stable in frequency and damping, not in shape, is drawn as stable in frequency only
    match super::stabilisation::classify(damping, p.mac, t.min_mac) {
        PoleStatus::StableDamping => PoleStatus::StableFrequency,
        s => s,
    }
}

/// The FRF overlay: the sum of `|H|` over the channels in dB, re 1 in the data's unit when
/// every channel has the same kind of output and none is a drive channel, else of each
/// channel's `|H|` over its rms (channels of different units). Returns the curve and the
/// axis label.
fn overlay(data: &PositionFrfs, f0: f64, f1: f64) -> (Vec<(f64, f64)>, String) {
    let same = data
        .channels
        .iter()
        .all(|c| !c.is_drive_channel() && c.output_order() == data.channels[0].output_order());
    let mut sum: std::collections::BTreeMap<u64, (f64, f64)> = Default::default();
    for c in &data.channels {
        let rms = if same {
            1.0
        } else {
            let n = c.h.len().max(1) as f64;
            (c.h.iter().map(|z| z.norm_sqr()).sum::<f64>() / n)
                .sqrt()
                .max(1e-300)
        };
        for (f, z) in c.freq_hz.iter().zip(&c.h) {
            if *f >= f0 && *f <= f1 {
                let e = sum.entry(f.to_bits()).or_insert((*f, 0.0));
                e.1 += z.norm() / rms;
            }
        }
    }
    let mut pts: Vec<(f64, f64)> = sum
        .into_values()
        .map(|(f, v)| (f, 20.0 * v.max(1e-300).log10()))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let label = if same {
        let unit = ["receptance", "mobility", "accelerance"]
            [usize::from(data.channels[0].output_order().min(2))];
        format!("sum of |{unit}| [dB re 1 SI unit]")
    } else {
        "sum of |H|/rms(|H|) [dB]".to_string()
    };
    (pts, label)
}

/// Write the stabilisation diagram of `result` (identified from `data`) to `path`
/// atomically: model order (integers) on the left axis, poles as in the literature (green
/// filled circles stable in frequency, damping and shape, orange triangles stable in frequency
/// and shape, blue open circles stable in frequency but not in shape, grey crosses new, by
/// [`DISPLAY_TOLERANCES`]), red lines the
/// identified modes, the sum of the channels' FRF magnitudes in dB on the right axis, the
/// legend beside the plot and the title from the data ([`PositionModal::label`]).
pub fn stabilisation_svg(
    path: &Path,
    result: &PositionModal,
    data: &PositionFrfs,
) -> Result<(), ReportError> {
    let (f0, f1) = result.band_hz;
    let n_max = result.diagram.orders.iter().copied().max().unwrap_or(2) as f64;
    let (frf, frf_label) = overlay(data, f0, f1);
    let (lo, hi) = frf
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        ((lo / 10.0).floor() * 10.0, (hi / 10.0).ceil() * 10.0)
    } else {
        (-1.0, 1.0)
    };
    let green = RGBColor(44, 160, 44);
    let blue = RGBColor(31, 119, 180);
    let grey = RGBColor(140, 140, 140);
    let orange = RGBColor(255, 127, 14);
    let poles = &result.diagram.poles;
    let status: Vec<PoleStatus> = (0..poles.len())
        .map(|k| display_status(poles, &result.diagram.orders, k))
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let (main, side) = root.split_horizontally(880);
        let mut ch = ChartBuilder::on(&main)
            .caption(
                format!("stabilisation diagram, {}", result.label),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .right_y_label_area_size(60)
            .build_cartesian_2d(f0..f1, 0.0..n_max + 2.0)
            .map_err(|e| perr(path, e))?
            .set_secondary_coord(f0..f1, lo..hi);
        ch.configure_mesh()
            .disable_x_mesh()
            .y_max_light_lines(0)
            .x_desc("frequency [Hz]")
            .y_desc("model order")
            .x_label_formatter(&|v| crate::report::axes::tick_label(*v))
            .y_label_formatter(&|v| format!("{:.0}", v))
            .draw()
            .map_err(|e| perr(path, e))?;
        ch.configure_secondary_axes()
            .y_desc(frf_label.as_str())
            .y_label_formatter(&|v| format!("{:.0}", v))
            .draw()
            .map_err(|e| perr(path, e))?;
        ch.draw_secondary_series(LineSeries::new(
            frf.iter().copied(),
            RGBColor(90, 90, 90).stroke_width(1),
        ))
        .map_err(|e| perr(path, e))?;
        for m in &result.modes {
            ch.draw_series(LineSeries::new(
                [(m.freq_hz, 0.0), (m.freq_hz, n_max + 2.0)],
                RED.mix(0.5).stroke_width(1),
            ))
            .map_err(|e| perr(path, e))?;
        }
        let sel = |s: PoleStatus| {
            poles
                .iter()
                .zip(&status)
                .filter(move |(_, st)| **st == s)
                .map(|(p, _)| (p.freq_hz, p.order as f64))
        };
        ch.draw_series(sel(PoleStatus::New).map(|p| Cross::new(p, 2, grey.stroke_width(1))))
            .map_err(|e| perr(path, e))?;
        ch.draw_series(sel(PoleStatus::StableFrequency).map(|p| Circle::new(p, 3, blue)))
            .map_err(|e| perr(path, e))?;
        ch.draw_series(
            sel(PoleStatus::StableVector).map(|p| TriangleMarker::new(p, 4, orange.filled())),
        )
        .map_err(|e| perr(path, e))?;
        ch.draw_series(sel(PoleStatus::Stable).map(|p| Circle::new(p, 3, green.filled())))
            .map_err(|e| perr(path, e))?;
        // legend beside the plot
        let font = ("sans-serif", 13).into_font().color(&BLACK);
        let t = DISPLAY_TOLERANCES;
        let rows: [(String, u8); 6] = [
            (
                format!(
                    "stable: Δf < {} %, Δζ < {} %, MAC ≥ {}",
                    (t.freq_tol * 1e4).round() / 1e2,
                    (t.damping_tol * 1e4).round() / 1e2,
                    t.min_mac
                ),
                0,
            ),
            ("stable in frequency and shape".into(), 5),
            ("stable in frequency, not in shape".into(), 1),
            ("new (not stable in frequency)".into(), 2),
            ("identified mode".into(), 3),
            ("FRF sum (right axis, dB)".into(), 4),
        ];
        for (i, (label, kind)) in rows.iter().enumerate() {
            let y = 70 + 22 * i as i32;
            let r = match kind {
                0 => side.draw(&Circle::new((16, y), 4, green.filled())),
                5 => side.draw(&TriangleMarker::new((16, y), 5, orange.filled())),
                1 => side.draw(&Circle::new((16, y), 4, blue)),
                2 => side.draw(&Cross::new((16, y), 3, grey.stroke_width(1))),
                3 => side.draw(&PathElement::new(
                    vec![(6, y), (26, y)],
                    RED.mix(0.5).stroke_width(2),
                )),
                _ => side.draw(&PathElement::new(
                    vec![(6, y), (26, y)],
                    RGBColor(90, 90, 90).stroke_width(1),
                )),
            };
            r.map_err(|e| perr(path, e))?;
            side.draw(&Text::new(label.clone(), (34, y - 7), font.clone()))
                .map_err(|e| perr(path, e))?;
        }
        side.draw(&Text::new(
            format!(
                "{} modes, orders {}–{}",
                result.modes.len(),
                result.diagram.orders.first().copied().unwrap_or(0),
                n_max as usize
            ),
            (6, 70 + 22 * 7),
            font.clone(),
        ))
        .map_err(|e| perr(path, e))?;
        root.present().map_err(|e| perr(path, e))?;
    }
    write_atomic(path, svg.as_bytes())
}

/// Write the autoMAC of `shapes` as an SVG matrix to `path` atomically: one square per pair of
/// modes, white (0) to black (1), with its value; modes labelled by frequency; `title` above.
pub fn mac_svg(path: &Path, shapes: &super::ModalShapes, title: &str) -> Result<(), ReportError> {
    use std::fmt::Write;
    let n = shapes.modes.len().max(1);
    let cell = (480 / n).clamp(24, 80);
    let (left, top) = (110usize, 70usize);
    let (w, h) = (left + n * cell + 30, top + n * cell + 90);
    let mut s = String::new();
    let esc = |t: &str| {
        t.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="28" font-size="17" text-anchor="middle">autoMAC, {}</text>"#,
        w / 2,
        esc(title)
    );
    for (a, row) in shapes.auto_mac.iter().enumerate() {
        for (b, &v) in row.iter().enumerate() {
            let g = (255.0 * (1.0 - v.clamp(0.0, 1.0))).round() as u8;
            let (x, y) = (left + b * cell, top + a * cell);
            let _ = writeln!(
                s,
                r#"<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="rgb({g},{g},{g})" stroke="grey" stroke-width="0.5"/>"#
            );
            let fg = if v > 0.5 { "white" } else { "black" };
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" font-size="{}" text-anchor="middle" fill="{fg}">{v:.2}</text>"#,
                x + cell / 2,
                y + cell / 2 + 4,
                (cell / 4).clamp(8, 14)
            );
        }
    }
    for (k, m) in shapes.modes.iter().enumerate() {
        let c = k * cell + cell / 2;
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="12" text-anchor="end">{:.1} Hz</text>"#,
            left - 6,
            top + c + 4,
            m.freq_hz
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="12" text-anchor="end" transform="rotate(-45 {} {})">{:.1} Hz</text>"#,
            left + c,
            top + n * cell + 14,
            left + c,
            top + n * cell + 14,
            m.freq_hz
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">MAC = |φₐᴴφ_b|² / (φₐᴴφₐ · φ_bᴴφ_b) over {} DOFs</text>"#,
        w / 2,
        h - 10,
        shapes.dofs.len()
    );
    s.push_str("</svg>\n");
    write_atomic(path, s.as_bytes())
}
