//! Stacked axes: a drive mounted on the table of another ([`Mount`]); see [`crate::sim`]
//! § Stacked axes.

use super::drive::{FeedDrive, SimError};
use super::embed::BaseMotion;
use super::wrench::Wrench;
use crate::model::MassProperties;
use crate::urdf::UrdfDrive;
use nalgebra::{Isometry3, Vector3};

impl FeedDrive {
    /// Everything of this drive that a carrier's table carries, as one rigid body in this
    /// drive's frame (screw axis = x, origin at the thrust bearing) with the table where it is
    /// now: the moving parts' rigid mass ([`FeedDrive::rigid_mass`]: screw, table, payload)
    /// plus every other body of `urdf` (the frame's links, the motor rotor with its full
    /// inertia), read from the URDF inertials. `urdf` must be the file this drive's model came
    /// from, its root link frame being the drive frame.
    pub fn mounted_mass(&self, urdf: &UrdfDrive) -> Result<MassProperties, SimError> {
        let m = self.linear().model();
        let moving = [m.screw_link.as_str(), m.table.link.as_str()];
        let mut total = self.rigid_mass();
        for b in &urdf.tree.bodies {
            if b.links.iter().any(|l| moving.contains(&l.as_str())) {
                continue;
            }
            if !(b.mass.mass.is_finite() && b.mass.mass >= 0.0) {
                return Err(SimError::BadLoad {
                    what: "URDF body mass",
                    value: format!("{}: {:?}", b.root, b.mass),
                });
            }
            let p = b.mass.transformed(
                &b.world.rotation.to_rotation_matrix().into_inner(),
                &b.world.translation.vector,
            );
            total = total.combine(&p);
        }
        Ok(total)
    }

    /// The load this drive puts on the body that carries it, in world coordinates about the
    /// frame origin, without the inertial load of `rigid` under the base acceleration and
    /// without its weight along this drive's axis (the carrier's model holds `rigid` and its
    /// weight): [`FeedDrive::base_reaction`] `+ (m a, m c × a)` (`m`, `c`: mass and centre of
    /// mass of `rigid` in this drive's frame, `a`: the base acceleration minus gravity along
    /// the axis, `a_base − g_x x̂`). Pass the part of this drive
    /// that the carrier's model holds as payload, typically [`FeedDrive::rigid_mass`] taken
    /// when the payload was built; feed the result to the carrier with
    /// [`FeedDrive::set_table_load`]. (Only the moving parts appear in the base reaction, so
    /// the parts fixed to this drive's frame need no correction.)
    #[must_use]
    pub fn base_reaction_beyond(&self, rigid: &MassProperties) -> Wrench {
        let w = self.base_reaction();
        let frame = self.frame();
        let a = frame.rotation * self.effective_base_acceleration();
        let c = frame.rotation * rigid.com;
        Wrench {
            force: w.force + a * rigid.mass,
            torque: w.torque + c.cross(&(a * rigid.mass)),
            point: w.point,
        }
    }
}

/// A drive (the carried one) mounted on the table of another (the carrier), both attached to
/// the same Rapier world; see the [`crate::sim`] docs (stacked axes) for the coupling.
#[derive(Debug, Clone)]
pub struct Mount {
    /// Pose of the carried drive's base body in the carrier's table body frame.
    offset: Isometry3<f64>,
    /// The carried drive's rigid mass held by the carrier's model (drive frame).
    rigid: MassProperties,
    /// Time constant of each of the two filter stages \[s\].
    tau: f64,
    /// Filter stages: force and torque (world), first and second stage.
    stage: [[Vector3<f64>; 2]; 2],
}

/// Default corner of the low-pass on the fed-back remainder \[Hz\].
pub const MOUNT_FILTER_HZ: f64 = 20.0;

impl Mount {
    /// The mount as the bodies stand now: `base_pose` is the world pose of the carried drive's
    /// base body (where its URDF was inserted), `rigid` the part of the carried drive that the
    /// carrier's model holds as payload (its [`FeedDrive::rigid_mass`] when the payload was
    /// built).
    /// The remainder is low-pass filtered at `filter_hz` (critically damped second order;
    /// [`MOUNT_FILTER_HZ`] unless there is a reason) before it reaches the carrier.
    pub fn new(
        carrier: &FeedDrive,
        base_pose: &Isometry3<f64>,
        rigid: MassProperties,
        filter_hz: f64,
    ) -> Result<Self, SimError> {
        let table = carrier
            .table_pose()
            .ok_or(SimError::NotAttached("Mount::new (carrier)"))?;
        if !(filter_hz.is_finite() && filter_hz > 0.0) {
            return Err(SimError::BadLoad {
                what: "Mount filter corner (expected a finite frequency > 0 Hz)",
                value: format!("{filter_hz}"),
            });
        }
        Ok(Mount {
            offset: table.inverse() * base_pose,
            rigid,
            tau: 1.0 / (std::f64::consts::TAU * filter_hz),
            stage: [[Vector3::zeros(); 2]; 2],
        })
    }

