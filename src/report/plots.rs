//! SVG plots (plotters, SVG backend only: no system fonts needed at build time): Bode plots,
//! natural frequencies vs table position along mode branches, and x–y line plots. Every plot
//! has its legend beside the data, labelled decade sub-ticks on logarithmic axes and units on
//! its axes ([`axes`](super::axes)).

use super::axes::{
    draw_legend, equal_aspect, legend_width, log_ticks, phase_axis, tick_label, tick_label_on,
    unwrapped_phase_deg, LegendEntry, Swatch,
};
use super::{ModesReport, ReportError};
use crate::linear::{track_branches, BranchMode, BranchOptions, DOMINANT_LABELS};
use num_complex::Complex64;
use plotters::prelude::*;
use std::path::Path;

/// One curve of a Bode plot.
#[derive(Debug, Clone)]
pub struct BodeSeries {
    /// Legend text.
    pub label: String,
    /// Frequencies \[Hz\], ascending, > 0.
    pub freq_hz: Vec<f64>,
    /// Complex FRF values.
    pub h: Vec<Complex64>,
    /// Draw dashed (e.g. a second model or a measurement).
    pub dashed: bool,
}

pub(super) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
];

pub(super) fn perr(path: &Path, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        file: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn legend_of(label: &str, color: RGBColor, dashed: bool) -> LegendEntry {
    LegendEntry {
        label: label.to_string(),
        color,
        swatch: if dashed { Swatch::Dashed } else { Swatch::Line },
    }
}

/// Bode plot of `series`, written atomically to `path`: magnitude in dB re 1 `units` (the FRF
/// unit, e.g. `"rad/(N·m)"`, [`crate::linear::frf_unit`]), phase unwrapped along frequency in
/// degrees, on a logarithmic frequency axis with labelled sub-decades; the legend beside the
/// magnitude.
pub fn bode_svg(
    path: &Path,
    title: &str,
    units: &str,
    series: &[BodeSeries],
) -> Result<(), ReportError> {
    let (f0, f1) = series
        .iter()
        .flat_map(|s| s.freq_hz.iter().copied())
        .filter(|f| *f > 0.0 && f.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
    if !(f0.is_finite() && f1 > f0) {
        return Err(perr(path, "no positive frequency range to plot"));
    }
    let db = |z: &Complex64| 20.0 * z.norm().max(1e-300).log10();
    let (m0, m1) = series
        .iter()
        .flat_map(|s| s.h.iter().map(db))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (m0, m1) = if m1 > m0 {
        (m0 - 3.0, m1 + 3.0)
    } else {
        (m0 - 10.0, m0 + 10.0)
    };
    let phases: Vec<Vec<f64>> = series.iter().map(|s| unwrapped_phase_deg(&s.h)).collect();
    let (p0, p1) = phases
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let ((p0, p1), phase_ticks) = phase_axis(p0, p1);
    let phase_step = phase_ticks.get(1).map_or(90.0, |t| t - phase_ticks[0]);
    let (bold, light) = log_ticks(f0, f1);
    let legend: Vec<LegendEntry> = series
        .iter()
        .enumerate()
        .map(|(i, s)| legend_of(&s.label, COLORS[i % COLORS.len()], s.dashed))
        .collect();
    let lw = legend_width(&legend);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760 + lw, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let (plots, side) = root.split_horizontally(760);
        let (top, bottom) = plots.split_vertically(420);
        let x_axis = || {
            (f0..f1)
                .log_scale()
                .with_key_points(bold.clone())
                .with_light_points(light.clone())
        };
        let mut mag = ChartBuilder::on(&top)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(80)
            .build_cartesian_2d(x_axis(), m0..m1)
            .map_err(|e| perr(path, e))?;
        mag.configure_mesh()
            .x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label_on(*y, m0, m1))
            .y_desc(format!("|H| [dB re 1 {units}]"))
            .draw()
            .map_err(|e| perr(path, e))?;
        for (i, s) in series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> = s
                .freq_hz
                .iter()
                .zip(&s.h)
                .map(|(f, z)| (*f, db(z)))
                .filter(|(f, v)| *f > 0.0 && v.is_finite())
                .collect();
            draw_line(&mut mag, pts, c, s.dashed).map_err(|e| perr(path, e))?;
        }
        let mut ph = ChartBuilder::on(&bottom)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x_axis(), (p0 - 1e-6..p1 + 1e-6).step(phase_step))
            .map_err(|e| perr(path, e))?;
        ph.configure_mesh()
            .x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label(y.round()))
            .x_desc("frequency [Hz]")
            .y_desc("phase [deg]")
            .draw()
            .map_err(|e| perr(path, e))?;
        for (i, (s, p)) in series.iter().zip(&phases).enumerate() {
            let c = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> = s
                .freq_hz
                .iter()
                .zip(p)
                .map(|(f, v)| (*f, *v))
                .filter(|(f, v)| *f > 0.0 && v.is_finite())
                .collect();
            draw_line(&mut ph, pts, c, s.dashed).map_err(|e| perr(path, e))?;
        }
        draw_legend(&side, &legend, 50).map_err(|e| perr(path, e))?;
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}

