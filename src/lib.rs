//! # feeddrive
//!
//! Virtual prototyping of ball-screw feed drives of machine tools.
//!
//! A drive is loaded from a URDF file with a `<feed_drive>` extension ([`urdf::load`]) into a
//! [`model::DriveModel`]; [`linear`] gives its modes and FRFs at any table position; [`sim`]
//! runs it in time inside the caller's own Rapier world, where Rapier integrates the drive's
//! rigid bodies (table, motor rotor) with their contacts and joints and feeddrive the flexible
//! screw and every element between them — see [`sim`] § Call pattern for the few lines a user
//! writes around `PhysicsPipeline::step` (load, insert into the user's sets,
//! [`sim::FeedDrive::new`], [`sim::FeedDrive::attach_to_rapier_dynamic`], then per step
//! [`sim::FeedDrive::step`], [`sim::FeedDrive::sync_to_rapier`], the pipeline step,
//! [`sim::FeedDrive::sync_from_rapier`]; a runnable example) and § Stacked axes for a drive on
//! another drive's table (the kinematic coupling, [`sim::FeedDrive::attach_to_rapier`]).
//! [`diagnose`] finds where the model and measured data disagree and names the missing effect.
#![warn(missing_docs)]

pub mod cli;
pub mod coords;
pub mod diagnose;
pub mod elements;
pub mod excite;
pub mod identify;
pub mod limits;
pub mod linalg;
pub mod linear;
pub mod model;
pub mod report;
pub mod screw;
pub mod sim;
pub mod uff;
pub mod urdf;
