//! Validation of a [`DriveModel`]: every value finite and in range, names each bad field.

use super::{DriveModel, Effect, MassProperties, ServoSpec};

/// A model value that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A field is out of range, NaN or infinite.
    #[error("model field `{field}` = {value}: expected {expected}")]
    InvalidValue {
        /// Dotted field path, e.g. `nut.ball_stiffness`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A table position outside the travel.
    #[error("table position {position_m} m is outside the travel; expected a position in [{min_m}, {max_m}] m")]
    PositionOutsideTravel {
        /// Requested position \[m\].
        position_m: f64,
        /// Lower end of the travel \[m\].
        min_m: f64,
        /// Upper end of the travel \[m\].
        max_m: f64,
    },
    /// Values that are fine one by one but contradict each other.
    #[error("model is inconsistent: {problem}")]
    Inconsistent {
        /// Dotted paths of the fields involved, e.g. `["nut.helix_angle", "screw.lead"]`.
        fields: Vec<String>,
        /// What contradicts what, with the values.
        problem: String,
    },
}

impl ModelError {
    /// Dotted paths of the fields the error is about (empty for a position outside the travel).
    #[must_use]
    pub fn fields(&self) -> Vec<&str> {
        match self {
            ModelError::InvalidValue { field, .. } => vec![field.as_str()],
            ModelError::Inconsistent { fields, .. } => fields.iter().map(String::as_str).collect(),
            ModelError::PositionOutsideTravel { .. } => vec![],
        }
    }
}

/// What a checked number must be.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Range {
    /// > 0 and finite.
    Positive,
    /// ≥ 0 and finite.
    NonNegative,
    /// finite.
    Finite,
    /// in the open interval (lo, hi).
    Open(f64, f64),
    /// in the half-open interval (lo, hi].
    OpenClosed(f64, f64),
    /// in the closed interval [lo, hi].
    Closed(f64, f64),
}

impl Range {
    /// What a value must be, e.g. "a finite number > 0" or "a finite number in (-1, 0.5)".
    pub(crate) fn expected(self) -> String {
        match self {
            Range::Positive => "a finite number > 0".into(),
            Range::NonNegative => "a finite number ≥ 0".into(),
            Range::Finite => "a finite number".into(),
            Range::Open(lo, hi) => format!("a finite number in ({lo}, {hi})"),
            Range::OpenClosed(lo, hi) => format!("a finite number in ({lo}, {hi}]"),
            Range::Closed(lo, hi) => format!("a finite number in [{lo}, {hi}]"),
        }
    }
    pub(crate) fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Finite => true,
                Range::Open(lo, hi) => v > lo && v < hi,
                Range::OpenClosed(lo, hi) => v > lo && v <= hi,
                Range::Closed(lo, hi) => v >= lo && v <= hi,
            }
    }
}

/// Largest magnitude of any model number (SI units): 1e16. The stiffest value of a drive is a
/// Young's modulus (~2e11 Pa); `tests/paper001_lumped_limit.rs` uses 1e4 times that (2.1e15)
/// as its rigid-screw limit; far beyond, sums and squares in the linear algebra lose every
/// digit.
pub const MAX_MAGNITUDE: f64 = 1e16;

/// Longest damping time constant c/k of a spring–damper pair \[s\]: 1 s. With c/k = τ a
/// mode at f Hz has a damping ratio of about π·f·τ, so beyond 1 s every mode above 1 Hz is
/// overdamped and the drive has no modes at all (the default drive uses τ = 2e-5 s).
pub const MAX_DAMPING_TIME_S: f64 = 1.0;

struct Checker {
    first: Option<ModelError>,
}

impl Checker {
    fn num(&mut self, field: &str, v: f64, r: Range) {
        if self.first.is_none() && !r.holds(v) {
            self.first = Some(ModelError::InvalidValue {
                field: field.to_string(),
                value: crate::limits::num(v),
                expected: r.expected(),
            });
        } else if self.first.is_none() && v.abs() > MAX_MAGNITUDE {
            self.first = Some(ModelError::InvalidValue {
                field: field.to_string(),
                value: crate::limits::num(v),
                expected: format!(
                    "{} of magnitude ≤ 1e16 (SI units: no drive parameter comes near; see \
                     docs/limits.md)",
                    r.expected()
                ),
            });
        }
    }
    fn count(&mut self, field: &str, v: usize, min: usize) {
        self.count_in(field, v, min, usize::MAX, "");
    }
    fn count_in(&mut self, field: &str, v: usize, min: usize, max: usize, why: &str) {
        if self.first.is_none() && !(min..=max).contains(&v) {
            self.first = Some(ModelError::InvalidValue {
                field: field.to_string(),
                value: format!("{v}"),
                expected: if max == usize::MAX {
                    format!("an integer ≥ {min}")
                } else {
                    format!("an integer in [{min}, {max}] ({why}; see docs/limits.md)")
                },
            });
        }
    }
    fn mass(&mut self, field: &str, m: &MassProperties) {
        self.num(&format!("{field}.mass"), m.mass, Range::Positive);
        for i in 0..3 {
            self.num(&format!("{field}.com[{i}]"), m.com[i], Range::Finite);
            for j in 0..3 {
                self.num(
                    &format!("{field}.inertia[{i}][{j}]"),
                    m.inertia[(i, j)],
                    Range::Finite,
                );
            }
            self.num(
                &format!("{field}.inertia[{i}][{i}]"),
                m.inertia[(i, i)],
                Range::NonNegative,
            );
        }
    }
}

