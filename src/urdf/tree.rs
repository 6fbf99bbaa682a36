//! The kinematic tree of the URDF: links grouped into rigid bodies (links joined by fixed joints
//! are merged), poses at zero joint values, merged mass properties.

use super::error::{Location, UrdfError};
use crate::model::MassProperties;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// URDF pose → isometry (rpy is fixed-axis roll-pitch-yaw, R = Rz(y)·Ry(p)·Rx(r)).
pub(crate) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz.0[0], p.xyz.0[1], p.xyz.0[2]),
        UnitQuaternion::from_euler_angles(p.rpy.0[0], p.rpy.0[1], p.rpy.0[2]),
    )
}

/// Mass properties of one link in its own frame.
pub(crate) fn link_mass(link: &urdf_rs::Link) -> MassProperties {
    let i = &link.inertial;
    let iso = pose(&i.origin);
    let r = iso.rotation.to_rotation_matrix().into_inner();
    let t = &i.inertia;
    let ic = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    MassProperties {
        mass: i.mass.value,
        com: iso.translation.vector,
        inertia: r * ic * r.transpose(),
    }
}

/// One rigid body: a root link and the links fixed to it.
#[derive(Debug, Clone)]
pub struct Body {
    /// The root link (the body frame is this link's frame).
    pub root: String,
    /// Every link of the body, root first.
    pub links: Vec<String>,
    /// Merged mass properties in the body frame.
    pub mass: MassProperties,
    /// Pose of the body frame in the world at zero joint values.
    pub world: Isometry3<f64>,
    /// The non-fixed joint whose child is this body's root (None for the tree root).
    pub joint: Option<String>,
}

/// Links grouped into bodies.
#[derive(Debug, Clone)]
pub struct Tree {
    /// The bodies; the first one holds the tree root.
    pub bodies: Vec<Body>,
    /// For each link: its body index and its pose in the body frame.
    pub link_in_body: HashMap<String, (usize, Isometry3<f64>)>,
}

impl Tree {
    /// Index of the body holding `link`.
    #[must_use]
    pub fn body_of(&self, link: &str) -> Option<usize> {
        self.link_in_body.get(link).map(|(b, _)| *b)
    }

