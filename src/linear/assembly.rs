//! Assembly of the coupled drive's reduced `M`, `C`, `K` at a table position.
//!
//! Physical coordinates are those of [`crate::coords`]; the reduced coordinates are
//! `q_phys = T q_r` with `T` made of
//!
//! * the motor angle (one column), or — `coupling-compliance` off — the motor tied to the screw's
//!   torsion at the coupling (a rigid coupling),
//! * the screw basis ([`crate::screw::ScrewReduction`] at the current nut position, or the full
//!   FE model, or the rigid screw with `screw-flexibility` off), with the bearing DOFs removed
//!   when `bearing-compliance` is off (rigid supports),
//! * the table: six columns, or only x when `guideway-compliance` is off (ideal guide).
//!
//! Then `M_r = Tᵀ M T`, `K_r = Tᵀ K_s T + Σ_e B_eᵀ K_e B_e`, `C_r = β Tᵀ K_s T + Σ_e B_eᵀ C_e B_e`
//! with `B_e = B T` of every element's kinematics and its tangent at the operating point.

use super::modes::{mass_groups, MassGroups};
use crate::coords::{dot, DriveCoords, SparseRow};
use crate::elements::{Context, ElementSet};
use crate::linalg::{banded_mul, SCREW_HALF_BAND};
use crate::model::{DriveModel, Effect, ModelError};
use crate::screw::{
    rigid_basis, ReductionError, ScrewError, ScrewMesh, ScrewReduction, ScrewSection,
};
use nalgebra::{DMatrix, Matrix3};
use std::sync::Arc;

/// Which screw basis the linear model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScrewBasisKind {
    /// Craig–Bampton + residual attachment vectors (the default; `screw.modes` modes).
    #[default]
    Reduced,
    /// The unreduced finite-element model (reference for convergence checks).
    Full,
}

/// Options of the linear model.
#[derive(Debug, Clone, Default)]
pub struct LinearOptions {
    /// Screw basis (default: reduced).
    pub basis: ScrewBasisKind,
}

