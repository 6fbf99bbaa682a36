//! The drive in the time domain: a [`FeedDrive`] that advances the drive's dynamics every step
//! and moves its bodies in the caller's Rapier world.
//!
//! # Coupling design (and why)
//!
//! The drive's own dynamics — motor rotor, flexible screw (reduced), table, and every element
//! between them — are integrated by feeddrive with the **average-acceleration Newmark** scheme
//! (trapezoidal rule), which is unconditionally stable and, for a linear undamped system,
//! conserves energy exactly. Each step calls every element's force law (and its tangent for
//! the Newton iterations of nonlinear elements): the same element code as the linear analysis.
//! The drive's Rapier bodies are made kinematic and follow the solution, so the caller's other
//! bodies (a workpiece, fixtures) see them move and collide with them.
//!
//! Why not let Rapier integrate the drive's bodies under forces from `add_force`: measured
//! (rapier3d-f64 0.36.1, `../shared/DESIGN.md`), Rapier's own springs add numerical damping
//! ζ ≈ ω·h_sub/2 (2.9 % with 4 substeps at 746 Hz), and a stiff spring applied by `add_force`
//! pumps energy with more than one substep (ζ = −4.4 %); even the best explicit correction
//! drifts by 1e-4 of the energy per second. The drive's interface stiffnesses (1e8–1e9 N/m)
//! make those errors as large as the real damping, which would falsify FRF peaks. Integrating
//! the drive implicitly makes its energy balance exact and independent of the substep count
//! the rest of the world needs for its contacts.
//!
//! # Call pattern
//!
//! ```
//! use feeddrive::sim::{FeedDrive, SimOptions};
//! let model = feeddrive::model::samples::default_drive();
//! let mut drive = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
//! let dt = 2e-5;
//! for k in 0..100 {
//!     // a 1 N·m torque pulse of 0.2 ms
//!     drive.set_input("motor.torque", if k < 10 { 1.0 } else { 0.0 }).unwrap();
//!     drive.step(dt).unwrap();
//!     // with a Rapier world: drive.sync_to_rapier(&mut bodies); pipeline.step(…);
//! }
//! assert!(drive.output("motor.angle").unwrap() > 0.0);
//! let e = drive.energy();
//! assert!((e.kinetic + e.potential + e.dissipated - e.input_work).abs() < 1e-9 * e.input_work);
//! ```

mod contact;
mod drive;
mod embed;
mod newmark;
mod profile;
mod rigid;
mod servo;
mod world;
mod wrench;

pub use drive::{EnergyReport, FeedDrive, SimError, SimOptions};
pub use embed::BaseMotion;
pub use newmark::Newmark;
pub use profile::{MotionPoint, MoveProfile, ProfileError};
pub use servo::{Feedback, Servo, ServoError};
pub use world::RapierWorld;
pub use wrench::Wrench;