impl DriveModel {
    /// Check every value; the first bad one is returned with its field path.
    pub fn validate(&self) -> Result<(), ModelError> {
        use Range::*;
        let mut c = Checker { first: None };
        let s = &self.screw;
        c.num("screw.length", s.length, Positive);
        c.num("screw.nominal_diameter", s.nominal_diameter, Positive);
        c.num("screw.root_diameter", s.root_diameter, Positive);
        c.num("screw.lead", s.lead, Positive);
        c.num("screw.young_modulus", s.young_modulus, Positive);
        c.num("screw.poisson_ratio", s.poisson_ratio, Open(-1.0, 0.5));
        c.num("screw.density", s.density, Positive);
        c.count_in(
            "screw.elements",
            s.elements,
            2,
            crate::limits::MAX_SCREW_ELEMENTS,
            "the dense eigenproblem of the full screw grows with its cube",
        );
        c.count_in(
            "screw.modes",
            s.modes,
            1,
            crate::limits::MAX_SCREW_MODES,
            "fixed-interface modes of the reduced screw",
        );
        c.num(
            "screw.structural_damping_s",
            s.structural_damping_s,
            NonNegative,
        );
        c.num("motor.inertia", self.motor.inertia, Positive);
        c.num("motor.damping", self.motor.damping, NonNegative);
        c.mass("table.mass", &self.table.mass);
        c.num("table.travel.min", self.table.travel.0, Finite);
        c.num("table.travel.max", self.table.travel.1, Finite);
        let tb = &self.thrust_bearing;
        c.num("thrust_bearing.position", tb.position, Finite);
        c.num(
            "thrust_bearing.axial_stiffness",
            tb.axial_stiffness,
            Positive,
        );
        c.num(
            "thrust_bearing.radial_stiffness",
            tb.radial_stiffness,
            Positive,
        );
        c.num(
            "thrust_bearing.tilting_stiffness",
            tb.tilting_stiffness,
            NonNegative,
        );
        c.num(
            "thrust_bearing.axial_damping",
            tb.axial_damping,
            NonNegative,
        );
        c.num(
            "thrust_bearing.radial_damping",
            tb.radial_damping,
            NonNegative,
        );
        c.num(
            "thrust_bearing.tilting_damping",
            tb.tilting_damping,
            NonNegative,
        );
        let rb = &self.radial_bearing;
        c.num("radial_bearing.position", rb.position, Finite);
        c.num(
            "radial_bearing.radial_stiffness",
            rb.radial_stiffness,
            Positive,
        );
        c.num(
            "radial_bearing.radial_damping",
            rb.radial_damping,
            NonNegative,
        );
        c.num(
            "coupling.torsional_stiffness",
            self.coupling.torsional_stiffness,
            Positive,
        );
        c.num(
            "coupling.torsional_damping",
            self.coupling.torsional_damping,
            NonNegative,
        );
        let n = &self.nut;
        c.num("nut.ball_stiffness", n.ball_stiffness, Positive);
        c.num("nut.ball_damping", n.ball_damping, NonNegative);
        c.num(
            "nut.contact_angle",
            n.contact_angle,
            OpenClosed(0.0, std::f64::consts::FRAC_PI_2),
        );
        c.num(
            "nut.helix_angle",
            n.helix_angle,
            Open(0.0, std::f64::consts::FRAC_PI_2),
        );
        c.num("nut.ball_circle_radius", n.ball_circle_radius, Positive);
        c.num("nut.ball_radius", n.ball_radius, Positive);
        c.num("nut.length", n.length, Positive);
        c.num("nut.lateral_strength", n.lateral_strength, NonNegative);
        c.count("nut.ball_sets", n.ball_sets.len(), 1);
        c.count_in(
            "nut.ball_sets",
            n.ball_sets
                .iter()
                .fold(0usize, |a, b| a.saturating_add(b.count)),
            1,
            crate::limits::MAX_BALLS,
            "balls summed over the ball sets, each a contact element",
        );
        for (i, b) in n.ball_sets.iter().enumerate() {
            c.count(&format!("nut.ball_sets[{i}].count"), b.count, 1);
            c.num(
                &format!("nut.ball_sets[{i}].phi_start"),
                b.phi_start,
                Finite,
            );
            c.num(&format!("nut.ball_sets[{i}].phi_end"), b.phi_end, Finite);
            c.num(
                &format!("nut.ball_sets[{i}].axial_offset"),
                b.axial_offset,
                Finite,
            );
            if c.first.is_none() && b.flank != 1 && b.flank != -1 {
                c.first = Some(ModelError::InvalidValue {
                    field: format!("nut.ball_sets[{i}].flank"),
                    value: b.flank.to_string(),
                    expected: "+1 or -1".into(),
                });
            }
        }
        let g = &self.guideway;
        c.num("guideway.lateral_stiffness", g.lateral_stiffness, Positive);
        c.num(
            "guideway.vertical_stiffness",
            g.vertical_stiffness,
            Positive,
        );
        c.num("guideway.lateral_damping", g.lateral_damping, NonNegative);
        c.num("guideway.vertical_damping", g.vertical_damping, NonNegative);
        c.num("guideway.axial_damping", g.axial_damping, NonNegative);
        c.count("guideway.carriages", g.carriages.len(), 2);
        for (i, cr) in g.carriages.iter().enumerate() {
            for k in 0..3 {
                c.num(
                    &format!("guideway.carriages[{i}].position[{k}]"),
                    cr.position[k],
                    Finite,
                );
            }
        }
        if let Some(p) = &self.preload {
            c.num("preload.preload", p.preload, NonNegative);
            c.num("preload.residual_preload", p.residual_preload, NonNegative);
            c.num("preload.reference_preload", p.reference_preload, Positive);
        }
        if let Some(t) = &self.thrust_torque {
            c.num("thrust_torque.coefficient", t.coefficient, Finite);
        }
        if let Some(p) = &self.payload {
            c.mass("payload.mass", &p.mass);
        }
        if let Some(f) = &self.friction {
            c.num("friction.guideway_coulomb", f.guideway_coulomb, NonNegative);
            c.num("friction.bearing_coulomb", f.bearing_coulomb, NonNegative);
            c.num("friction.guideway_viscous", f.guideway_viscous, NonNegative);
            c.num("friction.bearing_viscous", f.bearing_viscous, NonNegative);
            c.num(
                "friction.guideway_presliding",
                f.guideway_presliding,
                Positive,
            );
            c.num(
                "friction.bearing_presliding",
                f.bearing_presliding,
                Positive,
            );
            c.num(
                "friction.guideway_bristle_damping",
                f.guideway_bristle_damping,
                NonNegative,
            );
            c.num(
                "friction.bearing_bristle_damping",
                f.bearing_bristle_damping,
                NonNegative,
            );
        }
        if let Some(b) = &self.backlash {
            c.num("backlash.width", b.width, NonNegative);
        }
        if let Some(e) = c.first {
            return Err(e);
        }
        // relations between values
        let bad = |fields: &[&str], problem: String| {
            Err(ModelError::Inconsistent {
                fields: fields.iter().map(|f| f.to_string()).collect(),
                problem,
            })
        };
        if s.root_diameter > s.nominal_diameter {
            return bad(
                &["screw.root_diameter", "screw.nominal_diameter"],
                format!(
                    "screw root diameter {} m exceeds the nominal diameter {} m; expected root ≤ nominal",
                    s.root_diameter, s.nominal_diameter
                ),
            );
        }
        for (effect, present, spec) in [
            (Effect::NutPreload, self.preload.is_some(), "preload"),
            (Effect::CoulombFriction, self.friction.is_some(), "friction"),
            (Effect::Backlash, self.backlash.is_some(), "backlash"),
        ] {
            if self.has(effect) && !present {
                return bad(
                    &["effects.enabled", spec],
                    format!(
                        "effect `{effect}` is switched on but the model has no `{spec}` \
                         parameters; expected `{spec}` to be given (or the effect off)"
                    ),
                );
            }
        }
        if self.has(Effect::NutPreload) && self.has(Effect::Backlash) {
            return bad(
                &["effects.enabled", "preload.preload", "backlash.width"],
                "effects `nut-preload` and `backlash` are both switched on; a preloaded double \
                 nut has no lost motion (its residual preload models the nearly unpreloaded \
                 nut); expected at most one of them"
                    .to_string(),
            );
        }
        if let Some(sv) = &self.servo {
            sv.validate()?;
        }
        let (lo, hi) = self.table.travel;
        if lo >= hi {
            return bad(
                &["table.travel"],
                format!("table travel [{lo}, {hi}] m is empty; expected min < max"),
            );
        }
        for (field, x) in [
            ("thrust_bearing.position", tb.position),
            ("radial_bearing.position", rb.position),
        ] {
            if !(0.0..=s.length).contains(&x) {
                return bad(
                    &[field, "screw.length"],
                    format!(
                        "{field} = {x} m is off the screw; expected a position in [0, {}] m (the screw length)",
                        s.length
                    ),
                );
            }
        }
        let span = n
            .ball_sets
            .iter()
            .map(|b| {
                let a =
                    b.phi_start.min(b.phi_end) / std::f64::consts::TAU * s.lead + b.axial_offset;
                let z =
                    b.phi_start.max(b.phi_end) / std::f64::consts::TAU * s.lead + b.axial_offset;
                (a, z)
            })
            .fold((0.0f64, 0.0f64), |acc, (a, z)| (acc.0.min(a), acc.1.max(z)));
        if lo + span.0 < 0.0 || hi + span.1 > s.length {
            return bad(
                &["table.travel", "screw.length", "nut.ball_sets", "screw.lead"],
                format!(
                    "the balls of the nut reach from x = {:.4} m to {:.4} m over the travel [{lo}, {hi}] m; \
                     expected them to stay on the screw [0, {}] m",
                    lo + span.0,
                    hi + span.1,
                    s.length
                ),
            );
        }
        let tan_helix = s.lead / (std::f64::consts::TAU * n.ball_circle_radius);
        if (n.helix_angle.tan() / tan_helix - 1.0).abs() > 0.05 {
            return bad(
                &["nut.helix_angle", "screw.lead", "nut.ball_circle_radius"],
                format!(
                    "nut helix angle {:.3}° does not fit lead {} m at ball-circle radius {} m; \
                     expected atan(lead / 2πR) = {:.3}° within 5 % in tan",
                    n.helix_angle.to_degrees(),
                    s.lead,
                    n.ball_circle_radius,
                    tan_helix.atan().to_degrees()
                ),
            );
        }
        self.check_geometry()?;
        self.check_damping()
    }

