//! The elastic lag of the table behind the motor side in a quasi-static rigid-body motion
//! (paper 004, Eq. 11: `x₀ = γωt + F·(γγ₁/K_N + 1/K_Z)`, the table position is the ideal one
//! less the load over the series axial and torsional stiffness).
//!
//! Write the coordinates as `q = r·s + x`, with `r` the rigid-body motion per metre of table
//! travel (`p·θ_motor = s`) and `x` the deformation with the motor angle held (`θ_motor(x) =
//! 0`). For a motion slow against the drive's modes (`ẍ`, `ẋ` negligible),
//! `K x = −M r s̈ − C r ṡ` with the motor torque as the constraint force, so the table lags the
//! motor-side position `s` by `lag = λ_a·s̈ + λ_v·ṡ`, linear in the acceleration and velocity.

use super::{Channel, LinearDrive, LinearError, LinearSystem};
use nalgebra::{DMatrix, DVector};

/// Quasi-static deformation between motor side and table at one table position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticLag {
    /// Table position \[m\].
    pub x_t: f64,
    /// Lag per motor-side acceleration `λ_a` [m per m/s² = s²]: `≈ m_table / k`.
    pub per_acceleration: f64,
    /// Lag per motor-side velocity `λ_v` [m per m/s = s]: the viscous forces to ground over `k`.
    pub per_velocity: f64,
    /// Static compliance of the table to `table.force.x` with the motor held `1/k` [m/N]:
    /// bearing, screw (axial and torsion), coupling and nut in series.
    pub compliance: f64,
}

impl ElasticLag {
    /// The lag `λ_a·a + λ_v·v` \[m\] (table behind the motor side for positive values).
    #[must_use]
    pub fn lag(&self, acceleration: f64, velocity: f64) -> f64 {
        self.per_acceleration * acceleration + self.per_velocity * velocity
    }
}

fn row(sys: &LinearSystem, name: &str) -> Result<DVector<f64>, LinearError> {
    let ch = Channel::parse(name)?;
    Ok(sys.reduce_row(&ch.row(sys)?))
}

/// Solve `K x + cᵀλ = rhs`, `c·x = value`.
fn constrained(
    sys: &LinearSystem,
    c: &DVector<f64>,
    rhs: &DVector<f64>,
    value: f64,
) -> Result<DVector<f64>, LinearError> {
    let n = sys.n_coords();
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n)).copy_from(&sys.k);
    a.view_mut((0, n), (n, 1)).copy_from(c);
    a.view_mut((n, 0), (1, n)).copy_from(&c.transpose());
    let mut b = DVector::zeros(n + 1);
    b.rows_mut(0, n).copy_from(rhs);
    b[n] = value;
    let x = a.lu().solve(&b).ok_or_else(|| LinearError::Eigen {
        x_t: sys.x_t,
        message: "the stiffness with the motor angle held is singular (a free motion besides \
                  the screw rotation)"
            .into(),
    })?;
    Ok(x.rows(0, n).into_owned())
}

impl LinearDrive {
    /// The quasi-static elastic lag of the table behind the motor side at table position
    /// `x_t` \[m\]; see the module docs.
    pub fn elastic_lag(&self, x_t: f64) -> Result<ElasticLag, LinearError> {
        let sys = self.at(x_t)?;
        let p = self.model().screw.lead_per_rad();
        let motor = row(&sys, "motor.angle")?;
        let table = row(&sys, "table.disp.x")?;
        let zero = DVector::zeros(sys.n_coords());
        let r = constrained(&sys, &motor, &zero, 1.0 / p)?;
        let lag = |rhs: DVector<f64>| constrained(&sys, &motor, &rhs, 0.0).map(|x| -table.dot(&x));
        Ok(ElasticLag {
            x_t,
            per_acceleration: lag(-(&sys.m * &r))?,
            per_velocity: lag(-(&sys.c * &r))?,
            compliance: table.dot(&constrained(
                &sys,
                &motor,
                &row(&sys, "table.force.x")?,
                0.0,
            )?),
        })
    }
}

/// The elastic lag at four table positions along a stroke (its ends and thirds), interpolated
/// linearly in between: the compliance grows with the distance from the thrust bearing.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticLagTable {
    /// The lag at each node, ascending in table position.
    pub nodes: Vec<ElasticLag>,
}

impl ElasticLagTable {
    /// The lag `λ_a(x)·a + λ_v(x)·v` \[m\] at table position `x` (held at the end nodes'
    /// values outside the stroke).
    #[must_use]
    pub fn lag(&self, x: f64, acceleration: f64, velocity: f64) -> f64 {
        let l = &self.nodes;
        let i = l
            .windows(2)
            .position(|w| x <= w[1].x_t)
            .unwrap_or(l.len() - 2);
        let (a, b) = (&l[i], &l[i + 1]);
        let w = ((x - a.x_t) / (b.x_t - a.x_t)).clamp(0.0, 1.0);
        (1.0 - w) * a.lag(acceleration, velocity) + w * b.lag(acceleration, velocity)
    }
}

impl LinearDrive {
    /// [`LinearDrive::elastic_lag`] at `from`, `to` \[m\] and the thirds in between.
    pub fn elastic_lag_table(&self, from: f64, to: f64) -> Result<ElasticLagTable, LinearError> {
        let (lo, hi) = if from <= to { (from, to) } else { (to, from) };
        let nodes = (0..=3)
            .map(|i| self.elastic_lag(lo + (hi - lo) * f64::from(i) / 3.0))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ElasticLagTable { nodes })
    }
}

#[cfg(test)]
mod tests {
    use crate::linear::{LinearDrive, LinearOptions};
    use crate::model::samples::default_drive;

    #[test]
    fn the_table_is_the_lag_at_its_nodes_and_linear_between_them() {
        let lin = LinearDrive::new(&default_drive(), &LinearOptions::default()).unwrap();
        let t = lin.elastic_lag_table(0.35, 0.05).unwrap();
        let xs: Vec<f64> = t.nodes.iter().map(|n| n.x_t).collect();
        assert_eq!(xs.len(), 4);
        assert!((xs[0] - 0.05).abs() < 1e-15 && (xs[3] - 0.35).abs() < 1e-15);
        let (a, v) = (2.0, 0.03);
        for n in &t.nodes {
            let direct = lin.elastic_lag(n.x_t).unwrap().lag(a, v);
            assert!((t.lag(n.x_t, a, v) - direct).abs() <= 1e-12 * direct.abs());
        }
        let mid = 0.5 * (xs[1] + xs[2]);
        let mean = 0.5 * (t.nodes[1].lag(a, v) + t.nodes[2].lag(a, v));
        assert!((t.lag(mid, a, v) - mean).abs() <= 1e-12 * mean.abs());
        // outside the stroke: the end nodes' values
        assert_eq!(t.lag(0.0, a, v), t.nodes[0].lag(a, v));
        assert_eq!(t.lag(1.0, a, v), t.nodes[3].lag(a, v));
    }
}
