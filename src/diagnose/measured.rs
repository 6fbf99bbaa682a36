//! Measured data for the diagnosis: FRF CSV files (modes identified with
//! [`crate::identify`], one common-denominator LSCF per position over every channel pair) or
//! modal-table CSV files (used as given). The format is read from each file's header.

use super::features::{MeasuredMode, MeasuredModes};
use crate::identify::{self, IdentifyError, IdentifyOptions};
use crate::report::ReportError;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Relative frequency uncertainty given to identified modes (LSCF on FRFs with a few percent
/// noise: ≤ 0.04 % measured in `tests/identify_lscf.rs`; stated generously).
pub const IDENTIFIED_FREQ_SIGMA: f64 = 0.001;

/// Why measured data could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeasuredError {
    /// Reading a file failed.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// Identification failed.
    #[error("{file}: identification: {source}")]
    Identify {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: IdentifyError,
    },
    /// A modal table could not be read.
    #[error(transparent)]
    Table(IdentifyError),
    /// The header is neither format.
    #[error("{file}: header `{header}` is neither an FRF table (position_m,input,output,freq_hz,re,im) nor a modal table (position_m,mode,freq_hz[,damping_ratio])")]
    Format {
        /// The file.
        file: PathBuf,
        /// The header line.
        header: String,
    },
    /// A `level` value is not a positive number.
    #[error("{file}: line {line}: level = `{value}`; expected the excitation level, a number > 0 (rms of the input channel, SI units)")]
    Level {
        /// The file.
        file: PathBuf,
        /// Line (1-based, the header is line 1).
        line: usize,
        /// The value as written.
        value: String,
    },
    /// Two files give the same position and mode.
    #[error("{file}: mode {mode} at {position_m} m is also given by another file")]
    Duplicate {
        /// The file.
        file: PathBuf,
        /// Position.
        position_m: f64,
        /// Mode.
        mode: usize,
    },
}

/// The first line of `text`, trimmed.
fn header(text: &str) -> String {
    text.lines().next().unwrap_or("").trim().to_string()
}

/// The optional `level` column of a CSV text (excitation level of each row), or `None` when
/// the file has no such column; errors name the file's line.
fn read_levels(text: &str, path: &Path) -> Result<Option<Vec<f64>>, MeasuredError> {
    let read_err = |e: csv::Error| ReportError::Read {
        file: path.to_path_buf(),
        message: format!("line {}: {e}", e.position().map_or(0, |p| p.line())),
    };
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let Some(col) = r
        .headers()
        .map_err(read_err)?
        .iter()
        .position(|h| h == "level")
    else {
        return Ok(None);
    };
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(read_err)?;
        let line = rec.position().map_or(0, |p| p.line()) as usize;
        let text = rec.get(col).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => out.push(v),
            _ => {
                return Err(MeasuredError::Level {
                    file: path.to_path_buf(),
                    line,
                    value: crate::limits::shorten(text).into_owned(),
                })
            }
        }
    }
    Ok(Some(out))
}

