//! FRFs of any structure from UFF 58 records ([`crate::uff`]): channel names from the records'
//! node and direction fields (or a map to the drive's channel names), the FRF type from the
//! ordinate's specific data type or given ([`FrfType`]).

use super::{FrfChannel, IdentifyError, PositionFrfs};
use crate::uff::{Uff58Record, FUNCTION_COHERENCE, FUNCTION_FRF};
use std::collections::BTreeMap;

/// What an FRF's output is, per unit input force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrfType {
    /// Displacement over force.
    Receptance,
    /// Velocity over force.
    Mobility,
    /// Acceleration over force.
    Accelerance,
}

impl FrfType {
    /// Time-derivative order of the output: 0, 1, 2.
    #[must_use]
    pub fn order(self) -> u8 {
        match self {
            Self::Receptance => 0,
            Self::Mobility => 1,
            Self::Accelerance => 2,
        }
    }

    /// The type of derivative order 0, 1 or 2.
    #[must_use]
    pub fn from_order(order: u8) -> Option<Self> {
        match order {
            0 => Some(Self::Receptance),
            1 => Some(Self::Mobility),
            2 => Some(Self::Accelerance),
            _ => None,
        }
    }

    /// The suffix of a generic output channel name: `disp`, `vel`, `accel`.
    #[must_use]
    pub fn suffix(self) -> &'static str {
        ["disp", "vel", "accel"][usize::from(self.order())]
    }

    /// Parse `receptance`, `mobility` or `accelerance`.
    pub fn parse(s: &str) -> Result<Self, IdentifyError> {
        match s.trim() {
            "receptance" => Ok(Self::Receptance),
            "mobility" => Ok(Self::Mobility),
            "accelerance" => Ok(Self::Accelerance),
            _ => Err(IdentifyError::InvalidOption {
                name: "frf_type",
                value: s.into(),
                expected: "receptance, mobility or accelerance".into(),
            }),
        }
    }
}

/// The FRFs of a UFF file as one set of channels, and what was left out.
#[derive(Debug, Clone, PartialEq)]
pub struct UffFrfs {
    /// The FRFs (position 0: the data are not at a table position).
    pub data: PositionFrfs,
    /// The FRF type of every channel, in the order of `data.channels`.
    pub types: Vec<FrfType>,
    /// Coherence records found (function type 6), by `input→output` channel name.
    pub coherence: BTreeMap<String, Vec<(f64, f64)>>,
    /// What was left out or assumed, one sentence each.
    pub notes: Vec<String>,
}

/// Map of DOF names (`3+z`) to channel names: when the DOF is a reference (input) and when it
/// is a response (output). Read from CSV lines `dof,input,output` (either may be blank).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChannelMap {
    /// DOF → (input name, output name).
    pub map: BTreeMap<String, (Option<String>, Option<String>)>,
}

impl ChannelMap {
    /// Parse the CSV text of a map (`dof,input,output`; a first line starting with `dof` is a
    /// header; `#` starts a comment). `file` names the file in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, IdentifyError> {
        let mut map = BTreeMap::new();
        for (k, line) in text.lines().enumerate() {
            let l = line.split('#').next().unwrap_or("").trim();
            if l.is_empty() || (k == 0 && l.starts_with("dof")) {
                continue;
            }
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            if f.len() != 3 || f[0].is_empty() {
                return Err(IdentifyError::InvalidOption {
                    name: "channel_map",
                    value: format!("{file}:{}: {l:?}", k + 1),
                    expected: "lines dof,input,output (e.g. 1+z,table.force.x,table.accel.x)"
                        .into(),
                });
            }
            let opt = |s: &str| (!s.is_empty()).then(|| s.to_string());
            map.insert(f[0].to_string(), (opt(f[1]), opt(f[2])));
        }
        Ok(Self { map })
    }
}