/// Errors of the linear analysis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinearError {
    /// The model is invalid or the position is outside the travel.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The screw mesh cannot be built or evaluated.
    #[error(transparent)]
    Screw(#[from] ScrewError),
    /// The reduction failed.
    #[error(transparent)]
    Reduction(#[from] ReductionError),
    /// The eigen-analysis failed.
    #[error("modal analysis at x_t = {x_t} m: {message}")]
    Eigen {
        /// Table position \[m\].
        x_t: f64,
        /// What failed.
        message: String,
    },
    /// A channel name is not understood.
    #[error(transparent)]
    Channel(#[from] super::ChannelError),
}

/// The position-independent part of the linear model.
#[derive(Debug)]
pub struct LinearDrive {
    model: DriveModel,
    mesh: Arc<ScrewMesh>,
    k_s: Arc<DMatrix<f64>>,
    m_s: Arc<DMatrix<f64>>,
    reduction: Option<Arc<ScrewReduction>>,
    elements: ElementSet,
    /// Screw DOFs held by rigid bearings (`bearing-compliance` off).
    fixed_dofs: Vec<usize>,
    coupling_dof: usize,
    groups: Arc<MassGroups>,
    opts: LinearOptions,
}

impl LinearDrive {
    /// Build the screw mesh, its reduction and the elements of `model`.
    pub fn new(model: &DriveModel, opts: &LinearOptions) -> Result<Self, LinearError> {
        model.validate()?;
        let s = &model.screw;
        let section = ScrewSection::solid_circle(
            s.root_diameter,
            s.nominal_diameter,
            s.young_modulus,
            s.poisson_ratio,
            s.density,
        );
        let tb = model.thrust_bearing.position;
        let rb = model.radial_bearing.position;
        let mesh = ScrewMesh::with_nodes(s.length, s.elements, &[tb, rb], section)?;
        let node = |x: f64| {
            mesh.node_at(x).ok_or(ScrewError::OutsideScrew {
                x,
                length: s.length,
            })
        };
        let (n_tb, n_rb) = (node(tb)?, node(rb)?);
        let k_s = mesh.stiffness();
        let m_s = mesh.mass();
        let fixed_dofs = if model.has(Effect::BearingCompliance) {
            vec![]
        } else {
            let d = ScrewMesh::dof;
            vec![
                d(n_tb, 0),
                d(n_tb, 1),
                d(n_tb, 2),
                d(n_tb, 4),
                d(n_tb, 5),
                d(n_rb, 1),
                d(n_rb, 2),
            ]
        };
        let coupling_dof = ScrewMesh::dof(n_tb, 3);
        let elements = ElementSet::from_model(model);
        let reduction =
            if model.has(Effect::ScrewFlexibility) && opts.basis == ScrewBasisKind::Reduced {
                // boundary: the DOFs the fixed elements (bearings, coupling) act on, the rigid
                // supports and the coupling's DOF (the motor attaches there)
                let coords = DriveCoords::new(mesh.n_nodes());
                let ctx = Context {
                    coords,
                    mesh: &mesh,
                    x_t: model.table.travel.0,
                };
                let mut boundary = fixed_dofs.clone();
                boundary.push(coupling_dof);
                let s0 = coords.screw_start();
                for e in elements.iter().filter(|e| !e.moves_with_table()) {
                    for row in e.kinematics(&ctx)? {
                        boundary.extend(
                            row.iter()
                                .filter(|(i, _)| *i >= s0 && *i < s0 + mesh.n_dof())
                                .map(|(i, _)| i - s0),
                        );
                    }
                }
                Some(ScrewReduction::try_with_dofs(
                    &mesh, &k_s, &m_s, &boundary, s.modes,
                )?)
            } else {
                None
            };
        let groups = Arc::new(mass_groups(&mesh, &m_s));
        Ok(LinearDrive {
            model: model.clone(),
            coupling_dof,
            mesh: Arc::new(mesh),
            k_s: Arc::new(k_s),
            m_s: Arc::new(m_s),
            reduction: reduction.map(Arc::new),
            elements,
            fixed_dofs,
            groups,
            opts: opts.clone(),
        })
    }

    /// The same drive with another parameter set: when `model` has the same screw (geometry,
    /// material, mesh, modes), the same bearing positions and the same switches of the effects
    /// that shape the screw's reduction (`screw-flexibility`, `bearing-compliance`), the screw
    /// matrices and their reduction are shared (no re-meshing, no eigen-solve) and only the
    /// elements and masses are rebuilt; otherwise this is [`LinearDrive::new`]. What a fit
    /// over element parameters (stiffnesses, masses, coefficients) calls at every evaluation.
    pub fn with_model(&self, model: &DriveModel) -> Result<Self, LinearError> {
        let a = &self.model;
        let same = a.screw == model.screw
            && a.thrust_bearing.position == model.thrust_bearing.position
            && a.radial_bearing.position == model.radial_bearing.position
            && a.has(Effect::ScrewFlexibility) == model.has(Effect::ScrewFlexibility)
            && a.has(Effect::BearingCompliance) == model.has(Effect::BearingCompliance);
        if !same {
            return Self::new(model, &self.opts);
        }
        model.validate()?;
        Ok(LinearDrive {
            model: model.clone(),
            mesh: Arc::clone(&self.mesh),
            k_s: Arc::clone(&self.k_s),
            m_s: Arc::clone(&self.m_s),
            reduction: self.reduction.clone(),
            elements: ElementSet::from_model(model),
            fixed_dofs: self.fixed_dofs.clone(),
            coupling_dof: self.coupling_dof,
            groups: Arc::clone(&self.groups),
            opts: self.opts.clone(),
        })
    }

    /// The model.
    #[must_use]
    pub fn model(&self) -> &DriveModel {
        &self.model
    }

    /// The screw mesh.
    #[must_use]
    pub fn mesh(&self) -> &ScrewMesh {
        &self.mesh
    }

    /// The screw reduction (None for the full or rigid screw).
    #[must_use]
    pub fn reduction(&self) -> Option<&ScrewReduction> {
        self.reduction.as_deref()
    }

    /// The elements.
    #[must_use]
    pub fn elements(&self) -> &ElementSet {
        &self.elements
    }

    /// The elements, mutable (the time-domain drive commits their internal state, e.g. the
    /// friction slider position, after each step).
    pub fn elements_mut(&mut self) -> &mut ElementSet {
        &mut self.elements
    }

    /// The coordinate layout.
    #[must_use]
    pub fn coords(&self) -> DriveCoords {
        DriveCoords::new(self.mesh.n_nodes())
    }

    /// Assemble the reduced system at table position `x_t` \[m\].
    pub fn at(&self, x_t: f64) -> Result<LinearSystem, LinearError> {
        self.model.check_position(x_t)?;
        let coords = self.coords();
        let ctx = Context {
            coords,
            mesh: &self.mesh,
            x_t,
        };
        let mut rows: Vec<Vec<SparseRow>> = Vec::with_capacity(self.elements.len());
        for e in self.elements.iter() {
            rows.push(e.kinematics(&ctx)?);
        }
        // screw basis
        let n_dof = self.mesh.n_dof();
        let mut t_s = if !self.model.has(Effect::ScrewFlexibility) {
            rigid_basis(&self.mesh)
        } else if let Some(red) = &self.reduction {
            let s0 = coords.screw_start();
            let loads: Vec<&SparseRow> = rows
                .iter()
                .flatten()
                .filter(|r| r.iter().any(|(i, _)| *i >= s0 && *i < s0 + n_dof))
                .collect();
            let mut f = DMatrix::zeros(n_dof, loads.len());
            for (j, r) in loads.iter().enumerate() {
                for &(i, a) in r.iter() {
                    if i >= s0 && i < s0 + n_dof {
                        f[(i - s0, j)] += a;
                    }
                }
            }
            red.basis(&f)
        } else {
            DMatrix::identity(n_dof, n_dof)
        };
        if !self.fixed_dofs.is_empty() {
            t_s = constrain(&t_s, &self.fixed_dofs);
        }
        let ns = t_s.ncols();
        let motor_col = self.model.has(Effect::CouplingCompliance);
        let table_cols: Vec<usize> = if self.model.has(Effect::GuidewayCompliance) {
            (0..6).collect()
        } else {
            vec![0]
        };
        let n_r = usize::from(motor_col) + ns + table_cols.len();
        let off_s = usize::from(motor_col);
        let off_t = off_s + ns;
        let mut t = DMatrix::zeros(coords.len(), n_r);
        if motor_col {
            t[(coords.motor(), 0)] = 1.0;
        } else {
            for j in 0..ns {
                t[(coords.motor(), off_s + j)] = t_s[(self.coupling_dof, j)];
            }
        }
        t.view_mut((coords.screw_start(), off_s), (n_dof, ns))
            .copy_from(&t_s);
        for (j, &l) in table_cols.iter().enumerate() {
            t[(coords.table(l), off_t + j)] = 1.0;
        }
        // mass: motor + screw + table
        let mut m = DMatrix::zeros(n_r, n_r);
        let mut k = DMatrix::zeros(n_r, n_r);
        let mut c = DMatrix::zeros(n_r, n_r);
        let tm = t.row(coords.motor()).into_owned();
        m += tm.transpose() * &tm * self.model.motor.inertia;
        let ts_r = t.rows(coords.screw_start(), n_dof).into_owned();
        let mts = banded_mul(&self.m_s, &ts_r, SCREW_HALF_BAND);
        m += ts_r.transpose() * mts;
        let kts = banded_mul(&self.k_s, &ts_r, SCREW_HALF_BAND);
        let ks_r = ts_r.transpose() * kts;
        c += &ks_r * self.model.screw.structural_damping_s;
        k += ks_r;
        let mt = table_mass_matrix(&self.model);
        let tt = t.rows(coords.table(0), 6);
        m += tt.transpose() * &mt * tt;
        // elements (stiffness of elements without a potential, e.g. a follower torque, kept
        // apart: the real modal basis uses the conservative part only)
        let mut k_nc = DMatrix::zeros(n_r, n_r);
        let k_screw = k.clone();
        let mut element_b = Vec::with_capacity(rows.len());
        for (e, erows) in self.elements.iter().zip(&rows) {
            let nl = erows.len();
            let mut b = DMatrix::zeros(nl, n_r);
            for (i, r) in erows.iter().enumerate() {
                for &(q, a) in r {
                    for j in 0..n_r {
                        b[(i, j)] += a * t[(q, j)];
                    }
                }
            }
            let zeros = vec![0.0; nl];
            let tg = e.tangent(&zeros, &zeros);
            if e.potential(&zeros).is_some() {
                k += b.transpose() * &tg.k * &b;
            } else {
                k_nc += b.transpose() * &tg.k * &b;
            }
            c += b.transpose() * &tg.c * &b;
            element_b.push(b);
        }
        // symmetrise round-off of the symmetric parts (M always; K, C where they should be)
        let sym = |a: &DMatrix<f64>| (a + a.transpose()) * 0.5;
        let m = sym(&m);
        let k_conservative = sym(&k);
        let k = &k_conservative + k_nc;
        Ok(LinearSystem {
            x_t,
            m,
            c,
            k,
            k_conservative,
            k_screw,
            element_b,
            t,
            coords,
            mesh: Arc::clone(&self.mesh),
            groups: Arc::clone(&self.groups),
            motor_inertia: self.model.motor.inertia,
            table_mass: mt,
            n_screw: ns,
            basis: self.opts.basis,
        })
    }
}

/// Restrict a basis so that the rows `fixed` vanish: `T ← T N` with `N` an orthonormal basis of
/// the null space of `T[fixed, :]`.
fn constrain(t: &DMatrix<f64>, fixed: &[usize]) -> DMatrix<f64> {
    let a = DMatrix::from_fn(fixed.len(), t.ncols(), |i, j| t[(fixed[i], j)]);
    // null space from the SVD of aᵀa (small: ncols²)
    let ata = a.transpose() * &a;
    let e = nalgebra::SymmetricEigen::new(ata);
    let max = e.eigenvalues.amax().max(1e-300);
    let keep: Vec<usize> = (0..e.eigenvalues.len())
        .filter(|&i| e.eigenvalues[i] <= 1e-12 * max)
        .collect();
    let n = DMatrix::from_fn(t.ncols(), keep.len(), |i, j| e.eigenvectors[(i, keep[j])]);
    let mut out = t * n;
    for &r in fixed {
        out.row_mut(r).fill(0.0);
    }
    out
}

/// The table's 6×6 rigid-body mass matrix at the table frame's origin (the nut centre), with the
/// payload if `payload-mass` is on (see [`rigid_mass_matrix`]).
#[must_use]
pub fn table_mass_matrix(model: &DriveModel) -> DMatrix<f64> {
    rigid_mass_matrix(&model.table_mass())
}

/// The 6×6 mass matrix of a rigid body about its frame's origin, for the coordinates
/// `(t, ψ)` of a small motion `u(r) = t + ψ × r`:
/// `[[m I, −m[c]×], [m[c]×, I_c − m[c]×[c]×]]` (c: centre of mass, I_c: inertia about it).
#[must_use]
pub fn rigid_mass_matrix(mp: &crate::model::MassProperties) -> DMatrix<f64> {
    let c = mp.com;
    let cx = Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0);
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3))
        .copy_from(&(Matrix3::identity() * mp.mass));
    m.view_mut((0, 3), (3, 3)).copy_from(&(-cx * mp.mass));
    m.view_mut((3, 0), (3, 3)).copy_from(&(cx * mp.mass));
    m.view_mut((3, 3), (3, 3))
        .copy_from(&(mp.inertia - cx * cx * mp.mass));
    m
}

