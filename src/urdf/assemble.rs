//! From the checked URDF tree and the `<feed_drive>` extension to a [`DriveModel`]: the names
//! the extension uses exist, the drive's joints have the right types, parents and axes, the
//! table carries the nut and the carriages.

use super::error::{Location, UrdfError};
use super::extension::{Extension, NameRef};
use super::tree::Tree;
use crate::model::{CarriageSpec, DriveModel, GuidewaySpec, MotorSpec, NutSpec, TableSpec};
use nalgebra::{Isometry3, Vector3};

/// Where the joints of the file are.
pub(crate) struct Places<'x> {
    pub joint: &'x dyn Fn(&str) -> Location,
}

fn sorted_names<'r>(names: impl Iterator<Item = &'r str>) -> String {
    let mut v: Vec<&str> = names.collect();
    v.sort_unstable();
    crate::limits::list(&v)
}

/// Every link and joint the extension names exists (checked before the tree is built, so that a
/// missing joint is reported as such rather than as a second root link).
pub(crate) fn check_names(ext: &Extension, robot: &urdf_rs::Robot) -> Result<(), UrdfError> {
    let links = [
        &ext.base_link,
        &ext.screw_link,
        &ext.motor_link,
        &ext.table_link,
        &ext.nut_link,
    ];
    for r in links.into_iter().chain(&ext.guideway.carriages) {
        if !robot.links.iter().any(|l| l.name == r.name) {
            return Err(UrdfError::MissingLink {
                at: r.at.clone(),
                link: r.name.clone(),
                referenced_by: r.by.clone(),
                available: sorted_names(robot.links.iter().map(|l| l.name.as_str())),
            });
        }
    }
    for r in [&ext.screw_joint, &ext.motor_joint, &ext.table_joint] {
        if !robot.joints.iter().any(|j| j.name == r.name) {
            return Err(UrdfError::BadJoint {
                at: r.at.clone(),
                joint: r.name.clone(),
                referenced_by: r.by.clone(),
                problem: format!(
                    "no such joint; expected one of the file's joints: {}",
                    sorted_names(robot.joints.iter().map(|j| j.name.as_str()))
                ),
            });
        }
    }
    Ok(())
}

/// The URDF spelling of a joint type.
pub(crate) fn type_name(t: &urdf_rs::JointType) -> &'static str {
    use urdf_rs::JointType::*;
    match t {
        Revolute => "revolute",
        Continuous => "continuous",
        Prismatic => "prismatic",
        Fixed => "fixed",
        Floating => "floating",
        Planar => "planar",
        Spherical => "spherical",
    }
}

struct Drive<'x> {
    robot: &'x urdf_rs::Robot,
    tree: &'x Tree,
    places: &'x Places<'x>,
}

