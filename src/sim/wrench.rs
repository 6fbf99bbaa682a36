//! [`Wrench`]: a force and a torque about a point, the currency in which a drive and the
//! caller's world exchange loads (contacts on the table, a drive's reaction on its base).

use nalgebra::Vector3;

/// A force \[N\] and a torque [N·m] about `point` \[m\], all in one frame (the caller's world
/// unless a method says otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force.
    pub force: Vector3<f64>,
    /// Torque about `point`.
    pub torque: Vector3<f64>,
    /// The point the torque is taken about.
    pub point: Vector3<f64>,
}

impl Wrench {
    /// No load, referred to `point`.
    #[must_use]
    pub fn zero_at(point: Vector3<f64>) -> Self {
        Wrench {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            point,
        }
    }

    /// The same load referred to another point: `τ_p = τ_o + (o − p) × F`.
    #[must_use]
    pub fn about(&self, p: Vector3<f64>) -> Wrench {
        Wrench {
            force: self.force,
            torque: self.torque + (self.point - p).cross(&self.force),
            point: p,
        }
    }

    /// The sum of two loads, referred to `self.point`.
    #[must_use]
    pub fn plus(&self, other: &Wrench) -> Wrench {
        let o = other.about(self.point);
        Wrench {
            force: self.force + o.force,
            torque: self.torque + o.torque,
            point: self.point,
        }
    }

    /// Every component finite?
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.force
            .iter()
            .chain(self.torque.iter())
            .chain(self.point.iter())
            .all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moving the reference point leaves the torque about any third point unchanged
    /// (rigid-body statics: a wrench is a screw, independent of where it is written down).
    #[test]
    fn transport_is_consistent() {
        let w = Wrench {
            force: Vector3::new(1.0, -2.0, 3.0),
            torque: Vector3::new(0.5, 0.1, -0.3),
            point: Vector3::new(0.2, 0.0, 0.1),
        };
        let p = Vector3::new(-1.0, 2.0, 0.5);
        let q = Vector3::new(0.3, 0.3, -0.7);
        let direct = w.about(q);
        let via = w.about(p).about(q);
        assert!((direct.torque - via.torque).norm() < 1e-14);
        // a pure force at a point: τ about o = (point − o) × F
        let f = Wrench {
            force: Vector3::new(0.0, 0.0, -10.0),
            torque: Vector3::zeros(),
            point: Vector3::new(0.0, 0.1, 0.0),
        };
        let t = f.about(Vector3::zeros()).torque;
        assert!((t - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-14);
    }
}