/// Read every file (FRF or modal table) into one set of measured modes. FRF rows of all
/// files are pooled first, so that each position is identified once over every channel pair
/// measured there (the channels share poles) — once per excitation level when the files have
/// a `level` column (rms of the input channel, SI units; data at several levels show
/// nonlinear effects, see [`super::levels`]).
pub fn load(paths: &[PathBuf], opts: &IdentifyOptions) -> Result<MeasuredModes, MeasuredError> {
    let mut out = MeasuredModes::default();
    let mut frf_rows = Vec::new();
    let mut frf_levels: Vec<Option<f64>> = Vec::new();
    let mut first_frf: Option<PathBuf> = None;
    let mut seen: BTreeMap<(i64, usize, Option<u64>), PathBuf> = BTreeMap::new();
    for path in paths {
        // read once, bounded (a device such as /dev/zero stops at the bound)
        let text = crate::report::read_measured_text(path)?;
        let h = header(&text);
        let cols: Vec<&str> = h.split(',').map(str::trim).collect();
        if cols.contains(&"re") && cols.contains(&"im") {
            let rows = crate::report::frf_rows_from_text(&text, path)?.0;
            match read_levels(&text, path)? {
                Some(l) => frf_levels.extend(l.into_iter().map(Some)),
                None => frf_levels.extend(std::iter::repeat_n(None, rows.len())),
            }
            frf_rows.extend(rows);
            first_frf.get_or_insert_with(|| path.clone());
        } else if cols.contains(&"mode") && cols.contains(&"freq_hz") {
            let rows =
                identify::modal_table_from_text(&text, path).map_err(MeasuredError::Table)?;
            let levels = read_levels(&text, path)?;
            for (i, r) in rows.into_iter().enumerate() {
                let level = levels.as_ref().and_then(|l| l.get(i).copied());
                let key = (
                    (r.position_m * 1e9).round() as i64,
                    r.mode as usize,
                    level.map(f64::to_bits),
                );
                if seen.insert(key, path.clone()).is_some() {
                    return Err(MeasuredError::Duplicate {
                        file: path.clone(),
                        position_m: r.position_m,
                        mode: r.mode as usize,
                    });
                }
                out.modes.push(MeasuredMode {
                    position_m: r.position_m,
                    mode: r.mode as usize,
                    freq_hz: r.freq_hz,
                    damping_ratio: r.damping_ratio,
                    freq_rel_sigma: None,
                    visibility: BTreeMap::new(),
                    level,
                    residues: BTreeMap::new(),
                    shape_residues: BTreeMap::new(),
                });
            }
        } else {
            return Err(MeasuredError::Format {
                file: path.clone(),
                header: crate::limits::shorten(&h).into_owned(),
            });
        }
    }
    if let Some(file) = first_frf {
        let m = from_frf_rows(frf_rows, frf_levels, opts)
            .map_err(|source| MeasuredError::Identify { file, source })?;
        out.modes.extend(m.modes);
        out.channels = m.channels;
        out.band_hz = m.band_hz;
        out.frfs = m.frfs;
        out.frf_levels = m.frf_levels;
    }
    Ok(out)
}

/// Measured modes from FRF rows (`levels`: each row's excitation level, parallel to `rows`):
/// one LSCF identification per position and level over every channel pair measured there —
/// what [`load`] does with FRF files, and what the time-domain check of
/// [`super::time_domain`] does with its simulated tests.
pub fn from_frf_rows(
    frf_rows: Vec<crate::report::FrfRow>,
    frf_levels: Vec<Option<f64>>,
    opts: &IdentifyOptions,
) -> Result<MeasuredModes, IdentifyError> {
    let mut out = MeasuredModes::default();
    // one identification per position and excitation level
    let mut by_level: Vec<(Option<f64>, Vec<crate::report::FrfRow>)> = Vec::new();
    for (r, l) in frf_rows.iter().zip(&frf_levels) {
        let same = |x: &Option<f64>| match (x, l) {
            (Some(a), Some(b)) => super::features::same_level(*a, *b),
            (None, None) => true,
            _ => false,
        };
        match by_level.iter_mut().find(|(x, _)| same(x)) {
            Some((_, rows)) => rows.push(r.clone()),
            None => by_level.push((*l, vec![r.clone()])),
        }
    }
    let mut groups = Vec::new();
    for (l, rows) in &by_level {
        for g in identify::group_frf_rows(rows)? {
            groups.push((*l, g));
        }
    }
    let results: Vec<_> = groups
        .par_iter()
        .map(|(l, g)| identify::identify_position(g, opts).map(|p| (*l, p)))
        .collect::<Result<_, _>>()?;
    let mut band = (f64::INFINITY, 0.0f64);
    for (_, g) in &groups {
        for c in &g.channels {
            let pair = (c.input.clone(), c.output.clone());
            if !out.channels.contains(&pair) {
                out.channels.push(pair);
            }
            if let (Some(a), Some(b)) = (c.freq_hz.first(), c.freq_hz.last()) {
                band = (band.0.min(*a), band.1.max(*b));
            }
        }
    }
    out.band_hz = band;
    out.frfs = frf_rows;
    out.frf_levels = frf_levels;
    let typical = typical_damping(results.iter().flat_map(|(_, p)| &p.modes));
    for ((_, g), (level, p)) in groups.iter().zip(results) {
        let spacing = line_spacing(g);
        for (k, m) in p.modes.iter().enumerate() {
            let sigma = identified_freq_sigma(m, typical);
            let lines = half_power_lines(m, spacing);
            out.modes.push(MeasuredMode {
                position_m: p.position_m,
                mode: k + 1,
                freq_hz: m.freq_hz,
                damping_ratio: Some(m.damping_ratio),
                freq_rel_sigma: Some(sigma),
                visibility: visibility(m),
                level,
                residues: residues(m, sigma, typical, lines),
                shape_residues: shape_residues(m, sigma, typical, lines),
            });
        }
    }
    Ok(out)
}