impl Drive<'_> {
    fn joint(&self, name: &str) -> &urdf_rs::Joint {
        self.robot
            .joints
            .iter()
            .find(|j| j.name == name)
            .expect("joint names were checked by check_names")
    }

    fn body(&self, r: &NameRef) -> usize {
        self.tree
            .body_of(&r.name)
            .expect("link names were checked by check_names; every link is in the tree")
    }

    /// The joint whose child is `link` (None for the root link).
    fn parent_joint(&self, link: &str) -> Option<&urdf_rs::Joint> {
        self.robot.joints.iter().find(|j| j.child.link == link)
    }

    /// A moving body driven by `joint` (prismatic or revolute/continuous), with its axis along
    /// the screw axis, hanging on the frame.
    fn driven(&self, link: &NameRef, joint: &NameRef, prismatic: bool) -> Result<usize, UrdfError> {
        let b = self.body(link);
        let j = self.joint(&joint.name);
        let bad = |problem: String| UrdfError::BadJoint {
            at: (self.places.joint)(&j.name),
            joint: j.name.clone(),
            referenced_by: joint.by.clone(),
            problem,
        };
        use urdf_rs::JointType::*;
        let (ok_type, expected) = if prismatic {
            (
                matches!(j.joint_type, Prismatic),
                "prismatic (the table slides along the screw axis)",
            )
        } else {
            (
                matches!(j.joint_type, Revolute | Continuous),
                "revolute or continuous (it turns about the screw axis)",
            )
        };
        if !ok_type {
            return Err(bad(format!(
                "type = \"{}\"; expected {expected}",
                type_name(&j.joint_type)
            )));
        }
        if j.child.link != link.name {
            return Err(bad(format!(
                "its <child link> is `{}`; expected `{}`, the link named by {}",
                j.child.link, link.name, link.by
            )));
        }
        if self.tree.body_of(&j.parent.link) != Some(0) {
            return Err(bad(format!(
                "its <parent link> `{}` is not fixed to the frame; expected the frame `{}` or a \
                 link fixed to it",
                j.parent.link, self.tree.bodies[0].root
            )));
        }
        let a = Vector3::from(j.axis.xyz.0);
        let world_axis = self.tree.bodies[b].world.rotation * a.normalize();
        if (world_axis - Vector3::x()).norm() > 1e-6 {
            return Err(bad(format!(
                "<axis xyz=\"{} {} {}\"> points along ({:.4}, {:.4}, {:.4}) in the frame; \
                 expected the screw axis (1, 0, 0)",
                a.x, a.y, a.z, world_axis.x, world_axis.y, world_axis.z
            )));
        }
        Ok(b)
    }

    /// Pose of `link` in the table body, which it must be fixed to.
    fn on_table(
        &self,
        link: &NameRef,
        table_b: usize,
        table: &str,
    ) -> Result<Isometry3<f64>, UrdfError> {
        if self.body(link) != table_b {
            let pj = self.parent_joint(&link.name);
            return Err(UrdfError::BadJoint {
                at: pj.map_or_else(|| link.at.clone(), |j| (self.places.joint)(&j.name)),
                joint: pj.map_or_else(String::new, |j| j.name.clone()),
                referenced_by: format!("{} = \"{}\"", link.by, link.name),
                problem: format!(
                    "it joins `{}` to `{}` ({}); expected link `{}` to hang on the table \
                     link `{table}` through fixed joints",
                    pj.map_or("-", |j| j.parent.link.as_str()),
                    link.name,
                    pj.map_or("no joint", |j| type_name(&j.joint_type)),
                    link.name,
                ),
            });
        }
        Ok(self.tree.link_in_body[&link.name].1)
    }
}