/// A solid or dashed line of `pts` on `chart`.
fn draw_line<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    c: RGBColor,
    dashed: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    if dashed {
        chart.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))?;
    } else {
        chart.draw_series(LineSeries::new(pts, c.stroke_width(2)))?;
    }
    Ok(())
}

/// Natural frequencies vs table position, written atomically to `path`: each mode branch (the
/// same physical mode at each position, followed by its kinetic-energy shares,
/// [`track_branches`]) is a line in the colour of its dominant motion (the label most of its
/// modes carry), each mode a marker in the colour of its own label; the legend beside the plot.
pub fn modes_vs_position_svg(path: &Path, report: &ModesReport) -> Result<(), ReportError> {
    let mut order: Vec<usize> = (0..report.positions.len()).collect();
    order.sort_by(|&a, &b| {
        report.positions[a]
            .position_m
            .total_cmp(&report.positions[b].position_m)
    });
    let xs: Vec<f64> = order
        .iter()
        .map(|&p| report.positions[p].position_m * 1e3)
        .collect();
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !x0.is_finite() {
        return Err(perr(path, "no position to plot"));
    }
    let (x0, x1) = if x1 > x0 {
        let pad = 0.05 * (x1 - x0);
        (x0 - pad, x1 + pad)
    } else {
        (x0 - 50.0, x0 + 50.0)
    };
    let fmax = report
        .positions
        .iter()
        .flat_map(|p| p.modes.iter().map(|m| m.freq_hz))
        .fold(0.0, f64::max)
        .max(1.0)
        * 1.05;
    let tracked: Vec<Vec<BranchMode<'_>>> = order
        .iter()
        .map(|&p| {
            report.positions[p]
                .modes
                .iter()
                .map(|m| BranchMode {
                    freq_hz: m.freq_hz,
                    parts: &m.parts,
                })
                .collect()
        })
        .collect();
    let branches = track_branches(&tracked, &BranchOptions::default());
    let color_of = |label: &str| {
        DOMINANT_LABELS
            .iter()
            .position(|l| *l == label)
            .map_or(BLACK, |k| COLORS[k % COLORS.len()])
    };
    let mode_at = |p: usize, m: usize| &report.positions[order[p]].modes[m];
    let kinds: Vec<&str> = DOMINANT_LABELS
        .iter()
        .copied()
        .filter(|k| {
            report
                .positions
                .iter()
                .any(|p| p.modes.iter().any(|m| m.dominant == *k))
        })
        .collect();
    let mut legend: Vec<LegendEntry> = kinds
        .iter()
        .map(|k| LegendEntry {
            label: (*k).to_string(),
            color: color_of(k),
            swatch: Swatch::LineMarker,
        })
        .collect();
    let others: Vec<&str> = report
        .positions
        .iter()
        .flat_map(|p| p.modes.iter().map(|m| m.dominant.as_str()))
        .filter(|d| !DOMINANT_LABELS.contains(d))
        .collect();
    if !others.is_empty() {
        legend.push(LegendEntry {
            label: "other".into(),
            color: BLACK,
            swatch: Swatch::LineMarker,
        });
    }
    let lw = legend_width(&legend).max(150);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760 + lw, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let (plot, side) = root.split_horizontally(760);
        let mut ch = ChartBuilder::on(&plot)
            .caption(
                format!("{}: natural frequencies vs table position", report.model),
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..fmax)
            .map_err(|e| perr(path, e))?;
        ch.configure_mesh()
            .x_desc("table position [mm]")
            .y_desc("natural frequency [Hz]")
            .x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label(*y))
            .draw()
            .map_err(|e| perr(path, e))?;
        for b in &branches {
            let pts: Vec<(f64, f64)> = b
                .points()
                .map(|(p, m)| (xs[p], mode_at(p, m).freq_hz))
                .collect();
            // the branch's colour: the label most of its modes carry
            let mut count: Vec<(&str, usize)> = Vec::new();
            for (p, m) in b.points() {
                let d = mode_at(p, m).dominant.as_str();
                match count.iter_mut().find(|(k, _)| *k == d) {
                    Some(e) => e.1 += 1,
                    None => count.push((d, 1)),
                }
            }
            let main = count
                .iter()
                .max_by_key(|(_, n)| *n)
                .map(|(k, _)| *k)
                .unwrap_or("");
            if pts.len() > 1 {
                ch.draw_series(LineSeries::new(pts.clone(), color_of(main).stroke_width(2)))
                    .map_err(|e| perr(path, e))?;
            }
            ch.draw_series(b.points().map(|(p, m)| {
                let md = mode_at(p, m);
                Circle::new((xs[p], md.freq_hz), 4, color_of(&md.dominant).filled())
            }))
            .map_err(|e| perr(path, e))?;
        }
        side.draw(&Text::new(
            "dominant motion",
            (8, 42),
            ("sans-serif", 14).into_font().style(FontStyle::Bold),
        ))
        .map_err(|e| perr(path, e))?;
        draw_legend(&side, &legend, 70).map_err(|e| perr(path, e))?;
        side.draw(&Text::new(
            "lines: a mode branch,",
            (8, 90 + 20 * legend.len() as i32),
            ("sans-serif", 12),
        ))
        .map_err(|e| perr(path, e))?;
        side.draw(&Text::new(
            "followed by its shape",
            (8, 105 + 20 * legend.len() as i32),
            ("sans-serif", 12),
        ))
        .map_err(|e| perr(path, e))?;
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}

