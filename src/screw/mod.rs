//! The flexible ball screw: Timoshenko beam finite elements along the screw axis x.
//!
//! * [`ScrewSection`] (`section.rs`): material and cross-section, with separate properties for
//!   stiffness (root diameter) and mass (thread lands carry mass, little stiffness).
//! * [`TimoshenkoElement`] (`timoshenko.rs`): the two-node, 12-DOF element: stiffness, consistent
//!   mass (with rotary inertia and shear deformation) and its shape functions.
//! * [`ScrewMesh`] (`mesh.rs`): nodes from x = 0 (thrust bearing) to x = length, assembled
//!   free-free K and M, and [`PointInterpolation`] at any axial position (e.g. the nut centre).
//! * [`ScrewError`] (`error.rs`): what went wrong with the input, naming field and value.
//!
//! # DOFs and signs
//! Six DOFs per node, in the order `[u_x, u_y, u_z, θ_x, θ_y, θ_z]` [m, m, m, rad, rad, rad];
//! node `i` holds global DOFs `6i..6i+6` ([`ScrewMesh::dof`]). The screw axis is x: `u_x` is
//! axial, `θ_x` torsion (right-hand about +x). Bending in the x–y plane uses `u_y` and `θ_z`, in
//! the x–z plane `u_z` and `θ_y`; rotations follow the right-hand rule, so in the
//! Euler–Bernoulli limit `θ_z = +du_y/dx` and `θ_y = −du_z/dx` (with shear, the rotation of the
//! cross-section differs from the slope by the shear strain). Units are SI throughout.
//!
//! # Accuracy
//! The bending element is exact for static end loads (tip force and moment, with shear).
//! Natural frequencies converge as h² in axial and torsional vibration (linear bars, consistent
//! mass: error ≈ (kh)²/24 for wavenumber k, so five axial modes within 0.1 % need ~120
//! elements). In bending they converge as h⁴ while the elements are longer than the section
//! (Φ = 12EI/(κGAh²) ≪ 1) and as h² once they are shorter than about the diameter (Φ ≫ 1: the
//! interdependent shape functions tend to linear ones with constant shear strain); the error
//! is then small since only the shear part of the energy converges slowly.
//! `tests/screw_fe_modes.rs` checks bars, Timoshenko pinned–pinned and Euler–Bernoulli clamped
//! beams against closed forms and measures these orders.
//!
//! # References
//! * Z. Friedman, J. B. Kosmatka, "An improved two-node Timoshenko beam finite element",
//!   Computers & Structures 47(3) (1993) 473–481.
//! * J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill 1968.
//! * G. R. Cowper, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33 (1966)
//!   335–340.
//! * Paper 000 (*Research on dynamic performance of feed drive systems by integrating the
//!   virtual prototype and finite element method*), §3.4, Eqs. (2)–(3): the screw of
//!   the default drive as 12-DOF Timoshenko elements (its axis is z; ours is x).

mod error;
mod mesh;
mod reduction;
mod section;
mod timoshenko;

pub use error::ScrewError;
pub use mesh::{PointInterpolation, ScrewMesh};
pub use reduction::{rigid_basis, ReductionError, ScrewReduction};
pub use section::ScrewSection;
pub use timoshenko::TimoshenkoElement;
