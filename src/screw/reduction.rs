//! Modal reduction of the screw that stays accurate wherever the nut is.
//!
//! **Method: Craig–Bampton with the bearing nodes as boundary, plus residual attachment vectors
//! for the loads of the moving interface.** The basis at a nut position is
//!
//! ```text
//! T = [ Ψ_c  Φ_i  Ψ_a(x_t) ]
//! ```
//!
//! * `Ψ_c`: static constraint modes of the boundary DOFs (all six DOFs of each bearing node):
//!   `[I; −K_ii⁻¹ K_ib]` (Craig & Bampton, AIAA J. 6(7), 1968). They hold the rigid-body motions.
//! * `Φ_i`: the lowest `modes` fixed-interface normal modes (`K_ii φ = ω² M_ii φ`).
//! * `Ψ_a`: for every load pattern `f_j` the interface applies to the screw at the current nut
//!   position (one per ball contact, through the beam's own shape functions), the
//!   fixed-interface static response `K_ii⁻¹ f_j`, M-orthogonalised against `Φ_i` and each
//!   other (residual attachment modes, MacNeal 1971 / Rubin 1975 with the attachment points
//!   moving).
//!
//! `Ψ_c` and `Ψ_a` together make the basis **statically exact** for any combination of bearing
//! and interface loads, at any nut position, whatever the number of modes: the classic pitfall
//! (a Craig–Bampton basis with only the bearing ends as interface gets 4EA/L at a
//! mid-span nut wrong by 10–20 % with 16–64 modes) cannot occur. `Φ_i` then supplies the
//! dynamics. Everything but `Ψ_a` is computed once; `Ψ_a` costs one solve with the
//! pre-factored `K_ii` per load pattern.

use crate::linalg::{banded_mul, generalized_symmetric_eigen, EigenError, SCREW_HALF_BAND};
use nalgebra::{Cholesky, DMatrix, Dyn};

use super::ScrewMesh;

/// Why a reduction cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum ReductionError {
    /// A boundary node index is out of range.
    #[error("screw reduction: boundary node {node} does not exist (the mesh has {n_nodes} nodes)")]
    BadBoundary {
        /// The node.
        node: usize,
        /// Nodes in the mesh.
        n_nodes: usize,
    },
    /// More modes asked than interior DOFs.
    #[error("screw reduction: {asked} fixed-interface modes asked, but the interior has only {available} DOFs; use fewer modes or more elements")]
    TooManyModes {
        /// Modes asked.
        asked: usize,
        /// Interior DOFs.
        available: usize,
    },
    /// The interior stiffness is singular (no boundary node fixes the rigid-body motions).
    #[error("screw reduction: the interior stiffness is singular; the boundary must include at least one node")]
    Singular,
    /// The eigen-solver failed.
    #[error("screw reduction: {0}")]
    Eigen(#[from] EigenError),
}

/// The position-independent part of the reduced screw.
#[derive(Debug, Clone)]
pub struct ScrewReduction {
    n_dof: usize,
    boundary: Vec<usize>,
    interior: Vec<usize>,
    k_ii: Cholesky<f64, Dyn>,
    m_ii: DMatrix<f64>,
    /// `[Ψ_c Φ_i]`, `n_dof × (n_b + modes)`.
    t0: DMatrix<f64>,
    /// Fixed-interface modes on the interior DOFs (M_ii-orthonormal), `n_i × modes`.
    phi_i: DMatrix<f64>,
    /// `M_ii Φ_i`, for the M-orthogonalisation of attachment vectors.
    m_phi_i: DMatrix<f64>,
    /// Fixed-interface natural frequencies [Hz].
    fixed_interface_hz: Vec<f64>,
}

impl ScrewReduction {
    /// Build from the mesh matrices, with all six DOFs of `boundary_nodes` as boundary and
    /// `modes` fixed-interface modes.
    pub fn try_new(
        mesh: &ScrewMesh,
        k: &DMatrix<f64>,
        m: &DMatrix<f64>,
        boundary_nodes: &[usize],
        modes: usize,
    ) -> Result<Self, ReductionError> {
        let mut dofs = Vec::new();
        for &b in boundary_nodes {
            if b >= mesh.n_nodes() {
                return Err(ReductionError::BadBoundary {
                    node: b,
                    n_nodes: mesh.n_nodes(),
                });
            }
            dofs.extend((0..6).map(|l| ScrewMesh::dof(b, l)));
        }
        Self::try_with_dofs(mesh, k, m, &dofs, modes)
    }