    /// Build the tree; `positions` gives the line:column of each link and joint element.
    pub(crate) fn build(
        robot: &urdf_rs::Robot,
        file_loc: &Location,
        link_loc: &dyn Fn(&str) -> Location,
        joint_loc: &dyn Fn(&str) -> Location,
    ) -> Result<Tree, UrdfError> {
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let available = || {
            let mut v: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            v.sort_unstable();
            crate::limits::list(&v)
        };
        let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for j in &robot.joints {
            for (role, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(l.as_str()) {
                    return Err(UrdfError::MissingLink {
                        at: joint_loc(&j.name),
                        link: l.clone(),
                        referenced_by: format!("joint `{}` ({role})", j.name),
                        available: available(),
                    });
                }
            }
            if parent_of.insert(j.child.link.as_str(), j).is_some() {
                return Err(UrdfError::BadJoint {
                    at: joint_loc(&j.name),
                    joint: j.name.clone(),
                    referenced_by: format!("link `{}`", j.child.link),
                    problem: "the link already has a parent joint; a URDF must be a tree".into(),
                });
            }
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_of.contains_key(l))
            .collect();
        if roots.len() != 1 {
            let at = match roots.get(1) {
                Some(second) => link_loc(second),
                None => file_loc.clone(),
            };
            return Err(UrdfError::Urdf {
                at,
                message: format!(
                    "{} links are no joint's child ([{}]); expected exactly one root link (the \
                     frame), every other link being the child of one joint",
                    roots.len(),
                    crate::limits::list(&roots)
                ),
            });
        }
        // Breadth-first from the root: world poses and bodies.
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let mut tree = Tree {
            bodies: vec![],
            link_in_body: HashMap::new(),
        };
        let mut world: HashMap<&str, Isometry3<f64>> = HashMap::new();
        let mut queue = std::collections::VecDeque::from([roots[0]]);
        world.insert(roots[0], Isometry3::identity());
        while let Some(l) = queue.pop_front() {
            let w = world[l];
            let (body, in_body) = match parent_of.get(l) {
                Some(j) if matches!(j.joint_type, urdf_rs::JointType::Fixed) => {
                    let (pb, pin) = tree.link_in_body[j.parent.link.as_str()];
                    (pb, pin * pose(&j.origin))
                }
                other => {
                    tree.bodies.push(Body {
                        root: l.to_string(),
                        links: vec![],
                        mass: MassProperties {
                            mass: 0.0,
                            com: Vector3::zeros(),
                            inertia: Matrix3::zeros(),
                        },
                        world: w,
                        joint: other.map(|j| j.name.clone()),
                    });
                    (tree.bodies.len() - 1, Isometry3::identity())
                }
            };
            let lm = link_mass(links[l]);
            let (r, t) = (
                in_body.rotation.to_rotation_matrix().into_inner(),
                in_body.translation.vector,
            );
            for k in 0..3 {
                if lm.inertia[(k, k)] < 0.0 || !lm.inertia[(k, k)].is_finite() {
                    return Err(UrdfError::BadInertial {
                        at: link_loc(l),
                        link: l.to_string(),
                        problem: format!(
                            "principal inertia {} = {} kg·m²; expected a finite value ≥ 0",
                            ["ixx", "iyy", "izz"][k],
                            lm.inertia[(k, k)]
                        ),
                    });
                }
            }
            // principal moments of a real body: each ≤ the sum of the other two
            let pm = lm.inertia.symmetric_eigenvalues();
            let sum = pm.sum();
            if let Some(k) = (0..3).find(|&k| pm[k] > sum - pm[k] + 1e-9 * sum.abs()) {
                return Err(UrdfError::BadInertial {
                    at: link_loc(l),
                    link: l.to_string(),
                    problem: format!(
                        "principal inertias [{:.4e}, {:.4e}, {:.4e}] kg·m² violate the triangle \
                         inequality ({:.4e} > {:.4e} + {:.4e}); expected each principal moment \
                         ≤ the sum of the other two (no real body has such an inertia)",
                        pm[0],
                        pm[1],
                        pm[2],
                        pm[k],
                        pm[(k + 1) % 3],
                        pm[(k + 2) % 3]
                    ),
                });
            }
            if !(lm.mass.is_finite() && lm.mass >= 0.0) {
                return Err(UrdfError::BadInertial {
                    at: link_loc(l),
                    link: l.to_string(),
                    problem: format!("mass {} kg; expected a finite value ≥ 0", lm.mass),
                });
            }
            let b = &mut tree.bodies[body];
            b.mass = b.mass.combine(&lm.transformed(&r, &t));
            b.links.push(l.to_string());
            tree.link_in_body.insert(l.to_string(), (body, in_body));
            for j in children.get(l).into_iter().flatten() {
                world.insert(j.child.link.as_str(), w * pose(&j.origin));
                queue.push_back(j.child.link.as_str());
            }
        }
        // Links the search did not reach hang on a loop of joints.
        let unreached: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !tree.link_in_body.contains_key(*l))
            .collect();
        if let Some(first) = unreached.first() {
            return Err(UrdfError::Urdf {
                at: link_loc(first),
                message: format!(
                    "links [{}] are not connected to the root link `{}`: their joints form a \
                     loop; expected a tree of joints",
                    crate::limits::list(&unreached),
                    roots[0]
                ),
            });
        }
        // Every moving body needs mass and an inertia Rapier can invert.
        for b in tree.bodies.iter().skip(1) {
            if b.mass.mass <= 0.0 {
                return Err(UrdfError::BadInertial {
                    at: link_loc(&b.root),
                    link: b.root.clone(),
                    problem: format!(
                        "the moving body made of links [{}] has a total mass of {} kg (no \
                         <inertial>, or <mass value=\"0\">); expected a mass > 0",
                        crate::limits::list(&b.links),
                        b.mass.mass
                    ),
                });
            }
            let eig = b.mass.inertia.symmetric_eigenvalues();
            let min = eig.min();
            if min.is_nan() || min <= 1e-12 * eig.max().max(f64::MIN_POSITIVE) {
                return Err(UrdfError::BadInertial {
                    at: link_loc(&b.root),
                    link: b.root.clone(),
                    problem: format!(
                        "the moving body made of links [{}] has principal inertias [{:.3e}, \
                         {:.3e}, {:.3e}] kg·m² about its centre of mass; expected all > 0 \
                         (Rapier would lock a rotation with zero inertia)",
                        crate::limits::list(&b.links),
                        eig[0],
                        eig[1],
                        eig[2]
                    ),
                });
            }
        }
        Ok(tree)
    }
}
