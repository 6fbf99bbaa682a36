//! The drive's physical coordinates, shared by every element and both consumers.
//!
//! ```text
//! q = [ θ_m | screw node 0: u_x u_y u_z θ_x θ_y θ_z | node 1 … | node n−1 | table: x y z r_x r_y r_z ]
//! ```
//!
//! * `θ_m` \[rad\]: motor-rotor rotation about the screw axis.
//! * screw nodes: the Timoshenko mesh's nodal DOFs [m, rad] (see [`crate::screw`]).
//! * table [m, rad]: small translation and rotation of the table frame, whose origin is the nut
//!   centre on the screw axis, relative to its nominal pose at table position `x_t`.
//!
//! All coordinates are small motions about the operating point (the nominal table position and
//! screw angle); the time-domain plugin adds the large feed motion on top.

use nalgebra::Vector3;

/// Index layout of the physical coordinates for a screw mesh of `n_nodes` nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveCoords {
    /// Number of screw mesh nodes.
    pub n_nodes: usize,
}

/// Table coordinate names, in order.
pub const TABLE_DOF_NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

impl DriveCoords {
    /// Layout for a mesh with `n_nodes` nodes.
    #[must_use]
    pub fn new(n_nodes: usize) -> Self {
        DriveCoords { n_nodes }
    }
    /// Total number of coordinates.
    #[must_use]
    pub fn len(&self) -> usize {
        1 + 6 * self.n_nodes + 6
    }
    /// Never empty (the motor is always there).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Index of the motor angle.
    #[must_use]
    pub fn motor(&self) -> usize {
        0
    }
    /// Index of screw DOF `local` (0‥5 = u_x u_y u_z θ_x θ_y θ_z) of node `node`.
    #[must_use]
    pub fn screw(&self, node: usize, local: usize) -> usize {
        1 + 6 * node + local
    }
    /// Index of the first screw coordinate.
    #[must_use]
    pub fn screw_start(&self) -> usize {
        1
    }
    /// Index of table DOF `local` (0‥5 = x y z r_x r_y r_z).
    #[must_use]
    pub fn table(&self, local: usize) -> usize {
        1 + 6 * self.n_nodes + local
    }
}

/// A sparse row: Σ coeff·q\[index\].
pub type SparseRow = Vec<(usize, f64)>;

/// Rows mapping the table's 6 coordinates to the displacement of a table point at `r` (table
/// frame, relative to the nut centre): u = t + ψ × r (small rotations).
#[must_use]
pub fn table_point_rows(c: &DriveCoords, r: &Vector3<f64>) -> [SparseRow; 3] {
    let (tx, ty, tz, rx, ry, rz) = (
        c.table(0),
        c.table(1),
        c.table(2),
        c.table(3),
        c.table(4),
        c.table(5),
    );
    // ψ × r = (ψy rz − ψz ry, ψz rx − ψx rz, ψx ry − ψy rx)
    [
        vec![(tx, 1.0), (ry, r.z), (rz, -r.y)],
        vec![(ty, 1.0), (rz, r.x), (rx, -r.z)],
        vec![(tz, 1.0), (rx, r.y), (ry, -r.x)],
    ]
}

/// Σ_k a_k · row_k, merged.
#[must_use]
pub fn combine(rows: &[(&SparseRow, f64)]) -> SparseRow {
    let mut out: SparseRow = Vec::new();
    for (row, a) in rows {
        if *a == 0.0 {
            continue;
        }
        for &(i, v) in row.iter() {
            if let Some(e) = out.iter_mut().find(|(j, _)| *j == i) {
                e.1 += a * v;
            } else {
                out.push((i, a * v));
            }
        }
    }
    out.retain(|(_, v)| *v != 0.0);
    out
}

/// Evaluate a sparse row on a coordinate vector.
#[must_use]
pub fn dot(row: &SparseRow, q: &[f64]) -> f64 {
    row.iter().map(|&(i, a)| a * q[i]).sum()
}