/// Identified mode `m`'s visibility per channel, for the pairing: the identification's
/// (its peak over the fitted FRF at that line, at most 1) where the mode shows, 0 where it
/// does not stand above the channel's noise (the identification's `shows`). There the fitted
/// residue is the noise's and so is its visibility: in a null FRF draw (bench data, seed 4)
/// a lateral mode at 767 Hz that the motor channel shows at 0.017 in truth had a fitted
/// visibility of 1.0 there (the fitted FRF is small between the motor's modes), which
/// paired it with the model's vertical mode 2.4 % away instead of its own partner 0.07 %
/// away; a 1.5 % change of the table mass flipped it back, and `parameter:table.mass` was
/// named on null data.
fn visibility(m: &identify::IdentifiedMode) -> BTreeMap<String, f64> {
    m.channels
        .iter()
        .map(|c| {
            let v = if c.shows { c.visibility.min(1.0) } else { 0.0 };
            (c.channel.clone(), v)
        })
        .collect()
}

/// The median line spacing \[Hz\] of a position's FRFs (NaN without two lines).
fn line_spacing(g: &identify::PositionFrfs) -> f64 {
    let mut d: Vec<f64> = g
        .channels
        .iter()
        .flat_map(|c| c.freq_hz.windows(2).map(|w| w[1] - w[0]))
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    identify::median(&mut d)
}

/// The number of FRF lines within mode `m`'s half-power band, `2ζf/Δf`, at least 1: the
/// independent lines its residue is fitted from.
fn half_power_lines(m: &identify::IdentifiedMode, spacing: f64) -> f64 {
    let n = 2.0 * m.damping_ratio * m.freq_hz / spacing;
    if n.is_finite() {
        n.max(1.0)
    } else {
        1.0
    }
}

/// The median damping ratio of the identified modes (the data's typical damping).
fn typical_damping<'a>(modes: impl Iterator<Item = &'a identify::IdentifiedMode>) -> f64 {
    let mut z: Vec<f64> = modes
        .map(|m| m.damping_ratio)
        .filter(|z| z.is_finite() && *z > 0.0)
        .collect();
    identify::median(&mut z)
}