/// One curve of an [`xy_svg`] plot.
#[derive(Debug, Clone)]
pub struct XySeries {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`, drawn in the given order.
    pub points: Vec<(f64, f64)>,
    /// Draw dashed (e.g. a reference or a simpler model).
    pub dashed: bool,
    /// Mark every point with a circle (e.g. measured or tabulated values).
    pub markers: bool,
}

/// How [`xy_svg_with`] scales its axes and colours its series.
#[derive(Debug, Clone, Default)]
pub struct XyOptions {
    /// One unit as long on both axes (a path in a plane keeps its shape; both axes must have
    /// the same unit).
    pub equal_aspect: bool,
    /// Colour group of each series (series of one group share a colour: one quantity drawn
    /// several ways); empty: a colour per series.
    pub groups: Vec<usize>,
    /// Legend entries after the series' own (e.g. what the line styles mean); a series with
    /// an empty label is not listed.
    pub key: Vec<LegendEntry>,
}

/// Line plot of `series` with linear axes, written atomically to `path`: the generic plot
/// behind trends (frequency vs preload, vs position) and time histories. The legend sits beside
/// the plot.
pub fn xy_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[XySeries],
) -> Result<(), ReportError> {
    xy_svg_with(path, title, x_label, y_label, series, &XyOptions::default())
}

/// [`xy_svg`] with options (e.g. equal scales for a path in a plane).
pub fn xy_svg_with(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[XySeries],
    opts: &XyOptions,
) -> Result<(), ReportError> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let pts = || series.iter().flat_map(|s| s.points.iter().filter(finite));
    let (x0, x1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (y0, y1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return Err(perr(path, "no finite point to plot"));
    }
    let pad = |a: f64, b: f64| {
        let w = if b > a { b - a } else { a.abs().max(1.0) };
        (a - 0.05 * w, b + 0.05 * w)
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = (pad(x0, x1), pad(y0, y1));
    let color = |k: usize| COLORS[opts.groups.get(k).copied().unwrap_or(k) % COLORS.len()];
    let legend: Vec<LegendEntry> = series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(k, s)| LegendEntry {
            label: s.label.clone(),
            color: color(k),
            swatch: match (s.dashed, s.markers) {
                (true, _) => Swatch::Dashed,
                (false, true) => Swatch::LineMarker,
                (false, false) => Swatch::Line,
            },
        })
        .chain(opts.key.iter().cloned())
        .collect();
    let lw = legend_width(&legend);
    let (w, h) = (760u32, 560u32);
    let (margin, x_area, y_area, caption) = (12u32, 40u32, 80u32, 34u32);
    if opts.equal_aspect {
        // the plotting area: the chart less its margins, label areas and caption
        let area = (w - 2 * margin - y_area, h - 2 * margin - x_area - caption);
        ((x0, x1), (y0, y1)) = equal_aspect((x0, x1), (y0, y1), area);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w + lw, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let (plot, side) = root.split_horizontally(w);
        let mut ch = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", 20))
            .margin(margin)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| perr(path, e))?;
        ch.configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|x| tick_label_on(*x, x0, x1))
            .y_label_formatter(&|y| tick_label_on(*y, y0, y1))
            .draw()
            .map_err(|e| perr(path, e))?;
        for (k, s) in series.iter().enumerate() {
            let c = color(k);
            let p: Vec<(f64, f64)> = s.points.iter().filter(finite).copied().collect();
            draw_line(&mut ch, p.clone(), c, s.dashed).map_err(|e| perr(path, e))?;
            if s.markers {
                ch.draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))
                    .map_err(|e| perr(path, e))?;
            }
        }
        draw_legend(&side, &legend, 50).map_err(|e| perr(path, e))?;
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}
