//! URDF bodies and joints → Rapier (f64) rigid bodies, colliders and impulse joints.
//!
//! One Rapier body per merged URDF body ([`super::Tree`]): the root body is fixed, the others
//! dynamic with the URDF mass properties (colliders have zero density so they add no mass).
//! Unmerged ([`RapierOptions::merge_fixed`] = false), one dynamic body per moving link, held by
//! fixed impulse joints. Dynamic bodies cannot sleep, and the drive's colliders do not touch
//! each other (see [`RapierOptions`]).
//! Revolute/continuous joints become revolute impulse joints, prismatic ones prismatic joints
//! with the URDF limits. Collision geometry: boxes, cylinders and spheres as primitives; meshes
//! (OBJ or STL) as convex hulls on dynamic bodies and triangle meshes on the fixed one.

use super::error::UrdfError;
use super::UrdfDrive;
use nalgebra::{Isometry3, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

pub use super::mesh::read_mesh;

/// Handles of the drive's bodies and joints, by URDF name.
#[derive(Debug, Clone, Default)]
pub struct RapierHandles {
    /// Body handle for every link (links merged into one body share a handle).
    pub bodies: HashMap<String, RigidBodyHandle>,
    /// Impulse-joint handle for every non-fixed joint.
    pub joints: HashMap<String, ImpulseJointHandle>,
    /// Colliders created, with the link they belong to.
    pub colliders: Vec<(String, ColliderHandle)>,
}

impl RapierHandles {
    /// Body of a link.
    #[must_use]
    pub fn body(&self, link: &str) -> Option<RigidBodyHandle> {
        self.bodies.get(link).copied()
    }
}

/// nalgebra vector → Rapier (glam) vector.
#[must_use]
pub fn vec_to_rapier(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// nalgebra isometry → Rapier pose.
#[must_use]
pub fn pose_to_rapier(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.into_inner();
    Pose::from_parts(
        vec_to_rapier(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// Rapier pose → nalgebra isometry.
#[must_use]
pub fn pose_from_rapier(p: &Pose) -> Isometry3<f64> {
    let (t, r) = (p.translation, p.rotation);
    Isometry3::from_parts(
        nalgebra::Translation3::new(t.x, t.y, t.z),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// Rapier (glam) vector → nalgebra vector.
#[must_use]
pub fn vec_from_rapier(v: &Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Options of the Rapier builder ([`UrdfDrive::insert_into_rapier_with`]).
#[derive(Debug, Clone, Copy)]
pub struct RapierOptions {
    /// Merge links joined by fixed joints into one rigid body (default: true). With `false`,
    /// every link of a moving body becomes a dynamic body of its own, held to its parent by a
    /// Rapier fixed impulse joint: the same mechanism, more bodies and constraints (the default
    /// drive: 9 dynamic bodies instead of 3), for comparison and benchmarks. Links fixed to the
    /// frame stay one fixed body either way. Unmerged, every moving link needs mass and inertia.
    pub merge_fixed: bool,
    /// Let the drive's colliders touch each other (default: false). The drive's parts interact
    /// through its elements (nut interface, bearings, guideway), not through contact; their
    /// collision shapes overlap (the nut's convex hull holds the screw) and would push the
    /// screw and the table apart. When false, every collider of the drive is a member of
    /// `drive_group` only and touches every group but that one.
    pub self_contacts: bool,
    /// The collision group of the drive's colliders when `self_contacts` is false
    /// (default: `Group::GROUP_32`). Give two drives different groups if they may touch.
    pub drive_group: Group,
    /// Initial table position x_t \[m\], inside the travel (default: None, i.e. the joint value 0
    /// clamped into the joint limits: the lower end of the travel for the default drive).
    /// Every other joint starts at 0, clamped into its limits.
    pub table_position: Option<f64>,
}

impl Default for RapierOptions {
    fn default() -> Self {
        RapierOptions {
            merge_fixed: true,
            self_contacts: false,
            drive_group: Group::GROUP_32,
            table_position: None,
        }
    }
}

/// One Rapier body to create: a merged URDF body or a single link.
struct Unit {
    world: Isometry3<f64>,
    mass: Option<crate::model::MassProperties>,
}

impl UrdfDrive {
    /// Insert the drive's bodies, colliders and joints into the caller's Rapier sets, with the
    /// frame placed at `frame_pose` in the caller's world, merging links joined by fixed joints
    /// (see [`RapierOptions`]). Returns handles by link/joint name.
    pub fn insert_into_rapier(
        &self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut ImpulseJointSet,
        frame_pose: &Isometry3<f64>,
    ) -> Result<RapierHandles, UrdfError> {
        self.insert_into_rapier_with(
            bodies,
            colliders,
            joints,
            frame_pose,
            &RapierOptions::default(),
        )
    }

    /// [`insert_into_rapier`](Self::insert_into_rapier) with options. On error nothing has been
    /// inserted.
    pub fn insert_into_rapier_with(
        &self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut ImpulseJointSet,
        frame_pose: &Isometry3<f64>,
        opts: &RapierOptions,
    ) -> Result<RapierHandles, UrdfError> {
        // Units: merged bodies, or (unmerged) one per link of a moving body. For each link: its
        // unit and its pose in the unit frame.
        let worlds = self.initial_worlds(opts)?;
        let mut units: Vec<Unit> = Vec::new();
        let mut link_unit: HashMap<&str, (usize, Isometry3<f64>)> = HashMap::new();
        for (i, b) in self.tree.bodies.iter().enumerate() {
            if i == 0 || opts.merge_fixed {
                units.push(Unit {
                    world: worlds[i],
                    mass: (i != 0).then_some(b.mass),
                });
                for l in &b.links {
                    link_unit.insert(l, (units.len() - 1, self.tree.link_in_body[l].1));
                }
                continue;
            }
            for l in &b.links {
                let in_body = self.tree.link_in_body[l].1;
                let link = self.link(l);
                let m = super::tree::link_mass(link);
                let eig = m.inertia.symmetric_eigenvalues();
                if m.mass <= 0.0 || eig.min() <= 0.0 {
                    return Err(UrdfError::BadInertial {
                        at: self.file_location(),
                        link: l.clone(),
                        problem: format!(
                            "mass {} kg, principal inertias [{:.3e}, {:.3e}, {:.3e}] kg·m²; \
                             expected mass > 0 and inertias > 0 for a body of its own \
                             (RapierOptions::merge_fixed = false)",
                            m.mass, eig[0], eig[1], eig[2]
                        ),
                    });
                }
                units.push(Unit {
                    world: worlds[i] * in_body,
                    mass: Some(m),
                });
                link_unit.insert(l, (units.len() - 1, Isometry3::identity()));
            }
        }
        // Joint types and shapes first: a bad one fails before anything is inserted.
        use urdf_rs::JointType::*;
        if let Some(j) = self
            .robot
            .joints
            .iter()
            .find(|j| !matches!(j.joint_type, Fixed | Revolute | Continuous | Prismatic))
        {
            return Err(UrdfError::BadJoint {
                at: self.file_location(),
                joint: j.name.clone(),
                referenced_by: "the Rapier builder".into(),
                problem: format!(
                    "type = \"{}\"; expected fixed, revolute, continuous or prismatic",
                    super::assemble::type_name(&j.joint_type)
                ),
            });
        }
        let mut shapes = Vec::new();
        for link in &self.robot.links {
            let (u, in_unit) = link_unit[link.name.as_str()];
            for c in &link.collision {
                let local = in_unit * super::tree::pose(&c.origin);
                shapes.push((
                    link.name.as_str(),
                    u,
                    local,
                    self.shape(&link.name, &c.geometry, u == 0)?,
                ));
            }
        }
        let mut h = RapierHandles::default();
        let unit_handles: Vec<RigidBodyHandle> = units
            .iter()
            .map(|u| {
                let builder = match &u.mass {
                    None => RigidBodyBuilder::fixed(),
                    Some(m) => {
                        let inertia = rapier3d_f64::math::Matrix::from_cols(
                            vec_to_rapier(&m.inertia.column(0).into_owned()),
                            vec_to_rapier(&m.inertia.column(1).into_owned()),
                            vec_to_rapier(&m.inertia.column(2).into_owned()),
                        );
                        // never asleep: Rapier's thresholds (0.4 m/s, 0.5 rad/s) are far above
                        // the drive's vibration velocities (µm at hundreds of Hz: mm/s)
                        RigidBodyBuilder::dynamic()
                            .can_sleep(false)
                            .additional_mass_properties(MassProperties::with_inertia_matrix(
                                vec_to_rapier(&m.com),
                                m.mass,
                                inertia,
                            ))
                    }
                };
                bodies.insert(
                    builder
                        .pose(pose_to_rapier(&(frame_pose * u.world)))
                        .build(),
                )
            })
            .collect();
        for (l, (u, _)) in &link_unit {
            h.bodies.insert(l.to_string(), unit_handles[*u]);
        }
        let groups = if opts.self_contacts {
            InteractionGroups::default()
        } else {
            InteractionGroups::new(
                opts.drive_group,
                Group::ALL.difference(opts.drive_group),
                InteractionTestMode::And,
            )
        };
        for (link, u, local, shape) in shapes {
            let col = ColliderBuilder::new(shape)
                .density(0.0)
                .position(pose_to_rapier(&local))
                .collision_groups(groups)
                .build();
            let ch = colliders.insert_with_parent(col, unit_handles[u], bodies);
            h.colliders.push((link.to_string(), ch));
        }
        // effective mass = additional mass properties + (zero-density) colliders
        for &bh in &unit_handles {
            if let Some(b) = bodies.get_mut(bh) {
                b.recompute_mass_properties_from_colliders(colliders);
            }
        }
        for j in &self.robot.joints {
            let (pb, p_in) = link_unit[j.parent.link.as_str()];
            let (cb, c_in) = link_unit[j.child.link.as_str()];
            if pb == cb {
                continue; // merged
            }
            let frame1 = p_in * super::tree::pose(&j.origin);
            if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                // the child link's frame is the joint frame
                let fj = FixedJointBuilder::new()
                    .local_frame1(pose_to_rapier(&frame1))
                    .local_frame2(pose_to_rapier(&c_in));
                let jh = joints.insert(unit_handles[pb], unit_handles[cb], fj, true);
                h.joints.insert(j.name.clone(), jh);
                continue;
            }
            let axis = Vector3::from(j.axis.xyz.0).normalize();
            let a1 = frame1.rotation * axis;
            let a2 = c_in.rotation * axis;
            let (mask, lim_axis) = match j.joint_type {
                urdf_rs::JointType::Prismatic => {
                    (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX)
                }
                // revolute or continuous: other types were rejected above
                _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            };
            let mut gj = GenericJointBuilder::new(mask)
                .local_axis1(vec_to_rapier(&a1))
                .local_axis2(vec_to_rapier(&a2))
                .local_anchor1(vec_to_rapier(&frame1.translation.vector))
                .local_anchor2(vec_to_rapier(&c_in.translation.vector));
            let finite = j.limit.lower.is_finite() && j.limit.upper.is_finite();
            if finite && !matches!(j.joint_type, urdf_rs::JointType::Continuous) {
                gj = gj.limits(lim_axis, [j.limit.lower, j.limit.upper]);
            }
            let jh = joints.insert(unit_handles[pb], unit_handles[cb], gj.build(), true);
            h.joints.insert(j.name.clone(), jh);
        }
        Ok(h)
    }

    /// World poses of the tree's bodies at the initial joint values (0 clamped into the
    /// limits; the table at `opts.table_position` if given).
    fn initial_worlds(&self, opts: &RapierOptions) -> Result<Vec<Isometry3<f64>>, UrdfError> {
        use urdf_rs::JointType::*;
        let mut worlds: Vec<Isometry3<f64>> = Vec::with_capacity(self.tree.bodies.len());
        for b in &self.tree.bodies {
            let Some(jn) = &b.joint else {
                worlds.push(b.world);
                continue;
            };
            let j = self
                .robot
                .joints
                .iter()
                .find(|j| &j.name == jn)
                .expect("a body's joint is a URDF joint");
            let (pb, p_in) = self.tree.link_in_body[&j.parent.link];
            let limited = matches!(j.joint_type, Revolute | Prismatic)
                && j.limit.lower.is_finite()
                && j.limit.upper.is_finite();
            let mut q = if limited {
                0.0f64.clamp(j.limit.lower, j.limit.upper.max(j.limit.lower))
            } else {
                0.0
            };
            if let (Some(x), true) = (opts.table_position, *jn == self.model.table.joint) {
                self.model
                    .check_position(x)
                    .map_err(|source| UrdfError::Model {
                        at: self.file_location(),
                        from: Box::new(["RapierOptions::table_position".to_string()]),
                        source,
                    })?;
                // travel = joint limits + offset of the table frame along the screw
                q = x - (self.model.table.travel.0 - j.limit.lower);
            }
            let axis = Vector3::from(j.axis.xyz.0).normalize();
            let motion = match j.joint_type {
                Prismatic => Isometry3::translation(axis.x * q, axis.y * q, axis.z * q),
                Revolute | Continuous => Isometry3::new(Vector3::zeros(), axis * q),
                _ => Isometry3::identity(),
            };
            let w = worlds[pb] * p_in * super::tree::pose(&j.origin) * motion;
            worlds.push(w);
        }
        Ok(worlds)
    }

    fn link(&self, name: &str) -> &urdf_rs::Link {
        self.robot
            .links
            .iter()
            .find(|l| l.name == name)
            .expect("every link of the tree is a URDF link")
    }

    pub(crate) fn file_location(&self) -> super::Location {
        super::Location {
            file: std::sync::Arc::new(self.file.clone()),
            line: 0,
            col: 0,
        }
    }
}
