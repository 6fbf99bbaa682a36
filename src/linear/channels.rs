//! Input and output channels: a named place and direction on the drive (like ADAMS/Vibration's
//! input and output channels, paper 000 §3.5).
//!
//! Grammar: `<body>.<quantity>[.<axis>][@<x_m>]`
//!
//! | body | inputs | outputs |
//! |---|---|---|
//! | `motor` | `torque` | `angle`, `angvel`, `angaccel` |
//! | `table` | `force.{x,y,z}`, `torque.{x,y,z}` | `disp.{x,y,z}`, `vel.…`, `accel.…`, `rot.{x,y,z}`, `angvel.…`, `angaccel.…` |
//! | `screw` (at `@x` m from the thrust bearing) | `force.{x,y,z}@x`, `torque.{x,y,z}@x` | `disp…@x`, `rot…@x` and their rates |
//!
//! Table channels act at the table frame's origin (the nut centre). Values are SI; an FRF is
//! output/input (e.g. `motor.angle` / `motor.torque` in rad/(N·m)).

use crate::coords::SparseRow;
use crate::screw::ScrewError;

use super::LinearSystem;

/// A channel name that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("channel `{name}`: {problem}; expected e.g. motor.torque, motor.angle, table.force.x, table.disp.y, table.accel.z, screw.disp.y@0.3")]
pub struct ChannelError {
    /// The channel name as given.
    pub name: String,
    /// What is wrong.
    pub problem: String,
}

/// What a channel measures or applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Force \[N\] (input).
    Force,
    /// Torque [N·m] (input).
    Torque,
    /// Displacement \[m\] or rotation \[rad\], derivative order 0/1/2.
    Motion {
        /// Rotational?
        angular: bool,
        /// 0 = displacement, 1 = velocity, 2 = acceleration.
        order: u8,
    },
}

impl Quantity {
    /// The SI unit, e.g. `N`, `N·m`, `m`, `rad/s²`.
    #[must_use]
    pub fn unit(&self) -> &'static str {
        match *self {
            Quantity::Force => "N",
            Quantity::Torque => "N·m",
            Quantity::Motion { angular, order } => match (angular, order) {
                (false, 0) => "m",
                (false, 1) => "m/s",
                (false, _) => "m/s²",
                (true, 0) => "rad",
                (true, 1) => "rad/s",
                (true, _) => "rad/s²",
            },
        }
    }
}

/// The unit of an FRF `output / input`, e.g. `rad/(N·m)`, `m/N`, `(m/s²)/N`: what an axis label
/// of its magnitude names (`|H| [dB re 1 rad/(N·m)]`).
#[must_use]
pub fn frf_unit(input: &Channel, output: &Channel) -> String {
    let wrap = |u: &str| {
        if u.contains('/') || u.contains('·') {
            format!("({u})")
        } else {
            u.to_string()
        }
    };
    format!(
        "{}/{}",
        wrap(output.quantity.unit()),
        wrap(input.quantity.unit())
    )
}

/// A parsed channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The name as given.
    pub name: String,
    /// `motor`, `table` or `screw`.
    pub body: String,
    /// Quantity.
    pub quantity: Quantity,
    /// Axis 0/1/2 = x/y/z.
    pub axis: usize,
    /// Axial position on the screw \[m\] (screw channels).
    pub at: Option<f64>,
}

