//! Linear guideway carriages (paper 000 §3.2, Eq. 1).
//!
//! Each of the `n` carriages at position `r_c` in the table frame is a lateral (y) and a
//! vertical (z) spring from the table point `u_c = t + ψ × r_c` to the frame, with the table's
//! totals shared equally (`k_y/n`, `k_z/n`). Their layout gives the table's rocking stiffness:
//! for four carriages at (±a, ±b, h) this is Eq. 1 of paper 000 (`T = 2L²k α` …), e.g. about x:
//! `Σ k_z b² + k_y h²`. A viscous damper on the table's x motion models the guide's drag.
//!
//! With `guideway-compliance` off the table is ideally guided: the linear model removes its
//! y, z and rotation coordinates, and only the x damper remains.

use super::{Context, Element, Tangent};
use crate::coords::{table_point_rows, SparseRow};
use crate::model::{Effect, GuidewaySpec};
use crate::screw::ScrewError;
use nalgebra::{DMatrix, DVector, Vector3};

/// Guideway carriages plus the axial drag of the guide.
#[derive(Debug, Clone, PartialEq)]
pub struct Guideway {
    /// Carriage positions in the table frame \[m\].
    pub carriages: Vec<Vector3<f64>>,
    /// Lateral stiffness per carriage [N/m].
    pub k_lateral: f64,
    /// Vertical stiffness per carriage [N/m].
    pub k_vertical: f64,
    /// Lateral damping per carriage [N·s/m].
    pub c_lateral: f64,
    /// Vertical damping per carriage [N·s/m].
    pub c_vertical: f64,
    /// Axial damping of the table [N·s/m].
    pub c_axial: f64,
    /// Whether the carriage springs are present (`guideway-compliance`).
    pub compliant: bool,
}

impl Guideway {
    /// From the model's spec.
    #[must_use]
    pub fn from_spec(g: &GuidewaySpec, compliant: bool) -> Self {
        let n = g.carriages.len() as f64;
        Guideway {
            carriages: g.carriages.iter().map(|c| c.position).collect(),
            k_lateral: g.lateral_stiffness / n,
            k_vertical: g.vertical_stiffness / n,
            c_lateral: g.lateral_damping / n,
            c_vertical: g.vertical_damping / n,
            c_axial: g.axial_damping,
            compliant,
        }
    }

    fn diag(&self) -> (Vec<f64>, Vec<f64>) {
        let mut k = vec![0.0];
        let mut c = vec![self.c_axial];
        if self.compliant {
            for _ in &self.carriages {
                k.extend([self.k_lateral, self.k_vertical]);
                c.extend([self.c_lateral, self.c_vertical]);
            }
        }
        (k, c)
    }
}

impl Element for Guideway {
    fn name(&self) -> &str {
        "guideway"
    }
    fn moves_with_table(&self) -> bool {
        true
    }
    fn effect(&self) -> Effect {
        Effect::GuidewayCompliance
    }
    fn n_local(&self) -> usize {
        1 + if self.compliant {
            2 * self.carriages.len()
        } else {
            0
        }
    }
    /// `d = [t_x, u_y(c_1), u_z(c_1), u_y(c_2), …]`.
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let mut rows = vec![vec![(ctx.coords.table(0), 1.0)]];
        if self.compliant {
            for r in &self.carriages {
                let [_, y, z] = table_point_rows(&ctx.coords, r);
                rows.push(y);
                rows.push(z);
            }
        }
        Ok(rows)
    }
    fn force(&self, d: &[f64], v: &[f64]) -> Vec<f64> {
        let (k, c) = self.diag();
        (0..k.len()).map(|i| k[i] * d[i] + c[i] * v[i]).collect()
    }
    fn tangent(&self, _d: &[f64], _v: &[f64]) -> Tangent {
        let (k, c) = self.diag();
        Tangent {
            k: DMatrix::from_diagonal(&DVector::from_vec(k)),
            c: DMatrix::from_diagonal(&DVector::from_vec(c)),
        }
    }
    fn potential(&self, d: &[f64]) -> Option<f64> {
        let (k, _) = self.diag();
        Some(0.5 * k.iter().zip(d).map(|(k, d)| k * d * d).sum::<f64>())
    }
}
