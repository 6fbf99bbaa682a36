//! # feeddrive
//!
//! Virtual prototyping of ball-screw feed drives of machine tools.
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
