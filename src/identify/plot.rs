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
                format!(
                    "stabilisation diagram, table at {:.1} mm",
                    result.position_m * 1e3
                ),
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
