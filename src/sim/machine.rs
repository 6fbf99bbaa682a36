//! [`MachineSim`]: a whole machine from one machine URDF ([`crate::urdf::Machine`]) in one
//! Rapier f64 world — its drives with their servos, its other links and joints as Rapier
//! bodies and joints.
//!
//! * The machine's fixed part (the root link and what is fixed to it) is one fixed body.
//! * Each drive's generated bodies (frame, motor rotor, screw, table) are inserted at the joint;
//!   the drive's table body *is* the joint's child link (and the links fixed to it).
//! * A drive whose frame is fixed is coupled dynamically ([`FeedDrive::attach_to_rapier_dynamic`]):
//!   Rapier integrates its table and motor rotor together with whatever hangs on the table, so
//!   a body on a joint of the table (a spindle) loads it in the same solve.
//! * A drive whose frame is another drive's table (a stacked axis) is coupled kinematically and
//!   mounted on its carrier ([`Mount`]): its frame follows the carrier's table, its rigid mass
//!   (screw, table with what is fixed to it, motor rotor) is the carrier model's payload, and
//!   the remainder of its reaction goes back low-pass filtered ([`crate::sim`] § Stacked axes
//!   gives the measured reason for the filter: fed back unfiltered one step late, the carried
//!   table's lightly damped lateral mode destabilises the loop). Bodies hanging on its table
//!   by joints load it through [`FeedDrive::read_joint_loads`].
//! * Every other link becomes a dynamic Rapier body with the mass properties of its URDF
//!   inertials (links joined by fixed joints merged), held to its parent by a Rapier joint of
//!   the URDF joint's type (revolute, continuous, prismatic). Collision geometry of the machine
//!   is not inserted (the machine's parts interact through joints and drives; add colliders to
//!   [`MachineSim::world`] for contacts).
//!
//! A drive on a link that moves by a joint which is no drive (a drive on a rotary table) is not
//! supported: its frame would be a dynamic body, which neither coupling takes.

use super::{
    in_table_frame, FeedDrive, MotionPoint, Mount, RapierWorld, Servo, ServoError, SimError,
    SimOptions, Wrench, MOUNT_FILTER_HZ,
};
use crate::model::{DriveModel, Effect, PayloadSpec};
use crate::urdf::machine::{parts, JointDrive, Machine};
use crate::urdf::rapier::{pose_to_rapier, vec_to_rapier};
use crate::urdf::urdf_pose as pose;
use crate::urdf::{RapierHandles, UrdfError};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

/// Why a machine cannot be built or stepped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MachineError {
    /// The machine file or a generated drive.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// A drive.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A servo.
    #[error(transparent)]
    Servo(#[from] ServoError),
    /// Something the machine builder does not support, or a bad option.
    #[error("machine: {0}")]
    Unsupported(String),
}

/// Options of [`MachineSim::new`].
#[derive(Debug, Clone)]
pub struct MachineOptions {
    /// Step of the drives and of the Rapier world \[s\] (default: 25 µs, a fifth of the default
    /// servo's 125 µs sample time).
    pub dt: f64,
    /// Rapier solver iterations (default: 4).
    pub substeps: usize,
    /// Options of every drive; its `gravity` is the world's too (default: 9.81 m/s² along −z).
    pub sim: SimOptions,
    /// Joint values at the start, by joint name \[m or rad\] (default: none, i.e. 0 clamped into
    /// the joint's limits).
    pub initial: Vec<(String, f64)>,
    /// Retune each servo's velocity gain for its axis' moving mass to this velocity-loop
    /// crossover \[Hz\] ([`Servo::retuned_for`]; default: 59 Hz, the default drive's tuning);
    /// `None` keeps the file's gains.
    pub velocity_crossover_hz: Option<f64>,
    /// Corner of the low-pass on a stacked axis' fed-back remainder \[Hz\] (default:
    /// [`MOUNT_FILTER_HZ`]).
    pub mount_filter_hz: f64,
}

impl Default for MachineOptions {
    fn default() -> Self {
        MachineOptions {
            dt: 2.5e-5,
            substeps: 4,
            sim: SimOptions::default(),
            initial: Vec::new(),
            velocity_crossover_hz: Some(59.0),
            mount_filter_hz: MOUNT_FILTER_HZ,
        }
    }
}

