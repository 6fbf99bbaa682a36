//! The drive in the time domain: a [`FeedDrive`] that advances the drive's dynamics every step
//! and moves its bodies in the caller's Rapier world.
//!
//! # Coupling design (and why)
//!
//! The drive's own dynamics — motor rotor, flexible screw (reduced), table, and every element
//! between them — are solved by feeddrive with the **average-acceleration Newmark** scheme
//! (trapezoidal rule), which is unconditionally stable and, for a linear undamped system,
//! conserves energy exactly. Each step calls every element's force law (and its tangent for
//! the Newton iterations of nonlinear elements): the same element code as the linear analysis.
//! Two couplings put the drive into a caller's Rapier world:
//!
//! * **Dynamic** ([`FeedDrive::attach_to_rapier_dynamic`]): **Rapier integrates the drive's
//!   rigid bodies** — the table as a free dynamic body, the motor rotor on its revolute joint —
//!   together with their contacts and joints, in the same solve as the caller's bodies. The
//!   drive's forces reach them as the velocity increment of its implicit solve (each body gets
//!   the velocity that carries it to the solution over the step), and what Rapier's contacts
//!   and joints changed comes back into the drive after the pipeline step. Without contacts
//!   the bodies land on the implicit solution whatever the substep count (1, 4, 8 substeps:
//!   within 1e-8 of the drive run alone, energy balance 1e-11 over 1 s); a 30 kg workpiece on
//!   the 20 kg table rings at the modes of the model that carries it as payload (within
//!   0.6 %), with no payload in the model (`tests/sim_dynamic.rs`). The flexible screw is
//!   kinematic and follows the drive. Details, the stability argument and the requirements
//!   (fixed frame, pipeline step = drive step): § Dynamic coupling below.
//! * **Kinematic** ([`FeedDrive::attach_to_rapier`]): the drive's bodies are kinematic and
//!   follow the solution; the caller's bodies collide with them, and the contact loads come
//!   back one step late ([`FeedDrive::read_contacts`]), which limits the mass a body resting on
//!   the table may have unless it is the model's payload. It is the coupling of a drive on a
//!   moving base (stacked axes, [`Mount`]).
//!
//! Why the drive's forces do not go to Rapier as forces (`add_force`) or as Rapier springs:
//! measured (rapier3d-f64 0.36.1), Rapier's own springs add numerical
//! damping ζ ≈ ω·h_sub/2 (2.9 % with 4 substeps at 746 Hz), and a stiff spring applied by
//! `add_force` once per step pumps energy with more than one substep (ζ = −4.4 %): Rapier
//! advances a substep as `v += F h/N; x += v h/N`, so a force constant over the step moves the
//! body by `(N+1)/(2N)·F h²/m` instead of the symplectic `F h²/m`, and the one-step map gains
//! `det = 1 + (1 − (N+1)/(2N))·(ω h)²` per step (−4.4 % at N = 4, 746 Hz, 50 µs: the
//! measured value). A velocity set before the step is integrated to the same pose by every
//! substep count. The drive's interface stiffnesses (1e8–1e9 N/m) would make the force
//! couplings' errors as large as the real damping, which would falsify FRF peaks.
//!
//! # Dynamic coupling
//!
//! Every step, in the order of the call pattern:
//!
//! 1. [`FeedDrive::step`] solves the whole drive with the average-acceleration scheme, as
//!    without Rapier: the bodies' coordinates `q_B` and velocities `q̇_B` at the end of the
//!    step follow from the forces of every element on them (a free body under the step's
//!    average force).
//! 2. [`FeedDrive::sync_to_rapier`] gives each dynamic body the constant velocity that carries
//!    it from where it is to the solution's pose over the step, the *drift velocity*
//!    `v_d = (c₊ − c)/h` at its centre of mass and `ω_d = log(R₊ Rᵀ)/h`. The drive's forces
//!    enter Rapier as this velocity increment (an impulse), not as a force: a force computed
//!    once per step is spread over Rapier's substeps and pumps energy (ζ = −4.4 % with 4
//!    substeps at 746 Hz); a velocity is integrated by every substep
//!    count to the same pose (Rapier integrates a substep as `x += v h/N`, and the rotation
//!    linearised, exact to `(ω h)³/12` per step: 1e-19 rad for the table's vibration).
//! 3. `PhysicsPipeline::step`: Rapier moves the bodies and solves their contacts and joints
//!    with their Rapier masses, in the same solve as the caller's bodies (a workpiece on the
//!    table takes part in the table's momentum exchange in the step itself: no lagged added
//!    mass, no payload compensation).
//! 4. [`FeedDrive::sync_from_rapier`] reads the bodies back. What Rapier did beyond the drift
//!    (pose and velocity changes from contacts and joints) is the world's: the end velocity is
//!    the solution's plus that change, written to the body and into the drive's state, whose
//!    equilibrium acceleration is restored; the change of the drive's kinetic plus potential
//!    energy is booked as [`EnergyReport::world_work`].
//!
//! Without contacts the bodies land exactly on the solution (to round-off) whatever the
//! substep count, so the drive's dynamics are the implicit scheme's — same FRFs, same exact
//! energy balance — while Rapier owns and integrates the bodies (`tests/sim_dynamic.rs`).
//!
//! With a body of mass `M` on the table, the drive's implicit solve still assumes the table's
//! own mass `m`, and Rapier shares the step's impulse between both. For a stiff spring `k` on
//! the table this is again the trapezoidal rule for `m + M`, with the spring scaled to
//! `k'' = α k / (1 − α k h²/(4(m+M)))`, `α = 1/(1 + k h²/(4m))`: unconditionally stable, and
//! a frequency error below `(ω h)²/8 · M/(m+M)` of the light table's `ω = √(k/m)` (the
//! single-spring argument; measured on the drive with a 30 kg block on the 20 kg table: its
//! modes within 0.6 % of the linear model that carries the block as payload).
//!
//! Rapier integrates the spinning rotor's rotation linearised per substep, short by
//! `(ω h)³/(12 N²)` per step: it comes back as a world change of the motor angle, booked as
//! world work — 2.2e-10 rad over the 30 mm feed move of `tests/sim_dynamic.rs` (90 rad/s), but
//! 2e-8 rad per step at 3000 rpm with h = 50 µs and 4 substeps (a lag of 4e-4 rad/s that the
//! coupling takes up); choose the step for the rotor's top speed accordingly. When Rapier hands the velocities back bit for bit
//! and the poses within round-off (nothing touched the bodies), the drive's state stands and
//! the next drift starts from Rapier's pose, so round-off does not accumulate.
//!
//! Requirements, checked where they can be (errors, not silent drift): a fixed frame (the
//! drive's base body does not move; a drive on a moving base uses the kinematic coupling and
//! [`Mount`]), exactly one drive step of the pipeline's length before each pipeline step, and
//! the table body's origin at the nut centre (the URDF table frame). The table body gets the
//! model's table mass (with the payload the model carries), since Rapier shares contact
//! impulses by its masses. The dynamic
//! bodies are made free of gravity (the drive's deflections are taken from its static
//! equilibrium under its own weight, [`SimOptions::gravity`]), of Rapier's damping and
//! of gyroscopic terms (the drive's model is linear in the table's small rotations).
//!
//! # Step size: stability and accuracy
//!
//! The scheme is unconditionally stable, so the step is chosen for accuracy alone. Its only
//! error for a linear mode is a frequency warp: the trapezoidal rule reproduces a mode of
//! frequency ω at `ω̃ = (2/h)·tan(ωh/2)`, i.e. too low by ≈ (ωh)²/12 — 0.82 % at 1 kHz and
//! 0.03 % at 200 Hz with h = 50 µs, 0.03 % at 1 kHz with h = 10 µs (no amplitude error, no
//! numerical damping). Steps from 1 µs to 50 µs are tested (`tests/sim_energy.rs`: energy
//! balance to 1e-6 at 1 µs, 20 µs and 50 µs; `tests/elements_friction.rs`: no stick-slip
//! chatter at 1 µs and 50 µs). For FRFs compare at the Tustin frequency (as
//! `tests/sim_acceptance.rs` does) or choose h ≤ 15 µs for 0.1 % at 1 kHz. A run whose state
//! becomes non-finite or whose energy balance breaks ends with [`SimError`], not with garbage.
//!
//! # Call pattern
//!
//! The caller owns the Rapier sets and the pipeline; the drive is inserted into them from its
//! URDF, attached, and stepped before every pipeline step. Per step: set the inputs,
//! [`FeedDrive::step`], [`FeedDrive::sync_to_rapier`] (the table and the motor rotor get the
//! velocities of the drive's solution, the screw its kinematic target),
//! `PhysicsPipeline::step` (Rapier integrates the bodies, their contacts and joints),
//! [`FeedDrive::sync_from_rapier`] (what the world did to them comes back into the drive).
//! A 2 kg block resting on the table, carried along by a torque pulse:
//!
//! ```
//! use feeddrive::sim::{FeedDrive, SimOptions};
//! use feeddrive::urdf::{self, RapierOptions, UrdfOptions};
//! use nalgebra::Isometry3;
//! use rapier3d_f64::prelude::*;
//!
//! // the user's world
//! let (mut bodies, mut colliders, mut joints) =
//!     (RigidBodySet::new(), ColliderSet::new(), ImpulseJointSet::new());
//! let (mut multibody, mut soft, mut ccd) =
//!     (MultibodyJointSet::new(), SoftBodySet::new(), CCDSolver::new());
//! let (mut islands, mut broad, mut narrow) =
//!     (IslandManager::new(), DefaultBroadPhase::new(), NarrowPhase::new());
//! let mut pipeline = PhysicsPipeline::new();
//! let dt = 5e-5;
//! let params = IntegrationParameters { dt, num_solver_iterations: 4, ..Default::default() };
//! let gravity = Vector::new(0.0, 0.0, -9.81);
//!
//! // the drive: its URDF inserted into the user's sets, table at 0.2 m
//! let x0 = 0.2;
//! let loaded = urdf::load(
//!     feeddrive::model::samples::default_drive_path(),
//!     &UrdfOptions::default(),
//! )?;
//! let handles = loaded.insert_into_rapier_with(
//!     &mut bodies,
//!     &mut colliders,
//!     &mut joints,
//!     &Isometry3::identity(),
//!     &RapierOptions { table_position: Some(x0), ..Default::default() },
//! )?;
//! let mut drive = FeedDrive::new(&loaded.model, x0, &SimOptions::default())?;
//! drive.attach_to_rapier_dynamic(&handles, &mut bodies, &mut joints)?;
//! let table = handles.body("table").unwrap();
//! assert!(bodies[table].is_dynamic());
//!
//! // the user's body: a 2 kg block on the table plate (top 0.075 m above the screw axis)
//! let block = bodies.insert(
//!     RigidBodyBuilder::dynamic().translation(Vector::new(x0, 0.0, 0.1)).build(),
//! );
//! colliders.insert_with_parent(
//!     ColliderBuilder::cuboid(0.025, 0.025, 0.025).density(2.0 / 1.25e-4).build(),
//!     block,
//!     &mut bodies,
//! );
//!
//! let mut contact = None;
//! for k in 0..300 {
//!     // a 0.2 N·m torque pulse of 0.5 ms
//!     drive.set_input("motor.torque", if k < 10 { 0.2 } else { 0.0 })?;
//!     drive.step(dt)?;
//!     drive.sync_to_rapier(&mut bodies);
//!     pipeline.step(
//!         gravity, &params, &mut islands, &mut broad, &mut narrow, &mut bodies,
//!         &mut colliders, &mut joints, &mut multibody, &mut soft, &mut ccd, &(), &(),
//!     );
//!     drive.sync_from_rapier(&mut bodies, dt)?;
//!     // the contact load on the table, for the user to look at (Rapier has applied it)
//!     contact = Some(drive.read_contacts(&narrow, &bodies, &colliders, dt)?);
//! }
//! // the motor turned, the table carried the block along, the block weighs on the table
//! assert!(drive.output("motor.angle")? > 0.0);
//! assert!(bodies[block].translation().x > x0);
//! assert!((bodies[table].translation().x - drive.table_position()).abs() < 1e-12);
//! let f = contact.unwrap().force;
//! assert!(f.z < -5.0 && f.z > -40.0, "{f:?}");
//! // the energy balance holds, with what the block did to the table as the world's work
//! let e = drive.energy();
//! assert!(e.balance_error().abs() < 1e-6 * (e.input_work + e.world_work.abs()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! With the kinematic coupling the loop is the same with [`FeedDrive::attach_to_rapier`] and
//! [`FeedDrive::read_contacts`] feeding the contact back in place of
//! [`FeedDrive::sync_from_rapier`] (`IntegrationParameters::friction_model =
//! FrictionModel::Coulomb` so that friction on the table reaches the drive).
//!
//! Without a Rapier world the drive runs alone: `drive.set_input(…)`, `drive.step(dt)`.
//! `examples/embed_in_machine.rs` builds a whole X–Y table this way (two drives, a
//! workpiece); [`RapierWorld`] bundles the sets and the pipeline for examples and tests.
//!
//! # Stacked axes
//!
//! A drive mounted on the table of another (the Y axis of an X–Y table on the X table, paper
//! 004; `examples/embed_in_machine.rs`), coupled both ways with a [`Mount`].
//!
//! Down (carrier → carried): the carried drive's frame moves with the carrier's table
//! ([`FeedDrive::set_base_motion`]) at the end of the same step.
//!
//! Up (carried → carrier): the carried drive pushes on the carrier's table with its base
//! reaction. Fed back whole, one step late, that reaction holds the carried drive's inertia
//! `−m·a_base` — an explicit added mass of the carried mass over the carrier's, unstable once
//! they are alike (the same trap as a heavy body resting on a table, see
//! [`FeedDrive::read_contacts`]). So the carried drive's rigid mass (and the parts fixed to its
//! frame) go into the carrier's model as payload ([`FeedDrive::mounted_mass`]), integrated
//! implicitly with the carrier's table, and only the remainder is fed back
//! ([`FeedDrive::base_reaction_beyond`]): what the carried drive's relative motion (its table
//! accelerating along its own axis, its vibrations) and the loads on it add.
//!
//! The remainder still carries the carried drive's relative accelerations one step late, and
//! near the carried drive's own lightly damped modes they are large: measured on the X–Y table
//! of `examples/embed_in_machine.rs` fed back whole one step late, a 300–400 Hz oscillation
//! (the Y table's lateral guideway mode: 30 kg with the workpiece on 1.86e8 N/m, 396 Hz,
//! ζ ≈ 2.5 %) doubles every 4–8 ms once the X axis moves and ends the run within 0.15 s. Its effective mass there is the table's
//! times its resonant gain (≈ 20), far above the X drive's 68 kg, and the step's phase lag
//! ω·h turns that into negative damping. So the remainder passes a low-pass filter
//! (two first-order stages with the same time constant: critically damped, unit static gain)
//! before it reaches the carrier: below its corner (default 20 Hz) the carrier sees the
//! carried axis' accelerating table (`m·a` of a feed move) with a group delay of
//! `2/(2π f_c)` (16 ms at 20 Hz); above, the carried drive's vibrations are not fed back (the
//! small-gain rule: the filter's (f_c/f)² times the resonant mass ratio must stay well below
//! the damping, 8.8·(20/400)² = 0.022 here). Every other path — the carrier's table moving the
//! carried frame, the carried rigid mass on the carrier — is exact.
//!
//! # Gravity
//!
//! The drive's coordinates are deflections from the static equilibrium of its modelled masses
//! across the axis (guideways and bearings carry that weight); along the axis there is no such
//! equilibrium, so gravity's component along the screw, `g_x = (Rᵀ g)·x̂`
//! ([`FeedDrive::gravity_along_axis`], from [`SimOptions::gravity`] and the frame's pose in the
//! world, updated at attach and with a moving base), loads the moving parts with their weight
//! along the axis, like a base acceleration `−g_x x̂`. A vertical axis holding still needs
//! `m_t g p` ([`FeedDrive::holding_torque`]; `tests/sim_gravity.rs`). The dynamic coupling's
//! bodies stay free of Rapier's gravity: the drive applies it.
//!
//! # FRF tests
//!
//! [`RandomTest`] runs a periodic-random modal test of the drive (the `sweep` example's
//! method): the FRF of any input–output channel pair at a chosen excitation level, which with
//! nonlinear elements (friction, backlash, a preloaded nut) depends on that level —
//! [`crate::diagnose`] uses it to check a level-dependent discrepancy, and `feeddrive synth
//! --levels` to make test data with such an effect hidden.

mod contact;
mod drive;
mod dynamic;
mod embed;
mod gravity;
mod joint_load;
mod machine;
mod newmark;
mod profile;
mod random_test;
mod rigid;
mod servo;
mod stack;
mod world;
mod wrench;

pub use drive::{EnergyReport, FeedDrive, SimError, SimOptions};
pub use embed::BaseMotion;
pub use machine::{MachineAxis, MachineError, MachineOptions, MachineSim};
pub use newmark::Newmark;
pub use profile::{MotionPoint, MoveProfile, ProfileError};
pub use random_test::{RandomTest, RandomTestError};
pub use servo::{reflected_inertia, Feedback, Servo, ServoError};
pub use stack::{in_table_frame, Mount, MOUNT_FILTER_HZ};
pub use world::RapierWorld;
pub use wrench::Wrench;