/// The relative frequency uncertainty of identified mode `m` in data whose typical damping
/// is `typical`: [`IDENTIFIED_FREQ_SIGMA`], widened (in quadrature) by what says the
/// identification may have merged or misplaced it:
///
/// * damping in excess of the typical: a peak broader than the others may be two modes within
///   one bandwidth (two modes `δ` apart look like one mode of damping `ζ + δ/(2f)` near its
///   centre), so its frequency is known to about that excess half-bandwidth, `(ζ − ζ_typ)·f`;
/// * the LSCF pole and the LSFD-refined frequency disagreeing: by their difference;
/// * a mode added from the fit's residual (no stable pole in the stabilisation diagram): to
///   half the typical half-power half-width, `ζ_typ/2`.
///
/// A genuinely more damped mode only loses weight.
#[must_use]
pub fn identified_freq_sigma(m: &identify::IdentifiedMode, typical: f64) -> f64 {
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let excess = finite(m.damping_ratio - typical).max(0.0);
    let refined = finite((m.freq_hz - m.lscf_freq_hz) / m.freq_hz).abs();
    let unstable = if m.stable_count == 0 {
        0.5 * typical
    } else {
        0.0
    };
    IDENTIFIED_FREQ_SIGMA
        .hypot(excess)
        .hypot(refined)
        .hypot(unstable)
}

/// A residue is an amplitude feature where the mode stands this many times above the FRF's
/// noise floor in that channel (below, its magnitude is mostly the noise's).
pub const RESIDUE_MIN_PEAK_OVER_FLOOR: f64 = 10.0;

/// Identified mode `m`'s residues on the channels where it shows clearly
/// ([`RESIDUE_MIN_PEAK_OVER_FLOOR`]), each with its relative uncertainty
/// ([`residue_of`]): the amplitude features.
fn residues(
    m: &identify::IdentifiedMode,
    freq_sigma: f64,
    typical: f64,
    lines: f64,
) -> BTreeMap<String, super::features::Residue> {
    m.channels
        .iter()
        .filter(|c| c.peak_over_floor >= RESIDUE_MIN_PEAK_OVER_FLOOR)
        .filter_map(|c| residue_of(c, freq_sigma, typical, lines).map(|r| (c.channel.clone(), r)))
        .collect()
}

/// Identified mode `m`'s complex residues on every channel where it shows (the
/// identification's `shows`), for the MAC pairing ([`super::pairing`]).
fn shape_residues(
    m: &identify::IdentifiedMode,
    freq_sigma: f64,
    typical: f64,
    lines: f64,
) -> BTreeMap<String, super::features::Residue> {
    m.channels
        .iter()
        .filter_map(|c| residue_of(c, freq_sigma, typical, lines).map(|r| (c.channel.clone(), r)))
        .collect()
}

/// The residue of channel participation `c` if the mode shows there and the residue is a
/// finite, non-zero number, with the relative uncertainty of its magnitude:
///
/// * the noise's: `2/(peak/floor)` of one line, over the `√lines` independent lines of the
///   half-power band the residue is fitted from (`lines` = `2ζf/Δf`, [`half_power_lines`]);
/// * widened where the frequency's σ `freq_sigma` ([`identified_freq_sigma`]) is (a mode that
///   may be merged with a neighbour shares its residue with it) by that widening over the
///   typical damping (a shift of one half-power half-width makes the residue uncertain by
///   about its own size).
fn residue_of(
    c: &identify::ChannelParticipation,
    freq_sigma: f64,
    typical: f64,
    lines: f64,
) -> Option<super::features::Residue> {
    let ok =
        c.shows && c.residue_abs.is_finite() && c.residue_abs > 0.0 && c.residue_phase.is_finite();
    if !ok {
        return None;
    }
    let widen = (freq_sigma.powi(2) - IDENTIFIED_FREQ_SIGMA.powi(2))
        .max(0.0)
        .sqrt();
    let merged = if typical > 0.0 { widen / typical } else { 0.0 };
    let noise = 2.0 / c.peak_over_floor / lines.max(1.0).sqrt();
    Some(super::features::Residue {
        abs: c.residue_abs,
        rel_sigma: noise.hypot(merged),
        noise_sigma: noise,
        phase_rad: c.residue_phase,
    })
}

