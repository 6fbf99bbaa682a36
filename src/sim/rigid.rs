//! The drive's rigid-body vectors: the physical coordinates of a rigid translation or rotation
//! of every moving part together (motor rotor, screw, table) relative to the frame, and the mass
//! products built on them. They turn a base acceleration into the load `−Tᵀ M r a` on the
//! relative coordinates and give the force and torque the drive exerts on its base (Newton's
//! second law and the angular-momentum balance of the moving parts).
//!
//! Columns `R = [T_x T_y T_z R_x R_y R_z]`: translations along, and small rotations about, the
//! drive frame's axes through its origin (the thrust bearing on the screw axis). A screw node at
//! `x` moves by `u = t + ω × (x, 0, 0)` and turns by `ω` ([`crate::screw::rigid_basis`]); the
//! table frame (nut centre at `x_t`) likewise; the motor rotor turns with `ω_x` (it is on the
//! axis; its translation mass is not part of the drive model).

use crate::linear::{LinearDrive, LinearSystem};
use crate::screw::rigid_basis;
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

/// Rigid-body vectors and mass products at one basis.
#[derive(Debug, Clone)]
pub(super) struct RigidVectors {
    /// `R` in physical coordinates at the basis position (table rows at `x_s`).
    r6: DMatrix<f64>,
    x_s: f64,
    /// `Tᵀ M R` without the table's part.
    mr6_sm: DMatrix<f64>,
    /// `T_tᵀ M_t` (table rows of `T`, table mass matrix).
    tmt: DMatrix<f64>,
    /// `Rᵀ M R` without the table's part.
    m66_sm: Matrix6<f64>,
    /// The table's 6×6 mass matrix (with payload).
    m_t: Matrix6<f64>,
    /// Translation columns of `Tᵀ M R` (they do not depend on the table position).
    pub mr_trans: DMatrix<f64>,
    /// Rows of `T` at the six table coordinates.
    pub t_table: DMatrix<f64>,
    /// The row of `T` at the motor angle, as a column (contiguous).
    pub t_motor: DVector<f64>,
    /// The row of `T` at the screw angle at the thrust bearing, as a column.
    pub t_screw: DVector<f64>,
    table0: usize,
}

/// Rows of `R` at the table's six coordinates with the nut centre at `x` [m].
#[must_use]
pub(super) fn table_r6(x: f64) -> Matrix6<f64> {
    let mut r = Matrix6::identity();
    r[(1, 5)] = x; // u_y = ω_z x
    r[(2, 4)] = -x; // u_z = −ω_y x
    r
}

fn to_m6(m: &DMatrix<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| m[(i, j)])
}

impl RigidVectors {
    pub(super) fn new(linear: &LinearDrive, sys: &LinearSystem) -> Self {
        let c = sys.coords;
        let n_dof = linear.mesh().n_dof();
        let mut r6 = DMatrix::zeros(c.len(), 6);
        r6[(c.motor(), 3)] = 1.0;
        r6.view_mut((c.screw_start(), 0), (n_dof, 6))
            .copy_from(&rigid_basis(linear.mesh()));
        let rt = table_r6(sys.x_t);
        for i in 0..6 {
            for j in 0..6 {
                r6[(c.table(i), j)] = rt[(i, j)];
            }
        }
        let m_t = to_m6(&crate::linear::rigid_mass_matrix(
            &linear.model().table_mass(),
        ));
        let t_table = sys.t.rows(c.table(0), 6).into_owned();
        let m_t_dyn = DMatrix::from_fn(6, 6, |i, j| m_t[(i, j)]);
        let tmt = t_table.transpose() * &m_t_dyn;
        let rt_dyn = DMatrix::from_fn(6, 6, |i, j| rt[(i, j)]);
        let mr6 = linear.mass_product(&sys.t, &r6);
        let mr6_sm = &mr6 - &tmt * &rt_dyn;
        let m66 = to_m6(&linear.mass_product(&r6, &r6));
        let m66_sm = m66 - rt.transpose() * m_t * rt;
        let mr_trans = mr6.columns(0, 3).into_owned();
        RigidVectors {
            r6,
            x_s: sys.x_t,
            mr6_sm,
            tmt,
            m66_sm,
            m_t,
            mr_trans,
            t_table,
            t_motor: sys.t.row(c.motor()).transpose(),
            t_screw: sys.t.row(c.screw(0, 3)).transpose(),
            table0: c.table(0),
        }
    }

    /// `Tᵀ M R` with the nut centre at `x`.
    pub(super) fn mr6(&self, x: f64) -> DMatrix<f64> {
        let rt = table_r6(x);
        &self.mr6_sm + &self.tmt * DMatrix::from_fn(6, 6, |i, j| rt[(i, j)])
    }

    /// `Rᵀ M R` (the drive's rigid-body mass matrix about the frame origin) at `x`.
    pub(super) fn m66(&self, x: f64) -> Matrix6<f64> {
        let rt = table_r6(x);
        self.m66_sm + rt.transpose() * self.m_t * rt
    }

    /// The row of `R` at physical coordinate `i`, with the nut centre at `x`.
    pub(super) fn row6(&self, i: usize, x: f64) -> Vector6<f64> {
        if i >= self.table0 && i < self.table0 + 6 {
            return table_r6(x).row(i - self.table0).transpose();
        }
        Vector6::from_fn(|j, _| self.r6[(i, j)])
    }

    /// `R` at the basis position (for element kinematics evaluated there).
    pub(super) fn r6_at_basis(&self) -> (&DMatrix<f64>, f64) {
        (&self.r6, self.x_s)
    }
}