    /// Geometry that cannot be built: balls larger than their circle, a nut longer than the
    /// screw, bearings swapped or inside the travel, a carriage listed twice.
    fn check_geometry(&self) -> Result<(), ModelError> {
        let (s, n) = (&self.screw, &self.nut);
        let bad = |fields: &[&str], problem: String| {
            Err(ModelError::Inconsistent {
                fields: fields.iter().map(|f| f.to_string()).collect(),
                problem,
            })
        };
        let num = crate::limits::num;
        if n.ball_radius >= n.ball_circle_radius {
            return bad(
                &["nut.ball_radius", "nut.ball_circle_radius"],
                format!(
                    "ball radius {} m is not smaller than the ball-circle radius {} m; expected \
                     ball radius < ball-circle radius (the ball centres lie on the circle)",
                    num(n.ball_radius),
                    num(n.ball_circle_radius)
                ),
            );
        }
        if n.length > s.length {
            return bad(
                &["nut.length", "screw.length"],
                format!(
                    "nut length {} m exceeds the screw length {} m; expected a nut shorter \
                     than the screw",
                    num(n.length),
                    num(s.length)
                ),
            );
        }
        let (tb, rb) = (self.thrust_bearing.position, self.radial_bearing.position);
        if tb >= rb {
            return bad(
                &["thrust_bearing.position", "radial_bearing.position"],
                format!(
                    "thrust bearing at x = {} m, radial bearing at x = {} m; expected the thrust \
                     bearing at the motor end (x = 0 is the thrust-bearing end) and the radial \
                     bearing beyond it (swapped?)",
                    num(tb),
                    num(rb)
                ),
            );
        }
        // the nut (centre x_t, half length on each side) must not run into a bearing
        let (lo, hi) = self.table.travel;
        let half = n.length / 2.0;
        for (field, x) in [
            ("thrust_bearing.position", tb),
            ("radial_bearing.position", rb),
        ] {
            if x > lo - half && x < hi + half {
                return bad(
                    &[field, "table.travel", "nut.length"],
                    format!(
                        "{field} = {} m lies inside the nut's path [{}, {}] m (travel [{}, {}] m \
                         ± half the nut length {} m); expected the bearings outside the travel",
                        num(x),
                        num(lo - half),
                        num(hi + half),
                        num(lo),
                        num(hi),
                        num(half)
                    ),
                );
            }
        }
        for (i, c) in self.guideway.carriages.iter().enumerate() {
            if let Some(k) = self.guideway.carriages[..i]
                .iter()
                .position(|d| d.link == c.link)
            {
                return bad(
                    &[&format!("guideway.carriages[{i}]")],
                    format!(
                        "carriage `{}` is listed twice (carriages {k} and {i}); expected each \
                         carriage link once",
                        crate::limits::shorten(&c.link)
                    ),
                );
            }
        }
        Ok(())
    }

