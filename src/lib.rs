//! # feeddrive
//!
//! Virtual prototyping of ball-screw feed drives of machine tools.
//!
//! A drive is loaded from a URDF file with a `<feed_drive>` extension ([`urdf::load`]) into a
//! [`model::DriveModel`]; [`linear`] gives its modes and FRFs at any table position; [`sim`]
//! runs it in time inside the caller's own Rapier world — see [`sim`] § Call pattern for the
//! few lines a user writes around `PhysicsPipeline::step` (load, insert into the user's sets,
//! [`sim::FeedDrive::new`], [`sim::FeedDrive::attach_to_rapier`], then per step
//! [`sim::FeedDrive::step`], [`sim::FeedDrive::sync_to_rapier`], the pipeline step,
//! [`sim::FeedDrive::read_contacts`]) and § Stacked axes for a drive on another drive's table.
#![warn(missing_docs)]

pub mod coords;
pub mod diagnose;
pub mod elements;
pub mod excite;
pub mod identify;
pub mod linalg;
pub mod linear;
pub mod model;
pub mod report;
pub mod screw;
pub mod sim;
pub mod urdf;