/// One driven axis of the machine.
#[derive(Debug)]
pub struct MachineAxis {
    /// The joint it drives, and its drive declaration.
    pub joint: JointDrive,
    /// The drive (its model carries the axes it carries as payload).
    pub drive: FeedDrive,
    /// Its servo (set-points in table positions; [`MachineSim::step`] takes joint values).
    pub servo: Servo,
    /// The drive's model as simulated (with the payload of the axes it carries).
    pub model: DriveModel,
    /// The drive's Rapier bodies.
    pub handles: RapierHandles,
    /// The axis that carries this one (index into [`MachineSim::axes`]).
    pub carrier: Option<usize>,
    mount: Option<Mount>,
    /// The load of the bodies hanging on its table by joints, from the last step (world).
    pub joint_load: Wrench,
    /// A stacked axis' load on its carrier's table from the last step (world, about its frame
    /// origin): the remainder beyond its rigid mass (unfiltered) and what the carrier got
    /// (low-pass filtered); zero for an axis on a fixed frame.
    pub mount_load: (Wrench, Wrench),
}

impl MachineAxis {
    /// The joint value now (from the table position).
    #[must_use]
    pub fn joint_value(&self) -> f64 {
        self.joint.joint_value(self.drive.table_position())
    }

    /// The motor-side joint value now (motor angle × p from the start): what a semi-closed
    /// loop measures.
    pub fn motor_joint_value(&self, q0: f64) -> Result<f64, SimError> {
        Ok(q0 + self.model.screw.lead_per_rad() * self.drive.output("motor.angle")?)
    }
}

/// A machine from one machine URDF in one Rapier f64 world (module doc).
///
/// The three-axis machine holding still for 0.2 s: its vertical Z axis holds its slide and the
/// spindle hanging on it (`m·g·lead/(2π)`, 18.5 kg on a 20 mm lead):
///
/// ```
/// use feeddrive::sim::{MachineOptions, MachineSim, MotionPoint};
/// use feeddrive::urdf::{load_machine, UrdfOptions};
///
/// let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf");
/// let machine = load_machine(&file, &UrdfOptions::default())?;
/// let mut sim = MachineSim::new(&machine, &MachineOptions::default())?;
/// let hold: Vec<MotionPoint> = sim.start.iter().map(|&q| MotionPoint::at_rest(q)).collect();
/// for _ in 0..8000 {
///     sim.step(&hold)?;
/// }
/// let z = sim.axis("z_axis").unwrap();
/// let want = 18.5 * 9.81 * 0.02 / std::f64::consts::TAU;
/// assert!((z.servo.torque() - want).abs() < 5e-3 * want);
/// assert!((z.joint_value() - 0.0).abs() < 1e-5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct MachineSim {
    /// The Rapier world (sets, pipeline, parameters, gravity).
    pub world: RapierWorld,
    /// The driven axes, every carrier before the axes it carries.
    pub axes: Vec<MachineAxis>,
    /// Joint values at the start, per axis.
    pub start: Vec<f64>,
    /// Rapier body and the link's pose in that body, by link name.
    links: HashMap<String, (RigidBodyHandle, Isometry3<f64>)>,
    dt: f64,
}

/// The motion of joint `j` at value `q` (child frame in the joint frame).
fn joint_motion(j: &urdf_rs::Joint, q: f64) -> Isometry3<f64> {
    let axis = Vector3::from(j.axis.xyz.0)
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::x);
    match j.joint_type {
        urdf_rs::JointType::Prismatic => Isometry3::from(Translation3::from(axis * q)),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(axis * q),
        ),
        _ => Isometry3::identity(),
    }
}

impl MachineSim {
    /// Build the machine's world (module doc).
    pub fn new(machine: &Machine, opts: &MachineOptions) -> Result<Self, MachineError> {
        Self::build(machine, opts, true)
    }

    /// The same bodies and joints in a Rapier world of their own with no drive attached: each
    /// drive's generated bodies (frame, motor rotor, screw, table) on their URDF joints, rigid,
    /// integrated by Rapier alone, and the machine's other bodies and joints as in
    /// [`MachineSim::new`]. The reference of the machine benchmark (`benches/machine.rs`).
    pub fn bare_world(
        machine: &Machine,
        opts: &MachineOptions,
    ) -> Result<RapierWorld, MachineError> {
        Ok(Self::build(machine, opts, false)?.world)
    }

