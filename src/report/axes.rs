//! What every plot of the crate shares so that it reads at a glance: labelled decade sub-ticks on
//! logarithmic axes, an unwrapped phase with ticks at multiples of 45°, a legend beside the data
//! (never on it), tick labels without spurious digits, and equal scales for paths in a plane.
//!
//! The plot functions of [`report`](super) use these; they are public so that other plots of
//! the crate (the diagnosis report, the stabilisation diagram) and the examples draw the same.

use num_complex::Complex64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Ticks of a logarithmic axis over `lo..hi` (`0 < lo < hi`): `(labelled, grid)`.
///
/// Labelled: every integer 1–9 of each decade when the axis spans at most 1.2 decades; 1, 2, 3
/// and 5 up to 2.5 decades; 1, 2 and 5 up to 4 decades; the decades alone beyond. Grid: 1–9 of
/// every decade (the light lines). A frequency such as 290 Hz can then be read between the
/// labelled 200 and 300.
#[must_use]
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
        return (Vec::new(), Vec::new());
    }
    let span = (hi / lo).log10();
    let labelled: &[u32] = if span <= 1.2 {
        &[1, 2, 3, 4, 5, 6, 7, 8, 9]
    } else if span <= 2.5 {
        &[1, 2, 3, 5]
    } else if span <= 4.0 {
        &[1, 2, 5]
    } else {
        &[1]
    };
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    // a hair of tolerance so that a range ending on a tick keeps it
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    for d in d0..=d1 {
        let base = 10f64.powi(d);
        for k in 1..=9u32 {
            let v = f64::from(k) * base;
            if inside(v) {
                light.push(v);
                if labelled.contains(&k) {
                    bold.push(v);
                }
            }
        }
    }
    (bold, light)
}

/// A tick label without spurious digits: `20`, `0.35`, `1.5e-6`, `1200`.
#[must_use]
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{v:.2e}");
        // 1.50e-6 → 1.5e-6
        return match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        };
    }
    // round to 6 significant digits, then drop trailing zeros
    let digits = (6 - 1 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// [`tick_label`] on an axis over `lo..hi`: a tick that is zero but for round-off
/// (`|v| < 1e-9` of the axis' extent, e.g. `-2.22e-16` on an axis from −1 to 1) reads `0`.
#[must_use]
pub fn tick_label_on(v: f64, lo: f64, hi: f64) -> String {
    if v.abs() < 1e-9 * lo.abs().max(hi.abs()) {
        "0".into()
    } else {
        tick_label(v)
    }
}

/// The phase of `h` in degrees, unwrapped along the samples (no jump larger than 180° between
/// neighbours), shifted by whole turns so that the first finite value lies in \[−181°, 179°\)
/// (a compliance below its first resonance starts at −180°, not at +180°).
#[must_use]
pub fn unwrapped_phase_deg(h: &[Complex64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(h.len());
    let mut prev: Option<f64> = None;
    let mut offset = 0.0;
    for z in h {
        let p = z.arg().to_degrees();
        if !p.is_finite() {
            out.push(f64::NAN);
            continue;
        }
        if let Some(q) = prev {
            let mut d = p + offset - q;
            while d > 180.0 {
                offset -= 360.0;
                d -= 360.0;
            }
            while d <= -180.0 {
                offset += 360.0;
                d += 360.0;
            }
        }
        if prev.is_none() && p >= 179.0 {
            offset = -360.0;
        }
        let v = p + offset;
        out.push(v);
        prev = Some(v);
    }
    out
}

/// A phase axis covering `lo..hi` degrees: its range, rounded out to the tick step, and ticks
/// at multiples of 45°, 90°, 180° or 360° (at most nine).
#[must_use]
pub fn phase_axis(lo: f64, hi: f64) -> ((f64, f64), Vec<f64>) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (-180.0, 180.0)
    };
    let step = [45.0, 90.0, 180.0, 360.0, 720.0, 1440.0]
        .into_iter()
        .find(|s| ((hi - lo) / s).ceil() <= 8.0)
        .unwrap_or(2880.0);
    let (a, b) = ((lo / step).floor() * step, (hi / step).ceil() * step);
    let (a, b) = if b - a < step { (a, a + step) } else { (a, b) };
    let n = ((b - a) / step).round() as usize;
    ((a, b), (0..=n).map(|k| a + k as f64 * step).collect())
}