    /// Move the carried drive's frame with the carrier's table (call after the carrier's step,
    /// before the carried drive's): pose from the table's pose, acceleration the table's
    /// translation acceleration at its nut centre (the table's small vibration rotations are
    /// neglected in the acceleration, as in [`FeedDrive::set_base_acceleration`]).
    pub fn move_base(&self, carrier: &FeedDrive, carried: &mut FeedDrive) -> Result<(), SimError> {
        let table = carrier
            .table_pose()
            .ok_or(SimError::NotAttached("Mount::move_base (carrier)"))?;
        carried.set_base_motion(&BaseMotion {
            pose: table * self.offset,
            acceleration: carrier.table_acceleration(),
        })
    }

    /// Put the carried drive's remainder load ([`FeedDrive::base_reaction_beyond`]), low-pass
    /// filtered over the step `dt` \[s\] just taken, on the carrier's table for its next step
    /// (call after the carried drive's step). Returns (unfiltered, filtered) (world).
    pub fn load_carrier(
        &mut self,
        carried: &FeedDrive,
        carrier: &mut FeedDrive,
        dt: f64,
    ) -> Result<(Wrench, Wrench), SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::BadStep { dt });
        }
        let w = carried.base_reaction_beyond(&self.rigid);
        if !w.is_finite() {
            return Err(SimError::NonFinite { t: carried.time() });
        }
        // exact for an input held over the step: y += (1 − e^(−h/τ)) (u − y), twice
        let g = 1.0 - (-dt / self.tau).exp();
        for (i, u) in [w.force, w.torque].into_iter().enumerate() {
            let [s1, s2] = &mut self.stage[i];
            *s1 += (u - *s1) * g;
            *s2 += (*s1 - *s2) * g;
        }
        let f = Wrench {
            force: self.stage[0][1],
            torque: self.stage[1][1],
            point: w.point,
        };
        carrier.set_table_load(&f)?;
        Ok((w, f))
    }

    /// The carried drive's rigid mass the carrier's model holds (drive frame).
    #[must_use]
    pub fn rigid(&self) -> &MassProperties {
        &self.rigid
    }
}

/// `mass` (in a drive frame placed at `frame` in the world) in the frame of a carrier's table
/// placed at `table` in the world: the payload to give the carrier's model
/// (`PayloadSpec { mass }`).
#[must_use]
pub fn in_table_frame(
    mass: &MassProperties,
    frame: &Isometry3<f64>,
    table: &Isometry3<f64>,
) -> MassProperties {
    let rel = table.inverse() * frame;
    mass.transformed(
        &rel.rotation.to_rotation_matrix().into_inner(),
        &rel.translation.vector,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, UnitQuaternion};

    /// A point mass off-centre, moved by a rotation of 90° about z and a shift: its centre
    /// follows the isometry, its inertia the rotation (Rᵀ I R of a diagonal tensor swaps the
    /// x and y entries).
    #[test]
    fn mass_in_the_table_frame_follows_the_pose() {
        let m = MassProperties {
            mass: 2.0,
            com: Vector3::new(0.3, 0.0, 0.1),
            inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
        };
        let frame = Isometry3::from_parts(
            nalgebra::Translation3::new(0.2, -0.2, 0.135),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        let table = Isometry3::translation(0.2, 0.0, 0.0);
        let p = in_table_frame(&m, &frame, &table);
        assert!(
            (p.com - Vector3::new(0.0, 0.1, 0.235)).norm() < 1e-12,
            "{:?}",
            p.com
        );
        let d = Vector3::new(p.inertia[(0, 0)], p.inertia[(1, 1)], p.inertia[(2, 2)]);
        assert!((d - Vector3::new(2.0, 1.0, 3.0)).norm() < 1e-12, "{d:?}");
    }
}