    /// Build with the given global DOFs as boundary (e.g. only the DOFs the bearings and the
    /// coupling act on) and `modes` fixed-interface modes. The boundary must hold the screw's
    /// rigid-body motions (otherwise `K_ii` is singular).
    pub fn try_with_dofs(
        mesh: &ScrewMesh,
        k: &DMatrix<f64>,
        m: &DMatrix<f64>,
        boundary_dofs: &[usize],
        modes: usize,
    ) -> Result<Self, ReductionError> {
        let n = mesh.n_dof();
        let mut boundary = boundary_dofs.to_vec();
        if let Some(&bad) = boundary.iter().find(|&&d| d >= n) {
            return Err(ReductionError::BadBoundary {
                node: bad / 6,
                n_nodes: mesh.n_nodes(),
            });
        }
        boundary.sort_unstable();
        boundary.dedup();
        if boundary.is_empty() {
            return Err(ReductionError::Singular);
        }
        let interior: Vec<usize> = (0..n)
            .filter(|i| boundary.binary_search(i).is_err())
            .collect();
        if modes > interior.len() {
            return Err(ReductionError::TooManyModes {
                asked: modes,
                available: interior.len(),
            });
        }
        let sub = |a: &DMatrix<f64>, r: &[usize], c: &[usize]| {
            DMatrix::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
        };
        let k_ii_m = sub(k, &interior, &interior);
        let m_ii = sub(m, &interior, &interior);
        let k_ib = sub(k, &interior, &boundary);
        let k_ii = Cholesky::new(k_ii_m.clone()).ok_or(ReductionError::Singular)?;
        let nb = boundary.len();
        let mut t0 = DMatrix::zeros(n, nb + modes);
        // constraint modes
        let psi = -k_ii.solve(&k_ib);
        for (j, &b) in boundary.iter().enumerate() {
            t0[(b, j)] = 1.0;
            for (i, &ii) in interior.iter().enumerate() {
                t0[(ii, j)] = psi[(i, j)];
            }
        }
        // fixed-interface modes
        let e = generalized_symmetric_eigen(&k_ii_m, &m_ii, 0.0)?;
        let phi_i = e.eigenvectors.columns(0, modes).into_owned();
        for j in 0..modes {
            for (i, &ii) in interior.iter().enumerate() {
                t0[(ii, nb + j)] = phi_i[(i, j)];
            }
        }
        let fixed_interface_hz = (0..modes).map(|j| e.freq_hz(j)).collect();
        let m_phi_i = &m_ii * &phi_i;
        Ok(ScrewReduction {
            n_dof: n,
            boundary,
            interior,
            k_ii,
            m_ii,
            t0,
            phi_i,
            m_phi_i,
            fixed_interface_hz,
        })
    }

    /// Global DOFs of the boundary (sorted).
    #[must_use]
    pub fn boundary_dofs(&self) -> &[usize] {
        &self.boundary
    }

    /// Frequencies of the retained fixed-interface modes \[Hz\].
    #[must_use]
    pub fn fixed_interface_hz(&self) -> &[f64] {
        &self.fixed_interface_hz
    }

    /// Number of fixed-interface modes kept.
    #[must_use]
    pub fn n_modes(&self) -> usize {
        self.phi_i.ncols()
    }

    /// The basis `[Ψ_c Φ_i Ψ_a]` for the load patterns `loads` (columns, `n_dof` rows; their
    /// boundary entries are ignored). Attachment vectors that add nothing new (relative
    /// M-norm below 1e-8 after orthogonalisation) are dropped.
    #[must_use]
    pub fn basis(&self, loads: &DMatrix<f64>) -> DMatrix<f64> {
        let ni = self.interior.len();
        // attachment vectors v and their M_ii·v
        let mut att: Vec<(nalgebra::DVector<f64>, nalgebra::DVector<f64>)> = Vec::new();
        for c in 0..loads.ncols() {
            let f = nalgebra::DVector::from_fn(ni, |i, _| loads[(self.interior[i], c)]);
            if f.amax() == 0.0 {
                continue;
            }
            let mut v = self.k_ii.solve(&f);
            let mut mv = band_mv(&self.m_ii, &v);
            let norm0 = v.dot(&mv).sqrt();
            // modified Gram–Schmidt in the M_ii inner product, twice for stability
            for _ in 0..2 {
                let a = self.m_phi_i.transpose() * &v;
                v -= &self.phi_i * &a;
                for (u, mu) in &att {
                    let a = mu.dot(&v);
                    v.axpy(-a, u, 1.0);
                }
            }
            mv = band_mv(&self.m_ii, &v);
            let norm = v.dot(&mv).sqrt();
            if norm > 1e-8 * norm0 {
                att.push((v / norm, mv / norm));
            }
        }
        let n0 = self.t0.ncols();
        let mut t = DMatrix::zeros(self.n_dof, n0 + att.len());
        t.columns_mut(0, n0).copy_from(&self.t0);
        for (j, (v, _)) in att.iter().enumerate() {
            for (i, &ii) in self.interior.iter().enumerate() {
                t[(ii, n0 + j)] = v[i];
            }
        }
        t
    }
}

fn band_mv(a: &DMatrix<f64>, v: &nalgebra::DVector<f64>) -> nalgebra::DVector<f64> {
    let vm = DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    nalgebra::DVector::from_column_slice(banded_mul(a, &vm, SCREW_HALF_BAND).as_slice())
}

/// Rigid-body basis of the screw (6 columns: translations x, y, z and rotations about x, y, z
/// through x = 0), used when `screw-flexibility` is off.
#[must_use]
pub fn rigid_basis(mesh: &ScrewMesh) -> DMatrix<f64> {
    let mut t = DMatrix::zeros(mesh.n_dof(), 6);
    for (node, &x) in mesh.node_x().iter().enumerate() {
        let d = |l| ScrewMesh::dof(node, l);
        t[(d(0), 0)] = 1.0;
        t[(d(1), 1)] = 1.0;
        t[(d(2), 2)] = 1.0;
        t[(d(3), 3)] = 1.0;
        // rotation θ_y about the thrust bearing: u_z = −θ_y·x; θ_z: u_y = +θ_z·x
        t[(d(4), 4)] = 1.0;
        t[(d(2), 4)] = -x;
        t[(d(5), 5)] = 1.0;
        t[(d(1), 5)] = x;
    }
    t
}
