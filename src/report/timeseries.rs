//! Time histories as SVG: stacked panels sharing the time axis (positions, errors, torques of a
//! simulated move).

use super::axes::{draw_legend, legend_width, tick_label_on, LegendEntry, Swatch};
use super::plots::{perr, COLORS};
use super::ReportError;
use plotters::prelude::*;
use std::path::Path;

/// One curve of a time-history panel.
#[derive(Debug, Clone)]
pub struct TimeSeries {
    /// Legend text.
    pub label: String,
    /// Values, one per entry of the plot's time vector.
    pub y: Vec<f64>,
    /// Draw dashed (e.g. a command next to a response).
    pub dashed: bool,
}

/// One panel: a y-axis label (with its unit) and its curves.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Y-axis label, e.g. `"position [mm]"`.
    pub y_label: String,
    /// The curves.
    pub series: Vec<TimeSeries>,
}

/// Stacked panels over the common time vector `t` \[s\], written atomically to `path`. Every
/// series must have as many values as `t`; non-finite values are an error.
pub fn time_series_svg(
    path: &Path,
    title: &str,
    t: &[f64],
    panels: &[Panel],
) -> Result<(), ReportError> {
    if t.len() < 2 || panels.is_empty() {
        return Err(perr(
            path,
            "nothing to plot (fewer than two times or no panel)",
        ));
    }
    for p in panels {
        for s in &p.series {
            if s.y.len() != t.len() {
                return Err(perr(
                    path,
                    format!(
                        "series `{}` has {} values for {} times",
                        s.label,
                        s.y.len(),
                        t.len()
                    ),
                ));
            }
            if s.y.iter().any(|v| !v.is_finite()) {
                return Err(perr(
                    path,
                    format!("series `{}` has a non-finite value", s.label),
                ));
            }
        }
    }
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let legends: Vec<Vec<LegendEntry>> = panels
        .iter()
        .map(|p| {
            p.series
                .iter()
                .enumerate()
                .map(|(i, s)| LegendEntry {
                    label: s.label.clone(),
                    color: COLORS[i % COLORS.len()],
                    swatch: if s.dashed {
                        Swatch::Dashed
                    } else {
                        Swatch::Line
                    },
                })
                .collect()
        })
        .collect();
    let lw = legends.iter().map(|l| legend_width(l)).max().unwrap_or(0);
    let mut svg = String::new();
    {
        let height = 40 + 260 * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (760 + lw, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let root = root
            .titled(title, ("sans-serif", 20))
            .map_err(|e| perr(path, e))?;
        let (plots, side) = root.split_horizontally(760);
        let areas = plots.split_evenly((panels.len(), 1));
        let sides = side.split_evenly((panels.len(), 1));
        for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
            let (lo, hi) = panel
                .series
                .iter()
                .flat_map(|s| s.y.iter().copied())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let pad = if hi > lo {
                0.05 * (hi - lo)
            } else {
                lo.abs().max(1.0) * 0.1
            };
            let mut ch = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(if k + 1 == panels.len() { 40 } else { 25 })
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
                .map_err(|e| perr(path, e))?;
            let (y0, y1) = (lo - pad, hi + pad);
            let x_fmt = |x: &f64| tick_label_on(*x, t0, t1);
            let y_fmt = |y: &f64| tick_label_on(*y, y0, y1);
            let mut mesh = ch.configure_mesh();
            mesh.y_desc(panel.y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt);
            if k + 1 == panels.len() {
                mesh.x_desc("time [s]");
            }
            mesh.draw().map_err(|e| perr(path, e))?;
            for (i, s) in panel.series.iter().enumerate() {
                let c = COLORS[i % COLORS.len()];
                let pts: Vec<(f64, f64)> = t.iter().copied().zip(s.y.iter().copied()).collect();
                if s.dashed {
                    ch.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                        .map_err(|e| perr(path, e))?;
                } else {
                    ch.draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(|e| perr(path, e))?;
                }
            }
            draw_legend(&sides[k], &legends[k], 20).map_err(|e| perr(path, e))?;
        }
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}
