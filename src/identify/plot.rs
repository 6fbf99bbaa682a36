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

/// Write the stabilisation diagram of `result` (identified from `data`) to `path`
/// atomically: order on the left axis; green dots stable poles, blue stable in frequency
/// only, grey crosses new poles; red lines the identified modes; grey curves the magnitude of
/// each channel (log scale, normalised to the plot height).
pub fn stabilisation_svg(
    path: &Path,
    result: &PositionModal,
    data: &PositionFrfs,
) -> Result<(), ReportError> {
    let (f0, f1) = result.band_hz;
    let n_max = result.diagram.orders.iter().copied().max().unwrap_or(2) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(
                format!("stabilisation diagram, {}", result.label),
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(f0..f1, 0.0..n_max + 2.0)
            .map_err(|e| perr(path, e))?;
        ch.configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc("model order")
            .draw()
            .map_err(|e| perr(path, e))?;
        for c in &data.channels {
            let pts: Vec<(f64, f64)> = c
                .freq_hz
                .iter()
                .zip(&c.h)
                .filter(|(f, _)| **f >= f0 && **f <= f1)
                .map(|(f, z)| (*f, z.norm().max(1e-300).log10()))
                .collect();
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            if pts.is_empty() || hi <= lo {
                continue;
            }
            let scaled = pts
                .iter()
                .map(|&(f, v)| (f, 1.0 + (v - lo) / (hi - lo) * n_max));
            ch.draw_series(LineSeries::new(
                scaled,
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .map_err(|e| perr(path, e))?;
        }
        for m in &result.modes {
            ch.draw_series(LineSeries::new(
                [(m.freq_hz, 0.0), (m.freq_hz, n_max + 2.0)],
                RED.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| perr(path, e))?;
        }
        let green = RGBColor(44, 160, 44);
        let blue = RGBColor(31, 119, 180);
        let grey = RGBColor(127, 127, 127);
        let sel = |s: PoleStatus| {
            result
                .diagram
                .poles
                .iter()
                .filter(move |p| p.status == s)
                .map(|p| (p.freq_hz, p.order as f64))
        };
        ch.draw_series(sel(PoleStatus::New).map(|p| Cross::new(p, 3, grey.stroke_width(1))))
            .map_err(|e| perr(path, e))?
            .label("new pole")
            .legend(move |(x, y)| Cross::new((x + 10, y), 3, grey.stroke_width(1)));
        ch.draw_series(sel(PoleStatus::StableFrequency).map(|p| Circle::new(p, 3, blue)))
            .map_err(|e| perr(path, e))?
            .label("stable frequency")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, blue));
        ch.draw_series(sel(PoleStatus::Stable).map(|p| Circle::new(p, 3, green.filled())))
            .map_err(|e| perr(path, e))?
            .label("stable frequency and damping")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, green.filled()));
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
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
