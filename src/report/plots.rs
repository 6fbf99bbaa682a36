//! SVG plots (plotters, SVG backend only: no system fonts needed, `../shared/CRATES.md` §5).

use super::{ModesReport, ReportError};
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

/// Bode plot (magnitude in dB of the SI unit, phase in degrees) of `series`, written
/// atomically to `path`. `units` names the FRF unit, e.g. `"rad/(N·m)"`.
pub fn bode_svg(
    path: &Path,
    title: &str,
    units: &str,
    series: &[BodeSeries],
) -> Result<(), ReportError> {
    let mut svg = String::new();
    {
        let (f0, f1) = series
            .iter()
            .flat_map(|s| s.freq_hz.iter().copied())
            .filter(|f| *f > 0.0)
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
        let root = SVGBackend::with_string(&mut svg, (900, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let (top, bottom) = root.split_vertically(420);
        let mut mag = ChartBuilder::on(&top)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d((f0..f1).log_scale(), m0..m1)
            .map_err(|e| perr(path, e))?;
        mag.configure_mesh()
            .x_labels(8)
            .x_label_formatter(&|x| format!("{x:.0}"))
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
                .collect();
            let style = if s.dashed {
                c.stroke_width(1)
            } else {
                c.stroke_width(2)
            };
            let drawn = if s.dashed {
                mag.draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(|e| perr(path, e))?
            } else {
                mag.draw_series(LineSeries::new(pts, style))
                    .map_err(|e| perr(path, e))?
            };
            drawn.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
            });
        }
        mag.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| perr(path, e))?;
        let mut ph = ChartBuilder::on(&bottom)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((f0..f1).log_scale(), -180.0..180.0)
            .map_err(|e| perr(path, e))?;
        ph.configure_mesh()
            .x_labels(8)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_desc("frequency [Hz]")
            .y_desc("phase [deg]")
            .draw()
            .map_err(|e| perr(path, e))?;
        for (i, s) in series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> = s
                .freq_hz
                .iter()
                .zip(&s.h)
                .map(|(f, z)| (*f, z.arg().to_degrees()))
                .collect();
            if s.dashed {
                ph.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(1)))
                    .map_err(|e| perr(path, e))?;
            } else {
                ph.draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(|e| perr(path, e))?;
            }
        }
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}

/// Natural frequency of every mode vs table position, one marker colour per dominant motion.
pub fn modes_vs_position_svg(path: &Path, report: &ModesReport) -> Result<(), ReportError> {
    let mut svg = String::new();
    {
        let xs: Vec<f64> = report
            .positions
            .iter()
            .map(|p| p.position_m * 1e3)
            .collect();
        let (x0, x1) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let (x0, x1) = if x1 > x0 {
            (x0 - 10.0, x1 + 10.0)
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
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let mut ch = ChartBuilder::on(&root)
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
            .y_desc("frequency [Hz]")
            .draw()
            .map_err(|e| perr(path, e))?;
        let kinds = [
            "axial",
            "torsional",
            "axial-torsional",
            "lateral-y",
            "lateral-z",
            "tilting",
            "rocking",
        ];
        for (k, kind) in kinds.iter().enumerate() {
            let c = COLORS[k % COLORS.len()];
            let pts: Vec<(f64, f64)> = report
                .positions
                .iter()
                .flat_map(|p| {
                    p.modes
                        .iter()
                        .filter(|m| m.dominant == *kind)
                        .map(move |m| (p.position_m * 1e3, m.freq_hz))
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            ch.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(|e| perr(path, e))?
                .label(*kind)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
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

/// Line plot of `series` with linear axes, written atomically to `path`: the generic plot
/// behind trends (frequency vs preload, vs position) and time histories.
pub fn xy_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[XySeries],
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
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(path, e))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| perr(path, e))?;
        ch.configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| perr(path, e))?;
        for (k, s) in series.iter().enumerate() {
            let c = COLORS[k % COLORS.len()];
            let p: Vec<(f64, f64)> = s.points.iter().filter(finite).copied().collect();
            let style = c.stroke_width(2);
            let anno = if s.dashed {
                ch.draw_series(DashedLineSeries::new(p.clone(), 8, 5, style))
                    .map_err(|e| perr(path, e))?
            } else {
                ch.draw_series(LineSeries::new(p.clone(), style))
                    .map_err(|e| perr(path, e))?
            };
            anno.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
            });
            if s.markers {
                ch.draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))
                    .map_err(|e| perr(path, e))?;
            }
        }
        ch.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| perr(path, e))?;
        root.present().map_err(|e| perr(path, e))?;
    }
    super::write_atomic(path, svg.as_bytes())
}