    /// Each damper with its spring: c/k ≤ [`MAX_DAMPING_TIME_S`] (else every mode is
    /// overdamped), the screw's Rayleigh β too.
    fn check_damping(&self) -> Result<(), ModelError> {
        let tb = &self.thrust_bearing;
        let rb = &self.radial_bearing;
        let g = &self.guideway;
        let pairs: [(&str, f64, &str, f64); 8] = [
            (
                "thrust_bearing.axial_damping",
                tb.axial_damping,
                "thrust_bearing.axial_stiffness",
                tb.axial_stiffness,
            ),
            (
                "thrust_bearing.radial_damping",
                tb.radial_damping,
                "thrust_bearing.radial_stiffness",
                tb.radial_stiffness,
            ),
            (
                "thrust_bearing.tilting_damping",
                tb.tilting_damping,
                "thrust_bearing.tilting_stiffness",
                tb.tilting_stiffness,
            ),
            (
                "radial_bearing.radial_damping",
                rb.radial_damping,
                "radial_bearing.radial_stiffness",
                rb.radial_stiffness,
            ),
            (
                "coupling.torsional_damping",
                self.coupling.torsional_damping,
                "coupling.torsional_stiffness",
                self.coupling.torsional_stiffness,
            ),
            (
                "nut.ball_damping",
                self.nut.ball_damping,
                "nut.ball_stiffness",
                self.nut.ball_stiffness,
            ),
            (
                "guideway.lateral_damping",
                g.lateral_damping,
                "guideway.lateral_stiffness",
                g.lateral_stiffness,
            ),
            (
                "guideway.vertical_damping",
                g.vertical_damping,
                "guideway.vertical_stiffness",
                g.vertical_stiffness,
            ),
        ];
        let num = crate::limits::num;
        for (cf, c, kf, k) in pairs {
            // a zero stiffness (tilting) with damping: compare with the other bearing values
            if k > 0.0 && c / k > MAX_DAMPING_TIME_S {
                return Err(ModelError::Inconsistent {
                    fields: vec![cf.to_string(), kf.to_string()],
                    problem: format!(
                        "damping {cf} = {} over stiffness {kf} = {} is a time constant of {} s; \
                         expected c/k ≤ {MAX_DAMPING_TIME_S} s (beyond it every mode above 1 Hz \
                         is overdamped; typical values are 1e-5 to 1e-4 s)",
                        num(c),
                        num(k),
                        num(c / k)
                    ),
                });
            }
        }
        let beta = self.screw.structural_damping_s;
        if beta > MAX_DAMPING_TIME_S {
            return Err(ModelError::InvalidValue {
                field: "screw.structural_damping_s".into(),
                value: num(beta),
                expected: format!(
                    "a Rayleigh β ≤ {MAX_DAMPING_TIME_S} s (β·π·f is the damping ratio at f Hz; \
                     typical 1e-6 s)"
                ),
            });
        }
        Ok(())
    }
}