/// The coupled drive linearised at one table position.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    /// Table position \[m\].
    pub x_t: f64,
    /// Reduced mass matrix.
    pub m: DMatrix<f64>,
    /// Reduced damping matrix.
    pub c: DMatrix<f64>,
    /// Reduced stiffness matrix (not symmetric if `thrust-torque` is on).
    pub k: DMatrix<f64>,
    /// The part of `k` from elements with a potential (symmetric).
    pub k_conservative: DMatrix<f64>,
    /// The screw's own structural stiffness in reduced coordinates (its damping is
    /// `structural_damping_s · k_screw`).
    pub k_screw: DMatrix<f64>,
    /// Each element's kinematics in reduced coordinates, `d = B_e q_r`, in the order of
    /// [`LinearDrive::elements`].
    pub element_b: Vec<DMatrix<f64>>,
    /// `q_phys = T q_r`.
    pub t: DMatrix<f64>,
    /// Physical coordinate layout.
    pub coords: DriveCoords,
    pub(crate) mesh: Arc<ScrewMesh>,
    pub(crate) groups: Arc<MassGroups>,
    pub(crate) motor_inertia: f64,
    pub(crate) table_mass: DMatrix<f64>,
    n_screw: usize,
    basis: ScrewBasisKind,
}

impl LinearSystem {
    /// Number of reduced coordinates.
    #[must_use]
    pub fn n_coords(&self) -> usize {
        self.m.nrows()
    }
    /// Number of screw coordinates among them.
    #[must_use]
    pub fn n_screw_coords(&self) -> usize {
        self.n_screw
    }
    /// The screw basis used.
    #[must_use]
    pub fn basis(&self) -> ScrewBasisKind {
        self.basis
    }
    /// Reduced row of a physical sparse row: `row · T`.
    #[must_use]
    pub fn reduce_row(&self, row: &SparseRow) -> nalgebra::DVector<f64> {
        let mut out = nalgebra::DVector::zeros(self.n_coords());
        for &(q, a) in row {
            out.axpy(a, &self.t.row(q).transpose(), 1.0);
        }
        out
    }
    /// Evaluate a physical row on a reduced vector.
    #[must_use]
    pub fn physical(&self, q_r: &nalgebra::DVector<f64>) -> nalgebra::DVector<f64> {
        &self.t * q_r
    }
    /// `Σ a q` helper on physical vectors.
    #[must_use]
    pub fn eval_row(row: &SparseRow, q: &[f64]) -> f64 {
        dot(row, q)
    }
}