/// How a legend entry draws its sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swatch {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// A filled circle.
    Marker,
    /// A line with a circle on it.
    LineMarker,
}

/// One entry of a legend drawn beside a plot.
#[derive(Debug, Clone)]
pub struct LegendEntry {
    /// Text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Sample.
    pub swatch: Swatch,
}

/// Width in pixels of a legend strip for these entries (0 for none).
#[must_use]
pub fn legend_width(entries: &[LegendEntry]) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let chars = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0);
    (48 + 7 * chars as u32).clamp(110, 340)
}

/// Draw `entries` as a legend into `area` (a strip beside the plot), starting `top` pixels
/// down, one line each.
pub fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    top: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    for (i, e) in entries.iter().enumerate() {
        let y = top + 20 * i as i32;
        let c = e.color;
        match e.swatch {
            Swatch::Line | Swatch::LineMarker => {
                area.draw(&PathElement::new(vec![(8, y), (34, y)], c.stroke_width(2)))?;
            }
            Swatch::Dashed => {
                for x in [8, 19, 30] {
                    area.draw(&PathElement::new(
                        vec![(x, y), (x + 6, y)],
                        c.stroke_width(2),
                    ))?;
                }
            }
            Swatch::Marker => {}
        }
        if matches!(e.swatch, Swatch::Marker | Swatch::LineMarker) {
            area.draw(&Circle::new((21, y), 4, c.filled()))?;
        }
        area.draw(&Text::new(e.label.clone(), (42, y - 8), font.clone()))?;
    }
    Ok(())
}

/// Ranges of `x` and `y` widened so that one unit has the same length in pixels on both axes of
/// a plotting area of `width × height` pixels (a path in a plane keeps its shape).
#[must_use]
pub fn equal_aspect(
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (width, height): (u32, u32),
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(width.max(1)), f64::from(height.max(1)));
    let (dx, dy) = ((x1 - x0).max(1e-300), (y1 - y0).max(1e-300));
    let per_px = (dx / w).max(dy / h);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * per_px * w, 0.5 * per_px * h);
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_label_the_sub_decades() {
        let (bold, light) = log_ticks(10.0, 1000.0);
        assert_eq!(
            bold,
            vec![10.0, 20.0, 30.0, 50.0, 100.0, 200.0, 300.0, 500.0, 1000.0]
        );
        assert_eq!(light.len(), 19);
        let (bold, _) = log_ticks(250.0, 340.0);
        assert_eq!(bold, vec![300.0]);
        let (bold, _) = log_ticks(50.0, 1100.0);
        assert_eq!(bold[..3], [50.0, 100.0, 200.0]);
        assert!(log_ticks(0.0, 1.0).0.is_empty());
    }

    #[test]
    fn phase_is_unwrapped_and_starts_in_the_principal_range() {
        // a phase falling steadily through −540°
        let h: Vec<Complex64> = (0..200)
            .map(|k| Complex64::from_polar(1.0, -(k as f64) * 0.05))
            .collect();
        let p = unwrapped_phase_deg(&h);
        for w in p.windows(2) {
            assert!((w[1] - w[0] + 0.05f64.to_degrees()).abs() < 1e-9);
        }
        assert!(p[199] < -540.0);
        let ((a, b), ticks) = phase_axis(-570.0, 0.0);
        assert_eq!((a, b), (-630.0, 0.0));
        assert_eq!(ticks.len(), 8);
    }

    #[test]
    fn tick_labels_have_no_spurious_digits() {
        assert_eq!(tick_label(0.35000000000000003), "0.35");
        assert_eq!(tick_label(200.0), "200");
        assert_eq!(tick_label(1.5e-6), "1.5e-6");
        assert_eq!(tick_label(-2.721e-9), "-2.72e-9");
        assert_eq!(tick_label_on(-2.22e-16, -1.0, 1.0), "0");
        assert_eq!(tick_label_on(2e-9, 0.0, 1e-8), "2e-9");
    }

    #[test]
    fn equal_aspect_gives_both_axes_the_same_scale() {
        let ((x0, x1), (y0, y1)) = equal_aspect((0.0, 30.0), (0.0, 10.0), (600, 400));
        assert!(((x1 - x0) / 600.0 - (y1 - y0) / 400.0).abs() < 1e-12);
        assert!(x0 <= 0.0 && x1 >= 30.0 && y0 <= 0.0 && y1 >= 10.0);
    }
}
