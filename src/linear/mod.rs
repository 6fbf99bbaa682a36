//! The linear analysis at a table position: assembled reduced `M`, `C`, `K` of the coupled drive
//! (rigid bodies + reduced flexible screw + elements), natural frequencies, damping ratios,
//! mode shapes with their dominant motion, FRFs between named channels (with their units,
//! [`frf_unit`]), and mode branches followed across table positions by shape
//! ([`track_branches`]).
//!
//! It consumes the same [`DriveModel`](crate::model::DriveModel) and the same
//! [`elements`](crate::elements) (their `kinematics` and `tangent`) as the time-domain plugin.
//!
//! ```
//! use feeddrive::linear::{LinearDrive, LinearOptions};
//! let model = feeddrive::model::samples::default_drive();
//! let drive = LinearDrive::new(&model, &LinearOptions::default()).unwrap();
//! let sys = drive.at(0.2).unwrap();                 // table at 200 mm
//! let modes = sys.modes().unwrap();
//! assert!(modes.modes[0].freq_hz > 50.0);
//! ```

mod assembly;
mod branches;
mod channels;
mod elastic_lag;
mod frf;
mod modal_damping;
mod modes;
mod sweep;

pub use assembly::{
    rigid_mass_matrix, LinearDrive, LinearError, LinearOptions, LinearSystem, ScrewBasisKind,
};
pub use branches::{
    min_cost_assignment, share_similarity, track_branches, Branch, BranchMode, BranchOptions,
};
pub use channels::{frf_unit, Channel, ChannelError, Quantity};
pub use elastic_lag::{ElasticLag, ElasticLagTable};
pub use frf::ModeResidues;
pub use modes::{ModalAnalysis, Mode, AXIAL_TORSIONAL_CHAIN, DIRECTIONS, DOMINANT_LABELS};
pub use sweep::frequency_lines;