impl LinearDrive {
    /// `T_aᵀ M_phys T_b`: the mass cross-product of two bases (e.g. before and after the nut
    /// moved), to project a state from one basis onto another in the kinetic-energy norm.
    #[must_use]
    pub fn mass_cross(&self, a: &LinearSystem, b: &LinearSystem) -> DMatrix<f64> {
        self.mass_product(&a.t, &b.t)
    }

    /// `Aᵀ M_phys B` for two sets of physical coordinate vectors (columns of `a`, `b`, each
    /// with [`LinearDrive::coords`]`.len()` rows): motor inertia, the screw's consistent mass
    /// (banded) and the table's rigid-body mass (with the payload if `payload-mass` is on).
    #[must_use]
    pub fn mass_product(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let c = self.coords();
        let n_dof = self.mesh.n_dof();
        let ta_m = a.row(c.motor()).into_owned();
        let tb_m = b.row(c.motor()).into_owned();
        let mut out = ta_m.transpose() * tb_m * self.model.motor.inertia;
        let ta_s = a.rows(c.screw_start(), n_dof).into_owned();
        let tb_s = b.rows(c.screw_start(), n_dof).into_owned();
        out += ta_s.transpose() * banded_mul(&self.m_s, &tb_s, SCREW_HALF_BAND);
        let ta_t = a.rows(c.table(0), 6);
        let tb_t = b.rows(c.table(0), 6);
        out += ta_t.transpose() * table_mass_matrix(&self.model) * tb_t;
        out
    }
}