/// The FRF records (function type 4) of `records` as channels: input the reference DOF's name
/// (`1+z`), output the response DOF's name and quantity (`3+z.accel`), or their names in
/// `map`. The FRF type comes from `frf_type` if given, else from the ordinate's specific data
/// type (8, 11, 12); a record with neither is an error. Lines at or below 0 Hz are left out (a
/// note says so); coherence records are kept by channel; other function types are skipped
/// with a note. `file` names the file in messages.
pub fn frfs_from_uff(
    records: &[Uff58Record],
    frf_type: Option<FrfType>,
    map: &ChannelMap,
    file: &str,
) -> Result<UffFrfs, IdentifyError> {
    let mut channels: Vec<FrfChannel> = Vec::new();
    let mut types = Vec::new();
    let mut coherence = BTreeMap::new();
    let mut notes = Vec::new();
    let mut skipped: BTreeMap<i32, usize> = BTreeMap::new();
    let mut dropped = 0;
    let names = |r: &Uff58Record, t: Option<FrfType>| {
        let (rf, rs) = (r.reference.name(), r.response.name());
        let input = map
            .map
            .get(&rf)
            .and_then(|m| m.0.clone())
            .unwrap_or_else(|| rf.clone());
        let output = map
            .map
            .get(&rs)
            .and_then(|m| m.1.clone())
            .unwrap_or_else(|| t.map_or(rs.clone(), |t| format!("{rs}.{}", t.suffix())));
        (input, output)
    };
    for (k, r) in records.iter().enumerate() {
        match r.function_type {
            FUNCTION_FRF => {
                let t = frf_type
                    .or_else(|| r.output_order().and_then(FrfType::from_order))
                    .ok_or_else(|| IdentifyError::InvalidOption {
                        name: "frf_type",
                        value: format!(
                            "{file}: function record {} ({}→{}) has ordinate type {}",
                            k + 1,
                            r.reference.name(),
                            r.response.name(),
                            r.ordinate.data_type
                        ),
                        expected: "ordinate 8, 11 or 12 (displacement, velocity, acceleration), or --frf-type".into(),
                    })?;
                let (input, output) = names(r, Some(t));
                if let Ok(c) = crate::linear::Channel::parse(&output) {
                    if c.order() != t.order() {
                        return Err(IdentifyError::InvalidOption {
                            name: "channel_map",
                            value: format!(
                                "{file}: function record {}: response {} mapped to {output}, but the FRF is a {}",
                                k + 1,
                                r.response.name(),
                                ["receptance", "mobility", "accelerance"][usize::from(t.order())]
                            ),
                            expected: "a channel of the FRF's quantity (disp, vel or accel)".into(),
                        });
                    }
                }
                if let Some(c) = channels
                    .iter()
                    .find(|c| c.input == input && c.output == output)
                {
                    return Err(IdentifyError::InvalidOption {
                        name: "measured",
                        value: format!(
                            "{file}: function record {} repeats channel {}",
                            k + 1,
                            c.name()
                        ),
                        expected: "one FRF record per reference and response DOF".into(),
                    });
                }
                let max = crate::limits::MAX_FRF_MAGNITUDE;
                if let Some(j) =
                    r.y.iter()
                        .position(|z| z.re.abs() > max || z.im.abs() > max)
                {
                    return Err(IdentifyError::InvalidOption {
                        name: "measured",
                        value: format!(
                            "{file}: function record {}, point {}: {}",
                            k + 1,
                            j + 1,
                            r.y[j]
                        ),
                        expected: format!("FRF values of magnitude ≤ {max:e} (docs/limits.md)"),
                    });
                }
                if r.x.len() > crate::limits::MAX_FRF_LINES {
                    return Err(IdentifyError::InvalidOption {
                        name: "measured",
                        value: format!("{file}: function record {}: {} lines", k + 1, r.x.len()),
                        expected: format!(
                            "at most {} lines per FRF (docs/limits.md)",
                            crate::limits::MAX_FRF_LINES
                        ),
                    });
                }
                let (mut f, mut h) = (Vec::new(), Vec::new());
                for (&x, &y) in r.x.iter().zip(&r.y) {
                    if x > 0.0 {
                        f.push(x);
                        h.push(y);
                    } else {
                        dropped += 1;
                    }
                }
                channels.push(FrfChannel {
                    input,
                    output,
                    freq_hz: f,
                    h,
                });
                types.push(t);
            }
            FUNCTION_COHERENCE => {
                let (input, output) = names(r, r.output_order().and_then(FrfType::from_order));
                coherence.insert(
                    format!("{input}→{output}"),
                    r.x.iter().zip(&r.y).map(|(&x, y)| (x, y.re)).collect(),
                );
            }
            t => *skipped.entry(t).or_default() += 1,
        }
    }
    if channels.is_empty() {
        return Err(IdentifyError::InvalidOption {
            name: "measured",
            value: format!("{file}: {} function records, none an FRF", records.len()),
            expected: "data sets 58 of function type 4 (FRF)".into(),
        });
    }
    if dropped > 0 {
        notes.push(format!("{file}: {dropped} lines at or below 0 Hz left out"));
    }
    for (t, n) in skipped {
        notes.push(format!(
            "{file}: {n} records of function type {t} skipped (not FRFs)"
        ));
    }
    if !coherence.is_empty() {
        notes.push(format!(
            "{file}: {} coherence records read (reported, not used as weights)",
            coherence.len()
        ));
    }
    let data = PositionFrfs {
        position_m: 0.0,
        channels,
    };
    data.validate()?;
    Ok(UffFrfs {
        data,
        types,
        coherence,
        notes,
    })
}