/// Check the drive's structure and build the (not yet validated) model.
pub(crate) fn model(
    ext: Extension,
    robot: &urdf_rs::Robot,
    tree: &Tree,
    places: &Places,
) -> Result<DriveModel, UrdfError> {
    let d = Drive {
        robot,
        tree,
        places,
    };
    if d.body(&ext.base_link) != 0 {
        return Err(UrdfError::BadValue {
            at: ext.base_link.at.clone(),
            element: "feed_drive".into(),
            attribute: "base_link".into(),
            value: ext.base_link.name.clone(),
            expected: format!(
                "the root link of the URDF tree (`{}`), which is the frame",
                tree.bodies[0].root
            ),
        });
    }
    let motor_b = d.driven(&ext.motor_link, &ext.motor_joint, false)?;
    let screw_b = d.driven(&ext.screw_link, &ext.screw_joint, false)?;
    let table_b = d.driven(&ext.table_link, &ext.table_joint, true)?;
    let tj = d.joint(&ext.table_joint.name);
    // The table frame (the nut centre) in the screw frame: on the axis, x = table position.
    let tp = tree.bodies[screw_b].world.inverse() * tree.bodies[table_b].world.translation.vector;
    if tp.y.abs() > 1e-9 || tp.z.abs() > 1e-9 {
        return Err(UrdfError::BadJoint {
            at: (places.joint)(&tj.name),
            joint: tj.name.clone(),
            referenced_by: ext.table_joint.by.clone(),
            problem: format!(
                "it puts the table frame (the nut centre) at y = {}, z = {} m from the screw \
                 axis; expected y = z = 0 (check its <origin> and those of the screw)",
                tp.y, tp.z
            ),
        });
    }
    // Motor inertia about its axis (the body's x axis through its origin).
    let mm = tree.bodies[motor_b].mass;
    let d_axis = Vector3::new(0.0, mm.com.y, mm.com.z);
    let motor_inertia = mm.inertia[(0, 0)] + mm.mass * d_axis.norm_squared();
    // Table travel: joint limits, shifted by the table origin's position along the screw.
    let travel = (tj.limit.lower + tp.x, tj.limit.upper + tp.x);
    if !(travel.0.is_finite() && travel.1.is_finite() && travel.0 < travel.1) {
        return Err(UrdfError::BadJoint {
            at: (places.joint)(&tj.name),
            joint: tj.name.clone(),
            referenced_by: ext.table_joint.by.clone(),
            problem: format!(
                "<limit lower=\"{}\" upper=\"{}\">: expected finite limits with lower < upper \
                 (they are the table travel)",
                tj.limit.lower, tj.limit.upper
            ),
        });
    }
    let table = ext.table_link.name.as_str();
    let nut_pose = d.on_table(&ext.nut_link, table_b, table)?;
    if nut_pose.translation.vector.norm() > 1e-9 {
        let pj = d.parent_joint(&ext.nut_link.name);
        let p = nut_pose.translation.vector;
        return Err(UrdfError::BadJoint {
            at: pj.map_or_else(|| ext.nut_link.at.clone(), |j| (places.joint)(&j.name)),
            joint: pj.map_or_else(String::new, |j| j.name.clone()),
            referenced_by: format!("{} = \"{}\"", ext.nut_link.by, ext.nut_link.name),
            problem: format!(
                "it puts the nut frame at ({}, {}, {}) m in the table frame; expected (0, 0, 0): \
                 the table frame's origin is the nut centre",
                p.x, p.y, p.z
            ),
        });
    }
    let mut carriages = Vec::new();
    for c in &ext.guideway.carriages {
        let p = d.on_table(c, table_b, table)?;
        carriages.push(CarriageSpec {
            link: c.name.clone(),
            position: p.translation.vector,
        });
    }
    // every moving body is the motor rotor, the screw or the table: any other would be
    // silently left out of the model
    if let Some(b) = (1..tree.bodies.len()).find(|b| ![motor_b, screw_b, table_b].contains(b)) {
        let body = &tree.bodies[b];
        let j = body.joint.as_deref().unwrap_or("");
        let jt = robot
            .joints
            .iter()
            .find(|x| x.name == j)
            .map_or("?", |x| type_name(&x.joint_type));
        return Err(UrdfError::BadJoint {
            at: (places.joint)(j),
            joint: j.to_string(),
            referenced_by: format!("link `{}`", body.root),
            problem: format!(
                "it is a {jt} joint, so links [{}] ({} kg) form a moving body the drive does not \
                 model (only the motor rotor `{}`, the screw `{}` and the table `{}` move); \
                 expected a fixed joint (the links are then merged into their parent's body) \
                 or the links removed",
                crate::limits::list(&body.links),
                crate::limits::num(body.mass.mass),
                ext.motor_link.name,
                ext.screw_link.name,
                ext.table_link.name
            ),
        });
    }
    Ok(DriveModel {
        name: robot.name.clone(),
        base_link: ext.base_link.name,
        screw_link: ext.screw_link.name,
        screw_joint: ext.screw_joint.name,
        screw: ext.screw,
        motor: MotorSpec {
            link: ext.motor_link.name,
            joint: ext.motor_joint.name,
            inertia: motor_inertia,
            damping: ext.motor_damping,
        },
        table: TableSpec {
            link: ext.table_link.name,
            joint: ext.table_joint.name,
            mass: tree.bodies[table_b].mass,
            travel,
        },
        thrust_bearing: ext.thrust_bearing,
        radial_bearing: ext.radial_bearing,
        coupling: ext.coupling,
        nut: NutSpec {
            link: ext.nut_link.name,
            ball_stiffness: ext.nut.ball_stiffness,
            ball_damping: ext.nut.ball_damping,
            contact_angle: ext.nut.contact_angle,
            helix_angle: ext.nut.helix_angle,
            ball_circle_radius: ext.nut.ball_circle_radius,
            ball_radius: ext.nut.ball_radius,
            length: ext.nut.length,
            ball_sets: ext.nut.ball_sets,
            lateral_strength: ext.nut.lateral_strength,
        },
        guideway: GuidewaySpec {
            lateral_stiffness: ext.guideway.lateral_stiffness,
            vertical_stiffness: ext.guideway.vertical_stiffness,
            lateral_damping: ext.guideway.lateral_damping,
            vertical_damping: ext.guideway.vertical_damping,
            axial_damping: ext.guideway.axial_damping,
            carriages,
        },
        preload: ext.preload,
        thrust_torque: ext.thrust_torque,
        payload: ext.payload,
        friction: ext.friction,
        backlash: ext.backlash,
        servo: ext.servo,
        effects: ext.effects,
    })
}