impl ServoSpec {
    /// Check every value (field paths `servo.…`); the first bad one is returned.
    pub fn validate(&self) -> Result<(), ModelError> {
        use Range::*;
        let mut c = Checker { first: None };
        c.num("servo.position_gain", self.position_gain, Positive);
        c.num("servo.velocity_gain", self.velocity_gain, Positive);
        if let Some(tn) = self.velocity_integral_time {
            c.num("servo.velocity_integral_time", tn, Positive);
        }
        c.num(
            "servo.current_bandwidth_hz",
            self.current_bandwidth_hz,
            Positive,
        );
        c.num("servo.torque_limit", self.torque_limit, Positive);
        c.num("servo.sample_time", self.sample_time, Positive);
        c.num(
            "servo.velocity_feedforward",
            self.velocity_feedforward,
            Closed(0.0, 1.0),
        );
        if let Some(e) = c.first {
            return Err(e);
        }
        // sampled P position loop with an ideal inner loop: e_{k+1} = (1 − K_v·T_s)·e_k, stable
        // only for K_v·T_s < 2 (the discrete integrator of any sampled-data text, e.g.
        // Franklin, Powell & Workman, "Digital Control of Dynamic Systems", 3rd ed., ch. 4)
        let kt = self.position_gain * self.sample_time;
        if kt >= 2.0 {
            return Err(ModelError::Inconsistent {
                fields: vec!["servo.position_gain".into(), "servo.sample_time".into()],
                problem: format!(
                    "servo position gain {} 1/s × sample time {} s = {kt}: the sampled \
                     position loop is unstable unless K_v·T_s < 2 (expected K_v·T_s well below 1)",
                    self.position_gain, self.sample_time
                ),
            });
        }
        Ok(())
    }
}