    fn build(machine: &Machine, opts: &MachineOptions, attach: bool) -> Result<Self, MachineError> {
        if !(opts.dt.is_finite() && opts.dt > 0.0) {
            return Err(SimError::BadStep { dt: opts.dt }.into());
        }
        let robot = &machine.robot;
        let tree = &machine.tree;
        // joint values and link poses at the start
        let q0 = |j: &urdf_rs::Joint| {
            let q = opts
                .initial
                .iter()
                .find(|(n, _)| *n == j.name)
                .map_or(0.0, |(_, q)| *q);
            match j.joint_type {
                urdf_rs::JointType::Prismatic | urdf_rs::JointType::Revolute => {
                    q.clamp(j.limit.lower, j.limit.upper.max(j.limit.lower))
                }
                _ => q,
            }
        };
        for (n, q) in &opts.initial {
            if !q.is_finite() || !robot.joints.iter().any(|j| j.name == *n) {
                return Err(MachineError::Unsupported(format!(
                    "initial joint value `{n}` = {q}: expected a finite value of a joint of {}",
                    machine.file.display()
                )));
            }
        }
        let mut world_of: HashMap<&str, Isometry3<f64>> = HashMap::new();
        let root = tree.bodies[0].root.as_str();
        world_of.insert(root, Isometry3::identity());
        let mut queue = std::collections::VecDeque::from([root]);
        while let Some(l) = queue.pop_front() {
            let w = world_of[l];
            for j in robot.joints.iter().filter(|j| j.parent.link == l) {
                world_of.insert(&j.child.link, w * pose(&j.origin) * joint_motion(j, q0(j)));
                queue.push_back(&j.child.link);
            }
        }
        let body_root = |link: &str| tree.body_of(link).map(|b| tree.bodies[b].root.as_str());
        // carriers, and the axes in an order with every carrier first
        let n = machine.drives.len();
        let mut carrier_of = vec![None; n];
        for (i, d) in machine.drives.iter().enumerate() {
            let pb = tree.body_of(&d.parent_link).unwrap_or(0);
            if pb == 0 {
                continue;
            }
            let pr = body_root(&d.parent_link);
            match machine
                .drives
                .iter()
                .position(|c| Some(c.child_link.as_str()) == pr)
            {
                Some(c) => carrier_of[i] = Some(c),
                None => {
                    return Err(MachineError::Unsupported(format!(
                        "the drive on joint `{}` has its frame on link `{}`, which moves by a \
                         joint that is no drive; expected a frame fixed to the machine's root \
                         or to another drive's table",
                        d.joint, d.parent_link
                    )))
                }
            }
        }
        let mut order: Vec<usize> = Vec::with_capacity(n);
        while order.len() < n {
            let before = order.len();
            for (i, c) in carrier_of.iter().enumerate() {
                if !order.contains(&i) && c.is_none_or(|c| order.contains(&c)) {
                    order.push(i);
                }
            }
            if order.len() == before {
                return Err(MachineError::Unsupported(
                    "the drives carry each other in a loop".into(),
                ));
            }
        }
        let frame_world = |d: &JointDrive| d.frame_pose(&world_of[d.parent_link.as_str()]);
        let table_world = |d: &JointDrive| {
            world_of[d.child_link.as_str()]
                * Isometry3::from_parts(Translation3::identity(), d.table_in_child)
        };
        // drives, the carried ones first: their mass is their carrier's payload
        let mut built: Vec<Option<(FeedDrive, DriveModel, crate::model::MassProperties)>> =
            (0..n).map(|_| None).collect();
        for &i in order.iter().rev() {
            let d = &machine.drives[i];
            let mut model = d.drive.model.clone();
            for c in (0..n).filter(|&c| carrier_of[c] == Some(i)) {
                let (cd, _, _) = built[c].as_ref().expect("carried axes are built first");
                let carried = &machine.drives[c];
                let m = in_table_frame(
                    &cd.mounted_mass(&carried.drive)?,
                    &frame_world(carried),
                    &table_world(d),
                );
                let total = match (&model.payload, model.has(Effect::PayloadMass)) {
                    (Some(p), true) => p.mass.combine(&m),
                    _ => m,
                };
                model.payload = Some(PayloadSpec { mass: total });
                model.effects.enable(Effect::PayloadMass);
            }
            let x0 = d.table_position(
                robot
                    .joints
                    .iter()
                    .find(|j| j.name == d.joint)
                    .map_or(0.0, q0),
            );
            let drive = FeedDrive::new(&model, x0, &opts.sim)?;
            let rigid = drive.rigid_mass();
            built[i] = Some((drive, model, rigid));
        }
        // the world: the machine's fixed part, the drives, the other bodies
        let mut world = RapierWorld::new(opts.dt, opts.substeps);
        let g = opts.sim.gravity;
        world.gravity = vec_to_rapier(&g);
        let fixed = world.bodies.insert(
            RigidBodyBuilder::fixed()
                .pose(pose_to_rapier(&tree.bodies[0].world))
                .build(),
        );
        let mut links: HashMap<String, (RigidBodyHandle, Isometry3<f64>)> = HashMap::new();
        for l in &tree.bodies[0].links {
            links.insert(l.clone(), (fixed, tree.link_in_body[l].1));
        }
        let mut axes: Vec<MachineAxis> = Vec::with_capacity(n);
        let mut index_of = vec![0usize; n];
        for &i in &order {
            let d = &machine.drives[i];
            let (mut drive, model, rigid) = built[i].take().expect("built above");
            let x0 = drive.table_position();
            let handles = world.insert_drive(&d.drive, &frame_world(d), x0)?;
            let mut mount = None;
            let carrier = carrier_of[i].map(|c| index_of[c]);
            match carrier {
                _ if !attach => {}
                None => drive.attach_to_rapier_dynamic(
                    &handles,
                    &mut world.bodies,
                    &mut world.impulse_joints,
                )?,
                Some(c) => {
                    drive.attach_to_rapier(
                        &handles,
                        &mut world.bodies,
                        &mut world.impulse_joints,
                    )?;
                    let m =
                        Mount::new(&axes[c].drive, &frame_world(d), rigid, opts.mount_filter_hz)?;
                    m.move_base(&axes[c].drive, &mut drive)?;
                    mount = Some(m);
                }
            }
            let table = handles
                .body(parts::TABLE)
                .ok_or_else(|| SimError::MissingBody(parts::TABLE.into()))?;
            let child_body = tree.body_of(&d.child_link).unwrap_or(0);
            for l in &tree.bodies[child_body].links {
                let in_table =
                    Isometry3::from_parts(Translation3::identity(), d.table_in_child.inverse())
                        * tree.link_in_body[l].1;
                links.insert(l.clone(), (table, in_table));
            }
            let servo = match opts.velocity_crossover_hz {
                Some(f) => Servo::retuned_for(&model, f)?,
                None => Servo::from_model(&model)?,
            };
            index_of[i] = axes.len();
            axes.push(MachineAxis {
                joint: d.clone(),
                drive,
                servo,
                model,
                handles,
                carrier,
                mount,
                joint_load: Wrench::default(),
                mount_load: (Wrench::default(), Wrench::default()),
            });
        }
        // the other moving bodies, parents first (the tree's bodies are in breadth-first order)
        for b in tree.bodies.iter().skip(1) {
            if links.contains_key(&b.root) {
                continue; // a drive's table
            }
            let Some(jn) = &b.joint else { continue };
            let j = robot
                .joints
                .iter()
                .find(|j| j.name == *jn)
                .ok_or_else(|| MachineError::Unsupported(format!("joint `{jn}` not found")))?;
            let (pb, p_in) = *links.get(&j.parent.link).ok_or_else(|| {
                MachineError::Unsupported(format!(
                    "link `{}` (parent of joint `{jn}`) has no body",
                    j.parent.link
                ))
            })?;
            let m = &b.mass;
            let inertia = rapier3d_f64::math::Matrix::from_cols(
                vec_to_rapier(&m.inertia.column(0).into_owned()),
                vec_to_rapier(&m.inertia.column(1).into_owned()),
                vec_to_rapier(&m.inertia.column(2).into_owned()),
            );
            let h = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .pose(pose_to_rapier(&world_of[b.root.as_str()]))
                    .additional_mass_properties(MassProperties::with_inertia_matrix(
                        vec_to_rapier(&m.com),
                        m.mass,
                        inertia,
                    ))
                    .build(),
            );
            for l in &b.links {
                links.insert(l.clone(), (h, tree.link_in_body[l].1));
            }
            // the joint frame in the parent body at the start value (a revolute joint starts
            // at q0: the child's pose carries it)
            let frame1 = p_in * pose(&j.origin) * joint_motion(j, q0(j));
            let axis = Vector3::from(j.axis.xyz.0)
                .try_normalize(1e-12)
                .unwrap_or_else(Vector3::x);
            let mask = match j.joint_type {
                urdf_rs::JointType::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointAxesMask::LOCKED_REVOLUTE_AXES
                }
                _ => JointAxesMask::LOCKED_FIXED_AXES,
            };
            let gj = GenericJointBuilder::new(mask)
                .local_axis1(vec_to_rapier(&(frame1.rotation * axis)))
                .local_axis2(vec_to_rapier(&axis))
                .local_anchor1(vec_to_rapier(&frame1.translation.vector))
                .local_anchor2(vec_to_rapier(&Vector3::zeros()));
            world.impulse_joints.insert(pb, h, gj.build(), true);
        }
        // every servo holds its axis' static load from the start (a vertical axis does not drop)
        for a in &mut axes {
            let t = a
                .drive
                .holding_torque_with(&world.bodies, &world.impulse_joints);
            a.servo.hold(t)?;
        }
        let start = axes
            .iter()
            .map(|a| a.joint.joint_value(a.drive.table_position()))
            .collect();
        Ok(MachineSim {
            world,
            axes,
            start,
            links,
            dt: opts.dt,
        })
    }

    /// The step \[s\].
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Time \[s\].
    #[must_use]
    pub fn time(&self) -> f64 {
        self.axes.first().map_or(0.0, |a| a.drive.time())
    }

    /// The axis on joint `joint`.
    #[must_use]
    pub fn axis(&self, joint: &str) -> Option<&MachineAxis> {
        self.axes.iter().find(|a| a.joint.joint == joint)
    }

    /// The index of the axis on joint `joint` in [`MachineSim::axes`].
    #[must_use]
    pub fn axis_index(&self, joint: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.joint.joint == joint)
    }

    /// The Rapier body of a machine link and the link's pose in it.
    #[must_use]
    pub fn body(&self, link: &str) -> Option<(RigidBodyHandle, Isometry3<f64>)> {
        self.links.get(link).copied()
    }

    /// One step: every servo follows its set-point (`commands[i]` for `axes[i]`, in joint
    /// values: position \[m\], velocity, acceleration), carriers first, each stacked axis' frame
    /// following its carrier's table and loading it; then the Rapier step, the dynamic bodies
    /// read back, and the loads of the bodies hanging on each table by joints.
    pub fn step(&mut self, commands: &[MotionPoint]) -> Result<(), MachineError> {
        if commands.len() != self.axes.len() {
            return Err(MachineError::Unsupported(format!(
                "{} set-points for {} axes",
                commands.len(),
                self.axes.len()
            )));
        }
        let dt = self.dt;
        for (i, &cmd) in commands.iter().enumerate() {
            let (before, rest) = self.axes.split_at_mut(i);
            let a = &mut rest[0];
            let x_cmd = MotionPoint {
                position: a.joint.table_position(cmd.position),
                ..cmd
            };
            match (a.carrier, a.mount.as_mut()) {
                (Some(c), Some(m)) => {
                    m.move_base(&before[c].drive, &mut a.drive)?;
                    a.servo.step(&mut a.drive, &x_cmd, dt)?;
                    a.mount_load = m.load_carrier(&a.drive, &mut before[c].drive, dt)?;
                }
                _ => {
                    a.servo.step(&mut a.drive, &x_cmd, dt)?;
                }
            }
        }
        for a in &mut self.axes {
            a.drive.sync_to_rapier(&mut self.world.bodies);
        }
        self.world.step();
        for a in &mut self.axes {
            a.drive.sync_from_rapier(&mut self.world.bodies, dt)?;
            a.joint_load =
                a.drive
                    .read_joint_loads(&self.world.bodies, &self.world.impulse_joints, dt)?;
        }
        Ok(())
    }

    /// The drives' vibration and motion energy `T + V` (relative to their frames) \[J\].
    #[must_use]
    pub fn drive_energy(&self) -> f64 {
        self.axes
            .iter()
            .map(|a| {
                let e = a.drive.energy();
                e.kinetic + e.potential
            })
            .sum()
    }
}