/// The modal-table CSV text of measured modes (what `feeddrive synth --format modal` writes),
/// with a `level` column when the modes state their excitation level.
#[must_use]
pub fn modal_table_csv(modes: &[MeasuredMode]) -> String {
    let rows: Vec<identify::ModalTableRow> = modes
        .iter()
        .map(|m| identify::ModalTableRow {
            position_m: m.position_m,
            mode: u32::try_from(m.mode).unwrap_or(u32::MAX),
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
        })
        .collect();
    let text = identify::modal_table_csv(&rows);
    if modes.iter().all(|m| m.level.is_none()) {
        return text;
    }
    // a `level` column after the table's own (rows in the same order)
    let mut out = String::with_capacity(text.len() + 16 * modes.len());
    for (i, line) in text.lines().enumerate() {
        out.push_str(line);
        match i.checked_sub(1).and_then(|k| modes.get(k)) {
            None => out.push_str(",level"),
            Some(m) => out.push_str(&m.level.map_or(String::new(), |l| format!(",{l:e}"))),
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(
        freq_hz: f64,
        zeta: f64,
        lscf_freq_hz: f64,
        stable_count: usize,
    ) -> identify::IdentifiedMode {
        identify::IdentifiedMode {
            freq_hz,
            damping_ratio: zeta,
            lscf_freq_hz,
            lscf_damping_ratio: zeta,
            stable_count,
            channels: vec![],
            fit_error: None,
            damping_check: identify::DampingCheck {
                channel: String::new(),
                half_power: None,
                real_part: None,
                disagrees: false,
            },
        }
    }

    /// A channel where the mode does not stand above the noise has visibility 0 for the
    /// pairing, whatever the fitted residue's share of the fitted FRF there (the noise's);
    /// where it shows, the identification's visibility, at most 1.
    #[test]
    fn a_channel_below_the_noise_has_no_visibility() {
        let channel = |name: &str, visibility: f64, shows: bool| identify::ChannelParticipation {
            channel: name.into(),
            residue_abs: 1.0,
            residue_phase: 0.0,
            visibility,
            peak: 1.0,
            peak_over_noise: if shows { 50.0 } else { 1.0 },
            peak_over_floor: if shows { 50.0 } else { 1.0 },
            shows,
        };
        let mut m = mode(767.0, 0.015, 767.0, 20);
        m.channels = vec![
            channel("motor.torque→motor.angle", 1.0, false),
            channel("table.force.y→table.disp.y", 0.4, true),
            channel("table.force.x→table.disp.x", 1.2, true),
        ];
        let v = visibility(&m);
        assert_eq!(v["motor.torque→motor.angle"], 0.0);
        assert_eq!(v["table.force.y→table.disp.y"], 0.4);
        assert_eq!(v["table.force.x→table.disp.x"], 1.0);
    }

    /// Each widening adds in quadrature; a stable mode at or below the typical damping, with
    /// LSCF and LSFD agreeing, keeps the identification's own σ.
    #[test]
    fn the_frequency_sigma_widens_with_what_says_a_mode_may_be_merged() {
        let s = |m| identified_freq_sigma(&m, 0.015);
        assert_eq!(s(mode(100.0, 0.012, 100.0, 20)), IDENTIFIED_FREQ_SIGMA);
        let want = (IDENTIFIED_FREQ_SIGMA.powi(2) + 0.009f64.powi(2)).sqrt();
        assert!((s(mode(100.0, 0.024, 100.0, 20)) - want).abs() < 1e-15);
        let want = (IDENTIFIED_FREQ_SIGMA.powi(2) + 0.02f64.powi(2)).sqrt();
        assert!((s(mode(100.0, 0.015, 98.0, 20)) - want).abs() < 1e-12);
        let want = (IDENTIFIED_FREQ_SIGMA.powi(2) + 0.0075f64.powi(2)).sqrt();
        assert!((s(mode(100.0, 0.015, 100.0, 0)) - want).abs() < 1e-15);
        assert_eq!(s(mode(100.0, f64::NAN, 100.0, 20)), IDENTIFIED_FREQ_SIGMA);
    }
}