/// A value that is valid but far outside what drives have: most likely a unit slip (a
/// modulus in GPa written as Pa, millimetres as metres, radians as degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelWarning {
    /// Dotted field path, e.g. `screw.young_modulus`.
    pub field: String,
    /// What is odd, the usual range and the likely unit.
    pub message: String,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "model field `{}`: {}", self.field, self.message)
    }
}

/// Usual range of a quantity and the unit slips that would explain a value outside it.
struct Usual {
    lo: f64,
    hi: f64,
    unit: &'static str,
    /// (factor, reading): `value × factor` in range means the value was given in `reading`.
    slips: &'static [(f64, &'static str)],
}

const LENGTH: Usual = Usual {
    lo: 1e-4,
    hi: 20.0,
    unit: "m",
    slips: &[(1e-3, "millimetres"), (1e-6, "micrometres")],
};
const MODULUS: Usual = Usual {
    lo: 1e9,
    hi: 1e12,
    unit: "Pa",
    slips: &[(1e9, "GPa"), (1e6, "MPa"), (1e3, "kPa")],
};
const DENSITY: Usual = Usual {
    lo: 500.0,
    hi: 25_000.0,
    unit: "kg/m³",
    slips: &[(1e3, "g/cm³"), (1e-3, "g/m³")],
};
const STIFFNESS: Usual = Usual {
    lo: 1e4,
    hi: 1e12,
    unit: "N/m",
    slips: &[(1e6, "N/µm"), (1e3, "N/mm")],
};
const TORSION: Usual = Usual {
    lo: 10.0,
    hi: 1e8,
    unit: "N·m/rad",
    slips: &[(1e-3, "N·mm/rad")],
};
const MASS: Usual = Usual {
    lo: 0.05,
    hi: 1e4,
    unit: "kg",
    slips: &[(1e-3, "grams")],
};

fn usual(out: &mut Vec<ModelWarning>, field: &str, v: f64, u: &Usual) {
    if v.is_nan() || v <= 0.0 || (u.lo..=u.hi).contains(&v) {
        return;
    }
    let side = if v < u.lo { "below" } else { "above" };
    let slip = u
        .slips
        .iter()
        .find(|(f, _)| (u.lo..=u.hi).contains(&(v * f)))
        .map_or(String::new(), |(f, r)| {
            format!(
                "; given in {r}? ({} {} would be usual)",
                crate::limits::num(v * f),
                u.unit
            )
        });
    out.push(ModelWarning {
        field: field.into(),
        message: format!(
            "{} {} is far {side} the usual range [{}, {}] {}{slip}",
            crate::limits::num(v),
            u.unit,
            crate::limits::num(u.lo),
            crate::limits::num(u.hi),
            u.unit
        ),
    });
}