impl Channel {
    /// Parse a channel name.
    pub fn parse(name: &str) -> Result<Self, ChannelError> {
        let bad = |problem: &str| ChannelError {
            name: name.to_string(),
            problem: problem.to_string(),
        };
        let (main, at) = match name.split_once('@') {
            Some((m, x)) => {
                let v: f64 = x
                    .trim()
                    .parse()
                    .map_err(|_| bad("the position after @ is not a number (metres)"))?;
                if !v.is_finite() {
                    return Err(bad("the position after @ is not finite"));
                }
                (m, Some(v))
            }
            None => (name, None),
        };
        let parts: Vec<&str> = main.trim().split('.').collect();
        let body = parts[0];
        let q = parts.get(1).copied().unwrap_or("");
        let axis_s = parts.get(2).copied();
        if parts.len() > 3 {
            return Err(bad("too many '.'-separated parts"));
        }
        let quantity = match q {
            "torque" => Quantity::Torque,
            "force" => Quantity::Force,
            "angle" | "rot" => Quantity::Motion {
                angular: true,
                order: 0,
            },
            "angvel" => Quantity::Motion {
                angular: true,
                order: 1,
            },
            "angaccel" => Quantity::Motion {
                angular: true,
                order: 2,
            },
            "disp" => Quantity::Motion {
                angular: false,
                order: 0,
            },
            "vel" => Quantity::Motion {
                angular: false,
                order: 1,
            },
            "accel" => Quantity::Motion {
                angular: false,
                order: 2,
            },
            "" => return Err(bad("missing quantity after the body")),
            _ => return Err(bad(&format!("unknown quantity `{q}`"))),
        };
        let axis = match (body, axis_s) {
            ("motor", None) => 0,
            ("motor", Some(_)) => return Err(bad("motor channels have no axis")),
            (_, Some("x")) => 0,
            (_, Some("y")) => 1,
            (_, Some("z")) => 2,
            (_, Some(a)) => return Err(bad(&format!("unknown axis `{a}` (x, y or z)"))),
            (_, None) => return Err(bad("missing axis (x, y or z)")),
        };
        match body {
            "motor" => {
                if !matches!(
                    quantity,
                    Quantity::Torque | Quantity::Motion { angular: true, .. }
                ) {
                    return Err(bad("the motor has torque, angle, angvel, angaccel"));
                }
            }
            "table" => {}
            "screw" => {
                if at.is_none() {
                    return Err(bad("screw channels need a position, e.g. screw.disp.y@0.3"));
                }
            }
            _ => return Err(bad(&format!("unknown body `{body}` (motor, table, screw)"))),
        }
        if body != "screw" && at.is_some() {
            return Err(bad("only screw channels take a position"));
        }
        Ok(Channel {
            name: name.to_string(),
            body: body.to_string(),
            quantity,
            axis,
            at,
        })
    }

    /// The SI unit of the channel's values (see [`Quantity::unit`]).
    #[must_use]
    pub fn unit(&self) -> &'static str {
        self.quantity.unit()
    }

    /// Is this an input (force/torque) channel?
    #[must_use]
    pub fn is_input(&self) -> bool {
        matches!(self.quantity, Quantity::Force | Quantity::Torque)
    }

    /// Time-derivative order of an output (0 for inputs).
    #[must_use]
    pub fn order(&self) -> u8 {
        match self.quantity {
            Quantity::Motion { order, .. } => order,
            _ => 0,
        }
    }

    fn angular(&self) -> bool {
        matches!(
            self.quantity,
            Quantity::Torque | Quantity::Motion { angular: true, .. }
        )
    }

    /// The physical coordinate row this channel reads (output) or loads (input: the generalised
    /// force of a unit load is the transpose of the same row).
    pub fn row(&self, sys: &LinearSystem) -> Result<SparseRow, ScrewError> {
        let c = &sys.coords;
        Ok(match self.body.as_str() {
            "motor" => vec![(c.motor(), 1.0)],
            "table" => vec![(c.table(self.axis + if self.angular() { 3 } else { 0 }), 1.0)],
            _ => {
                let x = self.at.unwrap_or(0.0);
                let p = sys.mesh.interpolation(x)?;
                let r = self.axis + if self.angular() { 3 } else { 0 };
                (0..12)
                    .filter(|&j| p.n[(r, j)] != 0.0)
                    .map(|j| (c.screw_start() + p.dofs[j], p.n[(r, j)]))
                    .collect()
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_names_of_design_md() {
        for n in [
            "motor.torque",
            "table.force.x",
            "motor.angle",
            "table.disp.x",
            "table.accel.y",
            "screw.disp.z@0.3",
        ] {
            Channel::parse(n).unwrap();
        }
        let c = Channel::parse("table.accel.y").unwrap();
        assert_eq!((c.axis, c.order(), c.is_input()), (1, 2, false));
        let p = |n: &str| Channel::parse(n).unwrap();
        assert_eq!(frf_unit(&p("motor.torque"), &p("motor.angle")), "rad/(N·m)");
        assert_eq!(frf_unit(&p("table.force.x"), &p("table.disp.x")), "m/N");
        assert_eq!(
            frf_unit(&p("table.force.y"), &p("table.accel.y")),
            "(m/s²)/N"
        );
        for bad in [
            "motor",
            "table.disp",
            "table.disp.w",
            "nut.force.x",
            "screw.disp.y",
            "motor.force.x",
            "table.disp.x@0.2",
            "screw.disp.y@abc",
        ] {
            let e = Channel::parse(bad).unwrap_err();
            assert!(e.to_string().contains(bad), "{e}");
        }
    }
}