impl DriveModel {
    /// Values that are valid but implausible for a feed drive, each naming the likely unit
    /// slip (a modulus of 210 Pa: GPa?; a 600 m screw: millimetres?; a contact angle of
    /// 1.309°: radians?). Empty for the default drive. The CLI prints them as warnings.
    #[must_use]
    pub fn warnings(&self) -> Vec<ModelWarning> {
        let mut w = Vec::new();
        let s = &self.screw;
        usual(&mut w, "screw.length", s.length, &LENGTH);
        usual(
            &mut w,
            "screw.nominal_diameter",
            s.nominal_diameter,
            &LENGTH,
        );
        usual(&mut w, "screw.root_diameter", s.root_diameter, &LENGTH);
        usual(&mut w, "screw.lead", s.lead, &LENGTH);
        usual(&mut w, "screw.young_modulus", s.young_modulus, &MODULUS);
        usual(&mut w, "screw.density", s.density, &DENSITY);
        let n = &self.nut;
        usual(
            &mut w,
            "nut.ball_circle_radius",
            n.ball_circle_radius,
            &LENGTH,
        );
        usual(&mut w, "nut.ball_radius", n.ball_radius, &LENGTH);
        usual(&mut w, "nut.length", n.length, &LENGTH);
        usual(&mut w, "nut.ball_stiffness", n.ball_stiffness, &STIFFNESS);
        usual(
            &mut w,
            "thrust_bearing.axial_stiffness",
            self.thrust_bearing.axial_stiffness,
            &STIFFNESS,
        );
        usual(
            &mut w,
            "thrust_bearing.radial_stiffness",
            self.thrust_bearing.radial_stiffness,
            &STIFFNESS,
        );
        usual(
            &mut w,
            "radial_bearing.radial_stiffness",
            self.radial_bearing.radial_stiffness,
            &STIFFNESS,
        );
        usual(
            &mut w,
            "guideway.lateral_stiffness",
            self.guideway.lateral_stiffness,
            &STIFFNESS,
        );
        usual(
            &mut w,
            "guideway.vertical_stiffness",
            self.guideway.vertical_stiffness,
            &STIFFNESS,
        );
        usual(&mut w, "table.mass.mass", self.table.mass.mass, &MASS);
        usual(
            &mut w,
            "coupling.torsional_stiffness",
            self.coupling.torsional_stiffness,
            &TORSION,
        );
        // angles are written in degrees: a value below ~1.6 "degrees" is most likely radians
        for (field, a) in [
            ("nut.contact_angle", n.contact_angle),
            ("nut.helix_angle", n.helix_angle),
        ] {
            let deg = a.to_degrees();
            if deg < std::f64::consts::FRAC_PI_2 + 1e-9 {
                w.push(ModelWarning {
                    field: field.into(),
                    message: format!(
                        "{}° is a very small angle; given in radians? ({:.1}° if so; the file's \
                         angles are in degrees)",
                        crate::limits::num(deg),
                        deg.to_degrees()
                    ),
                });
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::samples;

    fn invalid(edit: impl FnOnce(&mut DriveModel)) -> ModelError {
        let mut m = samples::default_drive();
        edit(&mut m);
        m.validate().unwrap_err()
    }

    #[test]
    fn default_drive_is_valid() {
        samples::default_drive().validate().unwrap();
    }

    #[test]
    fn bad_values_name_field_value_and_range() {
        let e = invalid(|m| m.nut.ball_stiffness = -1.37e8);
        assert_eq!(e.fields(), ["nut.ball_stiffness"]);
        assert_eq!(
            e.to_string(),
            "model field `nut.ball_stiffness` = -1.37e8: expected a finite number > 0"
        );
        let e = invalid(|m| m.screw.poisson_ratio = f64::NAN);
        assert!(
            e.to_string()
                .contains("= NaN: expected a finite number in (-1, 0.5)"),
            "{e}"
        );
        let e = invalid(|m| m.nut.contact_angle = 2.0);
        assert!(e.to_string().contains("in (0, 1.5707963267948966]"), "{e}");
        let e = invalid(|m| m.motor.inertia = 0.0);
        assert_eq!(e.fields(), ["motor.inertia"]);
        let e = invalid(|m| m.screw.elements = 1);
        assert!(
            e.to_string()
                .contains("`screw.elements` = 1: expected an integer in [2, 400]"),
            "{e}"
        );
        let e = invalid(|m| m.nut.ball_sets[0].flank = 0);
        assert_eq!(e.fields(), ["nut.ball_sets[0].flank"]);
        let e = invalid(|m| m.guideway.carriages.truncate(1));
        assert_eq!(e.fields(), ["guideway.carriages"]);
        let e = invalid(|m| m.table.mass.inertia[(1, 1)] = -1.0);
        assert_eq!(e.fields(), ["table.mass.inertia[1][1]"]);
    }

    #[test]
    fn contradictions_name_every_field_involved() {
        let e = invalid(|m| m.screw.root_diameter = 0.025);
        assert!(matches!(e, ModelError::Inconsistent { .. }), "{e:?}");
        assert_eq!(
            e.fields(),
            ["screw.root_diameter", "screw.nominal_diameter"]
        );
        let e = invalid(|m| m.table.travel = (0.2, 0.1));
        assert_eq!(e.fields(), ["table.travel"]);
        assert!(e.to_string().contains("expected min < max"), "{e}");
        let e = invalid(|m| m.radial_bearing.position = 0.7);
        assert_eq!(e.fields(), ["radial_bearing.position", "screw.length"]);
        let e = invalid(|m| m.table.travel.1 = 0.59);
        assert_eq!(
            e.fields(),
            [
                "table.travel",
                "screw.length",
                "nut.ball_sets",
                "screw.lead"
            ]
        );
        // 0.59 m + 0.75 turn × 20 mm = 0.605 m > 0.6 m
        assert!(e.to_string().contains("to 0.6050 m"), "{e}");
        let e = invalid(|m| m.nut.helix_angle = 25f64.to_radians());
        assert_eq!(
            e.fields(),
            ["nut.helix_angle", "screw.lead", "nut.ball_circle_radius"]
        );
        assert!(
            e.to_string()
                .contains("expected atan(lead / 2πR) = 17.657°"),
            "{e}"
        );
    }

    #[test]
    fn effect_parameters_name_their_fields() {
        use crate::model::{BacklashSpec, FrictionSpec, PreloadSpec};
        let preload = PreloadSpec {
            preload: 500.0,
            residual_preload: 20.0,
            reference_preload: 1000.0,
        };
        let friction = FrictionSpec {
            guideway_coulomb: 50.0,
            bearing_coulomb: 0.05,
            guideway_viscous: 0.0,
            bearing_viscous: 0.0,
            guideway_presliding: 1e-6,
            bearing_presliding: 1e-4,
            guideway_bristle_damping: 0.0,
            bearing_bristle_damping: 0.0,
        };
        let with = |edit: &dyn Fn(&mut DriveModel)| {
            invalid(|m| {
                m.preload = Some(preload.clone());
                m.friction = Some(friction.clone());
                m.backlash = Some(BacklashSpec { width: 5e-6 });
                edit(m);
            })
        };
        let e = with(&|m| m.preload.as_mut().unwrap().residual_preload = -1.0);
        assert_eq!(e.fields(), ["preload.residual_preload"]);
        let e = with(&|m| m.preload.as_mut().unwrap().reference_preload = 0.0);
        assert_eq!(e.fields(), ["preload.reference_preload"]);
        assert!(
            e.to_string().contains("expected a finite number > 0"),
            "{e}"
        );
        let e = with(&|m| m.friction.as_mut().unwrap().guideway_viscous = -1.0);
        assert_eq!(e.fields(), ["friction.guideway_viscous"]);
        let e = with(&|m| m.friction.as_mut().unwrap().bearing_presliding = 0.0);
        assert_eq!(e.fields(), ["friction.bearing_presliding"]);
        let e = with(&|m| m.friction.as_mut().unwrap().guideway_bristle_damping = f64::NAN);
        assert_eq!(e.fields(), ["friction.guideway_bristle_damping"]);
        let e = with(&|m| m.backlash.as_mut().unwrap().width = -1e-6);
        assert_eq!(e.fields(), ["backlash.width"]);
        // an effect switched on without its parameters
        for (effect, spec) in [
            (Effect::NutPreload, "preload"),
            (Effect::CoulombFriction, "friction"),
            (Effect::Backlash, "backlash"),
        ] {
            let e = invalid(|m| m.effects.enable(effect));
            assert_eq!(e.fields(), ["effects.enabled", spec]);
            assert!(e.to_string().contains(effect.id()), "{e}");
        }
        // a preloaded double nut has no lost motion
        let e = with(&|m| {
            m.effects.enable(Effect::NutPreload);
            m.effects.enable(Effect::Backlash);
        });
        assert_eq!(
            e.fields(),
            ["effects.enabled", "preload.preload", "backlash.width"]
        );
        // each of them alone is fine
        for effect in [
            Effect::NutPreload,
            Effect::CoulombFriction,
            Effect::Backlash,
        ] {
            let mut m = samples::default_drive();
            m.preload = Some(preload.clone());
            m.friction = Some(friction.clone());
            m.backlash = Some(BacklashSpec { width: 5e-6 });
            m.effects.enable(effect);
            m.validate().unwrap();
        }
    }

    #[test]
    fn servo_values_name_their_fields() {
        let ok = samples::default_drive();
        let base = ok.servo.clone().expect("the default drive has a servo");
        let with = |edit: &dyn Fn(&mut crate::model::ServoSpec)| {
            invalid(|m| {
                let mut s = base.clone();
                edit(&mut s);
                m.servo = Some(s);
            })
        };
        let e = with(&|s| s.position_gain = 0.0);
        assert_eq!(e.fields(), ["servo.position_gain"]);
        assert_eq!(
            e.to_string(),
            "model field `servo.position_gain` = 0: expected a finite number > 0"
        );
        let e = with(&|s| s.velocity_gain = f64::NAN);
        assert_eq!(e.fields(), ["servo.velocity_gain"]);
        let e = with(&|s| s.velocity_integral_time = Some(-0.01));
        assert_eq!(e.fields(), ["servo.velocity_integral_time"]);
        let e = with(&|s| s.current_bandwidth_hz = f64::INFINITY);
        assert_eq!(e.fields(), ["servo.current_bandwidth_hz"]);
        let e = with(&|s| s.torque_limit = -7.0);
        assert_eq!(e.fields(), ["servo.torque_limit"]);
        let e = with(&|s| s.sample_time = 0.0);
        assert_eq!(e.fields(), ["servo.sample_time"]);
        let e = with(&|s| s.velocity_feedforward = 1.5);
        assert_eq!(e.fields(), ["servo.velocity_feedforward"]);
        assert!(e.to_string().contains("in [0, 1]"), "{e}");
        let e = with(&|s| s.sample_time = 0.05);
        assert_eq!(e.fields(), ["servo.position_gain", "servo.sample_time"]);
        assert!(e.to_string().contains("K_v·T_s < 2"), "{e}");
        // a proportional velocity loop and full feed-forward are fine
        let mut m = ok.clone();
        let s = m.servo.as_mut().unwrap();
        s.velocity_integral_time = None;
        s.velocity_feedforward = 1.0;
        m.validate().unwrap();
    }

    #[test]
    fn position_outside_travel_has_no_field() {
        let e = samples::default_drive().check_position(0.5).unwrap_err();
        assert!(e.fields().is_empty());
    }
}
