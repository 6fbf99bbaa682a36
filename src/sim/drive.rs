//! [`FeedDrive`]: the time-domain drive (see the module docs of [`crate::sim`]).

use super::newmark::Newmark;
use super::rigid::RigidVectors;
use super::wrench::Wrench;
use crate::coords::SparseRow;
use crate::elements::{Context, ElementHandle};
use crate::linalg::matvec::{dot, gemv, gemv_slices};
use crate::linear::{
    Channel, LinearDrive, LinearError, LinearOptions, LinearSystem, ScrewBasisKind,
};
use crate::model::{DriveModel, MassProperties};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use std::collections::BTreeMap;

/// Options of the time-domain drive.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// Screw basis (default: reduced).
    pub basis: ScrewBasisKind,
    /// Table travel after which the reduced basis is rebuilt at the new nut position \[m\]
    /// (default: 1 mm).
    pub rebase_distance: f64,
    /// Largest allowed energy-balance error, relative to the energy put in (default: 1e-6).
    /// Checked every step while every element has a potential; a larger error ends the run.
    pub energy_tolerance: f64,
    /// Newton iterations per step for nonlinear elements (default: 20).
    pub max_iterations: usize,
    /// How far the nut centre may go beyond the ends of the travel (vibration at an end)
    /// before the run ends with an error \[m\] (default: 0.1 mm).
    pub travel_margin: f64,
    /// Gravity in the caller's world [m/s²] (default: 9.81 along −z). Its component along the
    /// screw axis loads the moving parts (table with payload, screw) with their weight along
    /// the axis, which the motor must hold ([`FeedDrive::gravity_along_axis`],
    /// [`crate::sim`] § Gravity); across the axis the deflections are taken from the static
    /// equilibrium under the weight of the modelled masses. It also enters the contact feedback
    /// through [`SimOptions::compensate_payload`]; a body resting on the table brings its
    /// weight through the contact feedback.
    pub gravity: Vector3<f64>,
    /// The model's payload (`payload-mass`) is the body (or bodies) of the caller's world
    /// resting on the table (default: false). Its rigid inertia is then already integrated by
    /// the drive, so the contact feedback adds the touching bodies' `m (a − g)` to the contact
    /// load and feeds back only the remainder (see [`FeedDrive::read_contacts`]).
    pub compensate_payload: bool,
    /// Steps between two checks of the energy balance on a drive without nonlinear elements
    /// (default: 8; nonlinear elements: every step). The balance is cumulative, so a violation
    /// ends the run at the next check; the energy terms are exact at any call of
    /// [`FeedDrive::energy`].
    pub energy_check_interval: usize,
    /// Largest uncompensated mass on the table, as a fraction of the model's table mass, that
    /// the lagged contact feedback accepts before it ends the run with
    /// [`SimError::AddedMass`] (default: 0.5; see [`FeedDrive::read_contacts`]).
    pub added_mass_limit: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            basis: ScrewBasisKind::Reduced,
            rebase_distance: 1e-3,
            energy_tolerance: 1e-6,
            max_iterations: 20,
            travel_margin: 1e-4,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            compensate_payload: false,
            energy_check_interval: 8,
            added_mass_limit: 0.5,
        }
    }
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// Building the model failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The step is not usable.
    #[error("time step {dt} s: expected a finite step > 0")]
    BadStep {
        /// The step.
        dt: f64,
    },
    /// The state became NaN or infinite.
    #[error("t = {t} s: the drive's state is not finite (NaN or inf) after the step")]
    NonFinite {
        /// Time.
        t: f64,
    },
    /// The energy balance broke (energy created by the integration).
    #[error("t = {t} s: energy balance error {error:e} J exceeds {tolerance:e} of the energy put in ({input:e} J): the run is unstable or an element's force and potential disagree")]
    EnergyImbalance {
        /// Time.
        t: f64,
        /// Balance error \[J\].
        error: f64,
        /// Relative tolerance.
        tolerance: f64,
        /// Energy put in \[J\].
        input: f64,
    },
    /// Newton iterations did not converge.
    #[error("t = {t} s: the nonlinear step did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// Time.
        t: f64,
        /// Iterations.
        iterations: usize,
        /// Last relative residual.
        residual: f64,
    },
    /// A Rapier body of the drive is missing.
    #[error("Rapier: no body for link `{0}` in the handles")]
    MissingBody(String),
    /// A call needs the drive attached to a Rapier world first.
    #[error("{0}: the drive is not attached to a Rapier world (call attach_to_rapier first)")]
    NotAttached(&'static str),
    /// A load or base motion given to the drive is not finite.
    #[error("{what}: value {value:?} is not finite")]
    BadLoad {
        /// Which load.
        what: &'static str,
        /// The value.
        value: String,
    },
    /// The lagged contact feedback would be unstable: too much mass rides on the table
    /// without being in the model.
    #[error("t = {t} s: {mass:.3} kg of dynamic bodies touch the table, {compensated:.3} kg of it compensated as the model's payload: the uncompensated {uncompensated:.3} kg exceeds {limit} of the table's {table_mass:.3} kg, and the one-step-lagged contact force would be unstable (explicit added mass). Put the resting body into the model as payload (payload-mass) and set SimOptions::compensate_payload")]
    AddedMass {
        /// Time.
        t: f64,
        /// Mass of the dynamic bodies touching the table \[kg\].
        mass: f64,
        /// Mass compensated (the model's payload) \[kg\].
        compensated: f64,
        /// |mass − compensated| \[kg\].
        uncompensated: f64,
        /// The limit (fraction of the table mass).
        limit: f64,
        /// The model's table mass \[kg\].
        table_mass: f64,
    },
    /// The pipeline step differs from the drive's step (dynamic coupling: the drive sets the
    /// velocities that carry its bodies over exactly its own step).
    #[error("Rapier step {rapier_dt} s differs from the drive's step {drive_dt} s: with the dynamic coupling both must be the same")]
    StepMismatch {
        /// The drive's last step \[s\].
        drive_dt: f64,
        /// The step given for the pipeline \[s\].
        rapier_dt: f64,
    },
    /// The drive cannot be coupled to Rapier this way.
    #[error("Rapier coupling: {0}")]
    Coupling(String),
    /// The reduced mass matrix at a table position is singular.
    #[error("the reduced mass matrix at table position {x_t} m is singular")]
    SingularMass {
        /// Table position \[m\].
        x_t: f64,
    },
}

/// Energy bookkeeping \[J\] (paper 002: energy input, dissipated, kinetic, potential).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyReport {
    /// Kinetic energy now.
    pub kinetic: f64,
    /// Potential energy now (elements with a potential and the screw).
    pub potential: f64,
    /// Work done by the inputs since the start.
    pub input_work: f64,
    /// Energy dissipated by damping since the start.
    pub dissipated: f64,
    /// Energy changed by projections onto a new basis when the nut moved.
    pub rebasing: f64,
    /// Work done on the drive's Rapier-integrated bodies by the rest of the Rapier world
    /// since the start (contacts, joints, forces added in Rapier): what their state after a
    /// pipeline step holds beyond the drive's own prediction (dynamic coupling,
    /// [`FeedDrive::attach_to_rapier_dynamic`]; zero otherwise). It is defined by that state
    /// change, so the balance cannot check what the world did (its momentum exchange is
    /// Rapier's); it checks the drive's own integration around it.
    pub world_work: f64,
}

impl EnergyReport {
    /// `T + V + D − W − P − W_world`: zero for an exact balance.
    #[must_use]
    pub fn balance_error(&self) -> f64 {
        self.kinetic + self.potential + self.dissipated
            - self.input_work
            - self.rebasing
            - self.world_work
    }
}

/// An input channel and its value, with its row in the current basis.
#[derive(Debug, Clone)]
pub(super) struct Input {
    pub ch: Channel,
    pub value: f64,
    /// Physical row (the generalised force of a unit load is its transpose).
    pub phys: SparseRow,
    /// Reduced row `Tᵀ phys`.
    pub row: DVector<f64>,
}

/// Preallocated vectors of the step (no allocation on the linear fast path).
#[derive(Debug, Clone)]
struct Buffers {
    f1: DVector<f64>,
    q1: DVector<f64>,
    v1: DVector<f64>,
    a1: DVector<f64>,
    r: DVector<f64>,
    tmp: DVector<f64>,
}

impl Buffers {
    fn new(n: usize) -> Self {
        let z = DVector::zeros(n);
        Buffers {
            f1: z.clone(),
            q1: z.clone(),
            v1: z.clone(),
            a1: z.clone(),
            r: z.clone(),
            tmp: z,
        }
    }
}

/// The drive advanced in time; see [`crate::sim`].
pub struct FeedDrive {
    pub(super) linear: LinearDrive,
    pub(super) sys: LinearSystem,
    integ: Newmark,
    pub(super) x0: f64,
    h: f64,
    pub(super) q: DVector<f64>,
    pub(super) v: DVector<f64>,
    pub(super) a: DVector<f64>,
    /// Linear part of the internal force, `f = K_lin q + C_lin q̇`: the screw and every linear
    /// element (their force law is their tangent).
    k_lin: DMatrix<f64>,
    c_lin: DMatrix<f64>,
    /// Conservative part of `k_lin` (for the potential energy).
    k_lin_pot: DMatrix<f64>,
    /// `A⁻¹ K_lin` and `A⁻¹ C_lin` (`A`: the iteration matrix) for the linear fast path.
    sk: DMatrix<f64>,
    sc: DMatrix<f64>,
    /// Indices of the nonlinear elements (force law called every iteration).
    nonlinear: Vec<usize>,
    /// Nonlinear elements' local forces at the end of the last step (parallel to `nonlinear`).
    nl_prev: Vec<Vec<f64>>,
    /// Work done on the nonlinear elements since the start (trapezoidal, as the scheme).
    nl_work: f64,
    /// Energy dissipated by the linear dampers since the start.
    lin_dissipated: f64,
    pub(super) inputs: BTreeMap<String, Input>,
    f_ext: DVector<f64>,
    buf: Buffers,
    energy: EnergyReport,
    conservative: bool,
    time: f64,
    pub(super) opts: SimOptions,
    pub(super) rigid: RigidVectors,
    /// Base acceleration in the drive frame [m/s²] (reached at the end of the next step).
    pub(super) base_accel: Vector3<f64>,
    /// Gravity along the screw axis in the drive frame [m/s²] ([`super::gravity`]).
    pub(super) gravity_axial: f64,
    /// Table loads from the caller (drive frame, about the nut centre: `table.force.*`,
    /// `table.torque.*`), reached at the end of the next step.
    pub(super) table_load: Vector6<f64>,
    /// Contact load on the table from the last [`FeedDrive::read_contacts`] (drive frame,
    /// about the nut centre, payload-compensated).
    pub(super) contact_load: Vector6<f64>,
    /// Load of the bodies hanging on the table by joints from the last
    /// [`FeedDrive::read_joint_loads`] (drive frame, about the nut centre; kinematic coupling).
    pub(super) joint_load: Vector6<f64>,
    /// Physical motor angle, screw angle at the thrust bearing, table coordinates now.
    pub(super) motor_angle: f64,
    pub(super) screw_angle: f64,
    pub(super) table6: Vector6<f64>,
    pub(super) rapier: Option<super::embed::RapierLink>,
    /// Floor of the force scale of the Newton residual: 1e-9 m times the largest diagonal
    /// stiffness [N].
    force_floor: f64,
    /// Steps since the last energy check.
    since_check: usize,
    /// Linear steps since the equilibrium was last restored (see [`FeedDrive::step`]).
    since_refresh: usize,
    /// Steps taken since the start.
    pub(super) steps: u64,
    /// `M⁻¹` of the current basis (the equilibrium acceleration after the Rapier world moved
    /// the drive's bodies, dynamic coupling).
    m_inv: DMatrix<f64>,
    /// `M⁻¹ K_lin` and `M⁻¹ C_lin` (linear drives: the acceleration change of a body jump).
    mk: DMatrix<f64>,
    mc: DMatrix<f64>,
    /// The reduced coordinates that are a body's own physical coordinate (motor angle, table
    /// coordinates): the ones Rapier integrates with the dynamic coupling.
    pub(super) body_cols: BodyColumns,
}

/// Reduced coordinates equal to one physical coordinate of a rigid body (an identity column of
/// `T`): the motor angle (with `coupling-compliance`) and the table's coordinates (all six with
/// `guideway-compliance`, else the axial one).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct BodyColumns {
    pub motor: Option<usize>,
    pub table: [Option<usize>; 6],
}

impl BodyColumns {
    fn of(sys: &LinearSystem) -> Self {
        let t = &sys.t;
        let identity = |p: usize| -> Option<usize> {
            let row = t.row(p);
            let (c, &v) = row
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
            let alone_in_row = row.iter().enumerate().all(|(j, x)| j == c || *x == 0.0);
            let alone_in_col = t
                .column(c)
                .iter()
                .enumerate()
                .all(|(i, x)| i == p || *x == 0.0);
            (v == 1.0 && alone_in_row && alone_in_col).then_some(c)
        };
        let c = sys.coords;
        BodyColumns {
            motor: identity(c.motor()),
            table: std::array::from_fn(|i| identity(c.table(i))),
        }
    }
}

/// Column `c` of a matrix with `n` rows, as a slice (column-major storage).
fn col(m: &DMatrix<f64>, c: usize, n: usize) -> &[f64] {
    &m.as_slice()[c * n..(c + 1) * n]
}

/// Whether every entry is finite (no NaN, no ±inf). A fold without early exit, which the
/// compiler vectorises (the step's state is finite in all but the failing step).
fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// Linear steps between two refreshes of the equilibrium residual on the fast path.
const EQUILIBRIUM_REFRESH: usize = 8;

impl std::fmt::Debug for FeedDrive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FeedDrive")
            .field("time", &self.time)
            .field("table_position", &self.table_position())
            .field("coordinates", &self.q.len())
            .finish()
    }
}

impl FeedDrive {
    /// The drive at rest with the table at `x_t0` \[m\].
    pub fn new(model: &DriveModel, x_t0: f64, opts: &SimOptions) -> Result<Self, SimError> {
        let linear = LinearDrive::new(model, &LinearOptions { basis: opts.basis })?;
        let sys = linear.at(x_t0)?;
        let n = sys.n_coords();
        let h = 1e-5;
        // iteration matrix from the tangents at rest (all elements, as the linear model)
        let integ = Newmark::new(&sys.m, &sys.c, &sys.k, h).ok_or(SimError::BadStep { dt: h })?;
        let conservative = linear
            .elements()
            .iter()
            .all(|e| e.potential(&vec![0.0; e.n_local()]).is_some());
        let (k_lin, c_lin, k_lin_pot, nonlinear) = Self::linear_part(&linear, &sys);
        let nl_prev = nonlinear
            .iter()
            .map(|&i| {
                let e = linear
                    .elements()
                    .get(ElementHandle(i))
                    .expect("index from the same set");
                let z = vec![0.0; e.n_local()];
                e.force(&z, &z)
            })
            .collect();
        let rigid = RigidVectors::new(&linear, &sys);
        let mut d = FeedDrive {
            nl_prev,
            nl_work: 0.0,
            lin_dissipated: 0.0,
            k_lin,
            c_lin,
            k_lin_pot,
            sk: DMatrix::zeros(0, 0),
            sc: DMatrix::zeros(0, 0),
            nonlinear,
            linear,
            sys,
            integ,
            x0: x_t0,
            h,
            q: DVector::zeros(n),
            v: DVector::zeros(n),
            a: DVector::zeros(n),
            inputs: BTreeMap::new(),
            f_ext: DVector::zeros(n),
            buf: Buffers::new(n),
            energy: EnergyReport::default(),
            conservative,
            time: 0.0,
            opts: opts.clone(),
            rigid,
            base_accel: Vector3::zeros(),
            gravity_axial: 0.0,
            table_load: Vector6::zeros(),
            contact_load: Vector6::zeros(),
            joint_load: Vector6::zeros(),
            motor_angle: 0.0,
            screw_angle: 0.0,
            table6: Vector6::zeros(),
            rapier: None,
            force_floor: 0.0,
            since_check: 0,
            since_refresh: 0,
            steps: 0,
            m_inv: DMatrix::zeros(0, 0),
            mk: DMatrix::zeros(0, 0),
            mc: DMatrix::zeros(0, 0),
            body_cols: BodyColumns::default(),
        };
        d.m_inv = Self::mass_inverse(&d.sys)?;
        d.body_cols = BodyColumns::of(&d.sys);
        d.force_floor = 1e-9 * d.sys.k.diagonal().amax();
        d.step_matrices();
        d.update_physical();
        d.update_gravity();
        Ok(d)
    }

    fn mass_inverse(sys: &LinearSystem) -> Result<DMatrix<f64>, SimError> {
        sys.m
            .clone()
            .try_inverse()
            .ok_or(SimError::SingularMass { x_t: sys.x_t })
    }

    /// `A⁻¹ K_lin`, `A⁻¹ C_lin` for the current iteration matrix, `M⁻¹ K_lin`, `M⁻¹ C_lin`
    /// (linear drives only).
    fn step_matrices(&mut self) {
        if self.nonlinear.is_empty() {
            self.sk = self.integ.inverse() * &self.k_lin;
            self.sc = self.integ.inverse() * &self.c_lin;
            if self.m_inv.nrows() == self.k_lin.nrows() {
                self.mk = &self.m_inv * &self.k_lin;
                self.mc = &self.m_inv * &self.c_lin;
            }
        }
    }

    /// `K_lin`, `C_lin` (screw + linear elements, from their tangents), the conservative part
    /// of `K_lin`, and the indices of the nonlinear elements.
    fn linear_part(
        linear: &LinearDrive,
        sys: &LinearSystem,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, Vec<usize>) {
        let beta = linear.model().screw.structural_damping_s;
        let mut k = sys.k_screw.clone();
        let mut c = &sys.k_screw * beta;
        let mut k_pot = k.clone();
        let mut nonlinear = Vec::new();
        for (i, (e, b)) in linear.elements().iter().zip(&sys.element_b).enumerate() {
            if !e.is_linear() {
                nonlinear.push(i);
                continue;
            }
            let z = vec![0.0; e.n_local()];
            let t = e.tangent(&z, &z);
            let kb = b.transpose() * &t.k * b;
            if e.potential(&z).is_some() {
                k_pot += &kb;
            }
            k += kb;
            c += b.transpose() * &t.c * b;
        }
        (k, c, k_pot, nonlinear)
    }

    fn element(&self, i: usize) -> &dyn crate::elements::Element {
        self.linear
            .elements()
            .get(ElementHandle(i))
            .expect("element index from the same set")
    }

    /// Internal force `f(q, q̇)`: the linear part, plus every nonlinear element's force law
    /// through its kinematics.
    fn internal(&self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        let mut f = &self.k_lin * q + &self.c_lin * v;
        for &i in &self.nonlinear {
            let b = &self.sys.element_b[i];
            let d = b * q;
            let dv = b * v;
            let fe = self.element(i).force(d.as_slice(), dv.as_slice());
            f.gemv_tr(1.0, b, &DVector::from_vec(fe), 1.0);
        }
        f
    }

    /// Potential energy at `q`; `kq` is a scratch vector.
    fn potential(&self, q: &DVector<f64>, kq: &mut DVector<f64>) -> f64 {
        gemv(kq, 1.0, &self.k_lin_pot, q, 0.0);
        let mut p = 0.5 * q.dot(kq);
        for &i in &self.nonlinear {
            let d = &self.sys.element_b[i] * q;
            p += self.element(i).potential(d.as_slice()).unwrap_or(0.0);
        }
        p
    }

    /// The load vector at the end of the coming step into `f`: input channels, table loads
    /// (caller's and contacts'), and the base acceleration's inertial load with the weight
    /// along the axis, `−Tᵀ M r (a_base − g_x x̂)` ([`super::gravity`]).
    fn load_into(&self, f: &mut DVector<f64>) {
        f.fill(0.0);
        for inp in self.inputs.values() {
            if inp.value != 0.0 {
                f.axpy(inp.value, &inp.row, 1.0);
            }
        }
        let tl = self.table_load + self.contact_load + self.joint_load;
        if tl.iter().any(|x| *x != 0.0) {
            f.gemv_tr(
                1.0,
                &self.rigid.t_table,
                &DVector::from_column_slice(tl.as_slice()),
                1.0,
            );
        }
        let a_eff = self.effective_base_acceleration();
        if a_eff != Vector3::zeros() {
            gemv_slices(
                f.as_mut_slice(),
                -1.0,
                &self.rigid.mr_trans,
                a_eff.as_slice(),
                1.0,
            );
        }
    }

    fn input_rows(&self, ch: &Channel) -> Result<(SparseRow, DVector<f64>), SimError> {
        let phys = ch.row(&self.sys).map_err(LinearError::from)?;
        let row = self.sys.reduce_row(&phys);
        Ok((phys, row))
    }

    /// Set the value of an input channel (`motor.torque` [N·m], `table.force.x` \[N\], …).
    ///
    /// Inputs are piecewise linear in time: the value set before a [`FeedDrive::step`] is
    /// reached at the end of that step, starting from the value of the end of the previous step
    /// (zero at the start: the drive begins at rest, unloaded). It stays until changed.
    pub fn set_input(&mut self, channel: &str, value: f64) -> Result<(), SimError> {
        if let Some(inp) = self.inputs.get_mut(channel) {
            if !value.is_finite() {
                return Err(LinearError::Channel(crate::linear::ChannelError {
                    name: channel.to_string(),
                    problem: format!("value {value} is not finite"),
                })
                .into());
            }
            inp.value = value;
            return Ok(());
        }
        let ch = Channel::parse(channel).map_err(LinearError::from)?;
        if !ch.is_input() {
            return Err(LinearError::Channel(crate::linear::ChannelError {
                name: channel.to_string(),
                problem: "is not an input (force or torque) channel".into(),
            })
            .into());
        }
        if !value.is_finite() {
            return Err(LinearError::Channel(crate::linear::ChannelError {
                name: channel.to_string(),
                problem: format!("value {value} is not finite"),
            })
            .into());
        }
        let (phys, row) = self.input_rows(&ch)?;
        self.inputs.insert(
            channel.to_string(),
            Input {
                ch,
                value,
                phys,
                row,
            },
        );
        Ok(())
    }

    /// Value of an output channel now (SI; displacements from the start of the run, relative
    /// to the drive's frame).
    pub fn output(&self, channel: &str) -> Result<f64, SimError> {
        let ch = Channel::parse(channel).map_err(LinearError::from)?;
        let row = ch.row(&self.sys).map_err(LinearError::from)?;
        let r = self.sys.reduce_row(&row);
        let x = match ch.order() {
            0 => &self.q,
            1 => &self.v,
            _ => &self.a,
        };
        Ok(r.dot(x))
    }

    /// Simulated time \[s\].
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Current nut-centre position \[m\].
    #[must_use]
    pub fn table_position(&self) -> f64 {
        self.x0 + self.table6[0]
    }

    /// The linear system the drive is currently integrated in (at the last basis position).
    #[must_use]
    pub fn system(&self) -> &LinearSystem {
        &self.sys
    }

    /// The linear drive (model, mesh, elements) this drive integrates.
    #[must_use]
    pub fn linear(&self) -> &LinearDrive {
        &self.linear
    }

    /// Energy bookkeeping now.
    #[must_use]
    pub fn energy(&self) -> EnergyReport {
        self.energy_at(&mut DVector::zeros(self.q.len()))
    }

    /// The energy report with kinetic, potential and dissipated energy evaluated at the
    /// current state (`tmp`: scratch of the coordinates' length).
    fn energy_at(&self, tmp: &mut DVector<f64>) -> EnergyReport {
        let mut e = self.energy;
        gemv(tmp, 1.0, &self.sys.m, &self.v, 0.0);
        e.kinetic = 0.5 * self.v.dot(tmp);
        e.potential = self.potential(&self.q, tmp);
        let v_nl = if self.nonlinear.is_empty() {
            0.0
        } else {
            gemv(tmp, 1.0, &self.k_lin_pot, &self.q, 0.0);
            e.potential - 0.5 * self.q.dot(tmp)
        };
        e.dissipated = self.lin_dissipated + (self.nl_work - v_nl);
        e
    }

    /// End the run if the balance `T + V + D − W − P` is off by more than the tolerance.
    fn check_energy(&self) -> Result<(), SimError> {
        if !self.conservative {
            return Ok(());
        }
        let e = &self.energy;
        let bal = e.balance_error();
        let scale = (e.input_work.abs() + e.world_work.abs()).max(e.kinetic + e.potential);
        // the discrete balance is exact (to round-off and the Newton tolerance of nonlinear
        // elements, whose work is booked as the scheme integrates it)
        let tol = if self.nonlinear.is_empty() {
            self.opts.energy_tolerance
        } else {
            self.opts.energy_tolerance.max(1e-6) * 100.0
        };
        let err = bal.abs();
        // written so that a NaN balance (an energy term overflowed: inf − inf) fails too
        if !(err <= tol * scale || err <= 1e-300) {
            return Err(SimError::EnergyImbalance {
                t: self.time,
                error: err,
                tolerance: tol,
                input: e.input_work,
            });
        }
        Ok(())
    }

    /// The physical motor angle, screw angle and table coordinates from the state.
    fn update_physical(&mut self) {
        self.motor_angle = dot(self.rigid.t_motor.as_slice(), self.q.as_slice());
        self.screw_angle = dot(self.rigid.t_screw.as_slice(), self.q.as_slice());
        self.table6 = self.table_rows(&self.q);
    }

    /// Advance by `dt` \[s\] (any step; the iteration matrix is refactored when it changes).
    pub fn step(&mut self, dt: f64) -> Result<(), SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::BadStep { dt });
        }
        if (dt - self.h).abs() > 1e-15 * self.h {
            self.integ = Newmark::new(&self.sys.m, &self.sys.c, &self.sys.k, dt)
                .ok_or(SimError::BadStep { dt })?;
            self.h = dt;
            self.step_matrices();
        }
        let mut buf = std::mem::replace(&mut self.buf, Buffers::new(0));
        let res = self.advance(dt, &mut buf);
        self.buf = buf;
        res?;
        self.finish_step(dt)
    }

    /// Solve the step into `buf.q1`, `buf.v1`, `buf.a1` and book its energy.
    fn advance(&mut self, dt: f64, buf: &mut Buffers) -> Result<(), SimError> {
        self.load_into(&mut buf.f1);
        if self.nonlinear.is_empty() {
            // linear: the step's equation `M q̈₊ + K q₊ + C q̇₊ = f₊` with the predictor
            // q₊ = q + w + h²/4 Δq̈, q̇₊ = q̇ + h q̈ + h/2 Δq̈ (w = h q̇ + h²/2 q̈) and the
            // previous step's equilibrium `M q̈ + K q + C q̇ = f` (exact for a linear drive: it
            // is what that step solved, or what a rebasing set) is
            // `A Δq̈ = Δf − K w − h C q̈`: with A⁻¹K and A⁻¹C precomputed, two products (three
            // when the loads changed) instead of three products and a solve
            let (q, v, a) = (&self.q, &self.v, &self.a);
            // w into v1 (scratch until v1 is formed)
            let hh2 = 0.5 * dt * dt;
            // (slice iterators: nalgebra's matrix iterators do not vectorise)
            let (vs, as_) = (v.as_slice(), a.as_slice());
            for ((w, &vi), &ai) in buf.v1.as_mut_slice().iter_mut().zip(vs).zip(as_) {
                *w = dt * vi + hh2 * ai;
            }
            gemv(&mut buf.tmp, -1.0, &self.sk, &buf.v1, 0.0);
            gemv(&mut buf.tmp, -dt, &self.sc, a, 1.0);
            // the equilibrium holds only to round-off, and the round-off of the products with
            // a large rigid-body travel in q̇ is correlated from step to step: every
            // EQUILIBRIUM_REFRESH steps the residual `f − M q̈ − K q − C q̇` of the last step is
            // added to Δf, which restores the equilibrium (the full residual form of the step)
            self.since_refresh += 1;
            if self.since_refresh >= EQUILIBRIUM_REFRESH {
                self.since_refresh = 0;
                buf.r.copy_from(&buf.f1);
                gemv(&mut buf.r, -1.0, &self.sys.m, a, 1.0);
                gemv(&mut buf.r, -1.0, &self.k_lin, q, 1.0);
                gemv(&mut buf.r, -1.0, &self.c_lin, v, 1.0);
            } else {
                let (f1s, f0s) = (buf.f1.as_slice(), self.f_ext.as_slice());
                for ((r, &f1), &f0) in buf.r.as_mut_slice().iter_mut().zip(f1s).zip(f0s) {
                    *r = f1 - f0;
                }
            }
            // (a fold, not `any`: no early exit, so it vectorises; r is mostly all zero)
            if buf
                .r
                .as_slice()
                .iter()
                .fold(false, |nz, x| nz | (*x != 0.0))
            {
                gemv(&mut buf.tmp, 1.0, self.integ.inverse(), &buf.r, 1.0);
            }
            // q₊ = q + w + h²/4 Δq̈, q̇₊ = q̇ + h q̈ + h/2 Δq̈, q̈₊ = q̈ + Δq̈ (Δq̈ in tmp)
            let (hh4, h2) = (0.25 * dt * dt, 0.5 * dt);
            let (q1, v1, a1) = (
                buf.q1.as_mut_slice(),
                buf.v1.as_mut_slice(),
                buf.a1.as_mut_slice(),
            );
            let rows = q1.iter_mut().zip(v1.iter_mut()).zip(a1.iter_mut());
            let old = q.as_slice().iter().zip(vs).zip(as_).zip(buf.tmp.as_slice());
            for (((q1, v1), a1), (((&q, &v), &a), &d)) in rows.zip(old) {
                // v1 holds w until here
                *q1 = q + *v1 + hh4 * d;
                *v1 = v + dt * a + h2 * d;
                *a1 = a + d;
            }
        } else {
            self.newton(dt, buf)?;
        }
        if !(all_finite(buf.q1.as_slice())
            & all_finite(buf.v1.as_slice())
            & all_finite(buf.a1.as_slice()))
        {
            return Err(SimError::NonFinite { t: self.time + dt });
        }
        // energy: W += (q₊ − q)·f̄, D += h v̄·(C v̄)
        let (q1s, q0s) = (buf.q1.as_slice(), self.q.as_slice());
        for ((d, &q1), &q0) in buf.tmp.as_mut_slice().iter_mut().zip(q1s).zip(q0s) {
            *d = q1 - q0;
        }
        let w = 0.5 * (buf.tmp.dot(&self.f_ext) + buf.tmp.dot(&buf.f1));
        self.energy.input_work += w;
        if !self.nonlinear.is_empty() {
            // work on the nonlinear elements, trapezoidal like the scheme's averaged equation
            for (j, &i) in self.nonlinear.iter().enumerate() {
                let b = &self.sys.element_b[i];
                let dd = b * &buf.tmp;
                let f_end = self
                    .element(i)
                    .force((b * &buf.q1).as_slice(), (b * &buf.v1).as_slice());
                self.nl_work += dd
                    .iter()
                    .zip(f_end.iter().zip(&self.nl_prev[j]))
                    .map(|(x, (f1, f0))| x * 0.5 * (f1 + f0))
                    .sum::<f64>();
                self.nl_prev[j] = f_end;
            }
        }
        // v̄ into r (free after the solve), C v̄ into tmp
        let (v0s, v1s) = (self.v.as_slice(), buf.v1.as_slice());
        for ((r, &v0), &v1) in buf.r.as_mut_slice().iter_mut().zip(v0s).zip(v1s) {
            *r = 0.5 * (v0 + v1);
        }
        gemv(&mut buf.tmp, 1.0, &self.c_lin, &buf.r, 0.0);
        self.lin_dissipated += dt * buf.r.dot(&buf.tmp);
        Ok(())
    }

    /// Newton iterations on the end acceleration (nonlinear elements): modified Newton with the
    /// iteration matrix at rest first (cheap: one factorisation per basis), and where that does
    /// not contract — a ball engaging in a backlash band or a nut flank lifting off, where the
    /// matrix at rest lacks (or has) the stiffness that acts — full Newton on the elements'
    /// current tangents with a backtracking line search ([`FeedDrive::newton_full`]).
    fn newton(&mut self, dt: f64, buf: &mut Buffers) -> Result<(), SimError> {
        let f1 = &buf.f1;
        let mut a1 = self.a.clone();
        let mut converged = false;
        let mut res_rel = f64::INFINITY;
        let (mut q1, mut v1) = self.integ.predict(&self.q, &self.v, &self.a, &a1);
        let mut best = f64::INFINITY;
        let mut rising = 0;
        for it in 0..self.opts.max_iterations {
            let (r, rel) = self.residual(f1, &q1, &v1, &a1);
            res_rel = rel;
            // converged at round-off, or when the residual stops falling below 1e-6
            if res_rel < 1e-12 || (it >= 2 && res_rel < 1e-6 && res_rel >= 0.5 * best) {
                converged = true;
                break;
            }
            // not contracting (two rises in a row, e.g. a two-cycle across a kink): full Newton
            rising = if res_rel >= best { rising + 1 } else { 0 };
            if rising >= 2 {
                break;
            }
            best = best.min(res_rel);
            a1 += self.integ.solve(&r);
            (q1, v1) = self.integ.predict(&self.q, &self.v, &self.a, &a1);
        }
        if !converged {
            let (a_full, rel, ok) = self.newton_full(dt, f1, self.a.clone());
            res_rel = rel;
            if ok {
                a1 = a_full;
                (q1, v1) = self.integ.predict(&self.q, &self.v, &self.a, &a1);
                converged = true;
            }
        }
        if !converged {
            return Err(SimError::NoConvergence {
                t: self.time + dt,
                iterations: self.opts.max_iterations,
                residual: res_rel,
            });
        }
        buf.q1.copy_from(&q1);
        buf.v1.copy_from(&v1);
        buf.a1.copy_from(&a1);
        Ok(())
    }

    /// The step's residual `f₊ − M q̈₊ − f_int(q₊, q̇₊)` and its size relative to the forces.
    fn residual(
        &self,
        f1: &DVector<f64>,
        q1: &DVector<f64>,
        v1: &DVector<f64>,
        a1: &DVector<f64>,
    ) -> (DVector<f64>, f64) {
        let fi = self.internal(q1, v1);
        let ma = &self.sys.m * a1;
        let r = f1 - &ma - &fi;
        // the scale has a floor: the force of a 1 nm deflection of the stiffest coordinate —
        // at rest every force is zero, and an element's round-off (a preloaded nut's rest
        // forces cancelling to 1e-11 N) must not count as a relative residual of 1
        let scale = f1
            .amax()
            .max(ma.amax())
            .max(fi.amax())
            .max(self.force_floor);
        let rel = r.amax() / scale;
        (r, rel)
    }

    /// Full Newton from `a1` on `J = M + h/2 C_t + h²/4 K_t` with the current tangents of the
    /// nonlinear elements (their generalised Jacobian at a kink: the one-sided value), each
    /// step shortened by halving until the residual's 2-norm falls (Armijo, 1e-4): the element
    /// laws are piecewise smooth (a ball engages, a flank lifts off), and the plain Newton step
    /// can cycle between two pieces where the solution sits near a kink; the line search stops
    /// the cycle. Returns the end acceleration, its relative residual and whether it converged.
    fn newton_full(
        &self,
        dt: f64,
        f1: &DVector<f64>,
        mut a1: DVector<f64>,
    ) -> (DVector<f64>, f64, bool) {
        let predict = |a1: &DVector<f64>| self.integ.predict(&self.q, &self.v, &self.a, a1);
        let (mut q1, mut v1) = predict(&a1);
        let (mut r, mut rel) = self.residual(f1, &q1, &v1, &a1);
        let mut best = f64::INFINITY;
        for it in 0..4 * self.opts.max_iterations {
            if rel < 1e-12 || (it >= 2 && rel < 1e-6 && rel >= 0.5 * best) {
                return (a1, rel, true);
            }
            best = best.min(rel);
            // J = M + h/2 C_t + h²/4 K_t
            let mut kt = self.k_lin.clone();
            let mut ct = self.c_lin.clone();
            for &i in &self.nonlinear {
                let b = &self.sys.element_b[i];
                let d = b * &q1;
                let dv = b * &v1;
                let t = self.element(i).tangent(d.as_slice(), dv.as_slice());
                kt += b.transpose() * &t.k * b;
                ct += b.transpose() * &t.c * b;
            }
            let j = &self.sys.m + ct * (0.5 * dt) + kt * (0.25 * dt * dt);
            let Some(step) = j.lu().solve(&r) else {
                break;
            };
            let norm0 = r.norm();
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let trial = &a1 + &step * alpha;
                let (qt, vt) = predict(&trial);
                let (rt, relt) = self.residual(f1, &qt, &vt, &trial);
                if rt.norm() <= (1.0 - 1e-4 * alpha) * norm0 || relt < 1e-12 {
                    (a1, q1, v1, r, rel) = (trial, qt, vt, rt, relt);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        // a residual that stalled below the tolerance the modified iteration accepts
        (a1, rel, rel < 1e-6)
    }

    /// Accept the step in `self.buf`: state, physical coordinates, energy check, travel, basis.
    fn finish_step(&mut self, dt: f64) -> Result<(), SimError> {
        std::mem::swap(&mut self.q, &mut self.buf.q1);
        std::mem::swap(&mut self.v, &mut self.buf.v1);
        std::mem::swap(&mut self.a, &mut self.buf.a1);
        std::mem::swap(&mut self.f_ext, &mut self.buf.f1);
        self.time += dt;
        self.steps += 1;
        if !self.nonlinear.is_empty() {
            self.commit_states(dt);
        }
        self.update_physical();
        // the energy check: every `energy_check_interval` steps (the balance is cumulative, so
        // a violation is caught at the next check), every step with nonlinear elements
        self.since_check += 1;
        if self.since_check >= self.opts.energy_check_interval.max(1) || !self.nonlinear.is_empty()
        {
            self.since_check = 0;
            let mut tmp = std::mem::replace(&mut self.buf.tmp, DVector::zeros(0));
            self.energy = self.energy_at(&mut tmp);
            self.buf.tmp = tmp;
            self.check_energy()?;
        }
        // leaving the travel (hitting an end stop) by more than `travel_margin` ends the run
        let x_t = self.table_position();
        let (lo, hi) = self.linear.model().table.travel;
        let m = self.opts.travel_margin;
        if !(x_t >= lo - m && x_t <= hi + m) {
            return Err(SimError::Linear(LinearError::Model(
                crate::model::ModelError::PositionOutsideTravel {
                    position_m: x_t,
                    min_m: lo,
                    max_m: hi,
                },
            )));
        }
        if (x_t - self.sys.x_t).abs() > self.opts.rebase_distance {
            self.rebase()?;
        }
        Ok(())
    }

    /// Commit the nonlinear elements' internal state (e.g. a friction slip) after an accepted
    /// step. Their dissipation is booked as their work minus their stored potential.
    fn commit_states(&mut self, dt: f64) {
        let locals: Vec<(usize, DVector<f64>, DVector<f64>)> = self
            .nonlinear
            .iter()
            .map(|&i| {
                let b = &self.sys.element_b[i];
                (i, b * &self.q, b * &self.v)
            })
            .collect();
        for (i, d, v) in locals {
            if let Some(e) = self.linear.elements_mut().get_mut(ElementHandle(i)) {
                e.update_state(d.as_slice(), v.as_slice(), dt);
            }
        }
    }

    /// Rebuild the basis at the current nut position and project the state onto it in the
    /// kinetic-energy norm: `q_new = M_new⁻¹ T_newᵀ M T_old q_old` (same for q̇, q̈).
    fn rebase(&mut self) -> Result<(), SimError> {
        // within `travel_margin` of an end (checked in `step`): basis at the end
        let (lo, hi) = self.linear.model().table.travel;
        let x = self.table_position().clamp(lo, hi);
        let new = self.linear.at(x)?;
        let cross = self.linear.mass_cross(&new, &self.sys);
        let lu = new.m.clone().lu();
        let proj = |y: &DVector<f64>| {
            lu.solve(&(&cross * y))
                .unwrap_or_else(|| DVector::zeros(new.n_coords()))
        };
        let m_inv = Self::mass_inverse(&new)?;
        let e0 = self.energy();
        let e_before = e0.kinetic + e0.potential;
        let v_nl_before = self.nonlinear_potential(&self.q);
        let (q, v) = (proj(&self.q), proj(&self.v));
        self.sys = new;
        (self.k_lin, self.c_lin, self.k_lin_pot, self.nonlinear) =
            Self::linear_part(&self.linear, &self.sys);
        self.rigid = RigidVectors::new(&self.linear, &self.sys);
        self.m_inv = m_inv;
        self.body_cols = BodyColumns::of(&self.sys);
        let mut inputs = std::mem::take(&mut self.inputs);
        for inp in inputs.values_mut() {
            (inp.phys, inp.row) = self.input_rows(&inp.ch)?;
        }
        self.inputs = inputs;
        self.q = q;
        self.v = v;
        let n = self.q.len();
        if self.buf.f1.len() != n {
            self.buf = Buffers::new(n);
        }
        // acceleration from equilibrium in the new basis (the Newmark average needs it)
        let mut f = DVector::zeros(n);
        self.load_into(&mut f);
        let r = &f - self.internal(&self.q, &self.v);
        self.a = lu.solve(&r).unwrap_or_else(|| DVector::zeros(r.len()));
        self.integ = Newmark::new(&self.sys.m, &self.sys.c, &self.sys.k, self.h)
            .ok_or(SimError::BadStep { dt: self.h })?;
        self.step_matrices();
        self.f_ext = f;
        self.update_physical();
        // the projection changes the nonlinear elements' deflections
        self.nonlinear_state_moved(v_nl_before);
        let e1 = self.energy();
        self.energy.rebasing += e1.kinetic + e1.potential - e_before;
        self.energy.kinetic = e1.kinetic;
        self.energy.potential = e1.potential;
        Ok(())
    }

    // ---- moving base and reaction -------------------------------------------------------

    /// Set the acceleration of the drive's frame (its bed) in the drive's own axes [m/s²],
    /// reached at the end of the next step (piecewise linear, as the inputs). The drive's
    /// coordinates are relative to the frame; a base acceleration `a` loads them with the
    /// inertial force `−Tᵀ M r a` (`r`: the rigid translation of every coordinate along the
    /// frame's axes, [`crate::sim`] § Moving base). The frame's angular velocity and angular
    /// acceleration are neglected (centrifugal, Coriolis and Euler loads): for a drive carried
    /// by another axis' table they are of the order of that table's small vibration
    /// rotations. With a Rapier world, [`FeedDrive::set_base_motion`] also moves the frame.
    pub fn set_base_acceleration(&mut self, a: Vector3<f64>) -> Result<(), SimError> {
        if !a.iter().all(|x| x.is_finite()) {
            return Err(SimError::BadLoad {
                what: "base acceleration",
                value: format!("{:?}", a.as_slice()),
            });
        }
        self.base_accel = a;
        Ok(())
    }

    /// Base acceleration in the drive frame (as last set).
    #[must_use]
    pub fn base_acceleration(&self) -> Vector3<f64> {
        self.base_accel
    }

    /// Set a load on the table in the drive's own axes (force \[N\] and torque [N·m] about the
    /// nut centre, the reference point of the `table.force.*`/`table.torque.*` channels), added
    /// to the channels and reached at the end of the next step. See
    /// [`FeedDrive::set_table_load`] for a load in world coordinates.
    pub fn set_table_load_local(
        &mut self,
        force: Vector3<f64>,
        torque: Vector3<f64>,
    ) -> Result<(), SimError> {
        if !force.iter().chain(torque.iter()).all(|x| x.is_finite()) {
            return Err(SimError::BadLoad {
                what: "table load",
                value: format!("{:?} {:?}", force.as_slice(), torque.as_slice()),
            });
        }
        self.table_load = Vector6::new(force.x, force.y, force.z, torque.x, torque.y, torque.z);
        Ok(())
    }

    /// The drive's rigid-body mass about its frame origin (the thrust bearing on the screw
    /// axis), in the drive's axes, with the table where it is now: screw, table (with payload)
    /// and the rotor's polar inertia — the masses the model integrates (`rᵀ M r`).
    #[must_use]
    pub fn rigid_mass(&self) -> MassProperties {
        let m66 = self.rigid.m66(self.table_position());
        let m = m66[(0, 0)];
        // block (1,0) = m [c]×
        let c = Vector3::new(m66[(5, 1)], m66[(3, 2)], m66[(4, 0)]) / m;
        let cx = Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0);
        let i_o: Matrix3<f64> = m66.fixed_view::<3, 3>(3, 3).into_owned();
        MassProperties {
            mass: m,
            com: c,
            inertia: i_o + cx * cx * m,
        }
    }

    /// The load the drive exerts on its frame (bed) now, in the drive's axes, about the frame
    /// origin: from the momentum balance of the moving parts,
    /// `F = −Rᵀ M (T q̈ + r (a_base − g_x x̂)) + Rᵀ f_ext` (`g_x`: gravity along the axis,
    /// [`FeedDrive::gravity_along_axis`]), where `f_ext` holds the loads from outside the
    /// drive (table and screw channels, table loads, contacts) but not the motor torque, whose
    /// reaction acts on the frame through the stator (it is subtracted). `R`: translations and
    /// rotations of the moving parts about the frame origin ([`crate::sim`] § Moving base).
    #[must_use]
    pub fn base_reaction_local(&self) -> (Vector3<f64>, Vector3<f64>) {
        let x = self.table_position();
        let mr6 = self.rigid.mr6(x);
        let mut g = Vector6::zeros();
        for j in 0..6 {
            g[j] = mr6.column(j).dot(&self.a);
        }
        let m66 = self.rigid.m66(x);
        g += m66.fixed_view::<6, 3>(0, 0) * self.effective_base_acceleration();
        let mut ext = Vector6::zeros();
        for inp in self.inputs.values() {
            if inp.ch.body == "motor" {
                continue;
            }
            for &(i, c) in &inp.phys {
                ext += self.rigid.row6(i, x) * (c * inp.value);
            }
        }
        let rt = super::rigid::table_r6(x);
        ext += rt.transpose() * (self.table_load + self.contact_load + self.joint_load);
        let f = ext - g;
        (
            f.fixed_rows::<3>(0).into_owned(),
            f.fixed_rows::<3>(3).into_owned(),
        )
    }

    /// [`FeedDrive::base_reaction_local`] from the other side: the sum of the forces of every
    /// element that connects a moving part to the frame (bearings, guideway, rotor damper),
    /// `F = Σ_e (B_e r)ᵀ f_e(d, ḋ)`, minus the motor torque (the stator's reaction), with the
    /// element kinematics at the basis position. Equal to the momentum form up to the table's
    /// travel since the last basis (its moment arm) — a check of the bookkeeping.
    pub fn base_reaction_from_elements(&self) -> Result<(Vector3<f64>, Vector3<f64>), SimError> {
        let (r6, x_s) = self.rigid.r6_at_basis();
        let ctx = Context {
            coords: self.sys.coords,
            mesh: self.linear.mesh(),
            x_t: x_s,
        };
        let mut f = Vector6::zeros();
        for (i, e) in self.linear.elements().iter().enumerate() {
            let rows = e
                .kinematics(&ctx)
                .map_err(|e| SimError::Linear(LinearError::Screw(e)))?;
            let b = &self.sys.element_b[i];
            let d = b * &self.q;
            let dv = b * &self.v;
            let fe = e.force(d.as_slice(), dv.as_slice());
            for (row, fl) in rows.iter().zip(&fe) {
                for &(k, c) in row {
                    for j in 0..6 {
                        f[j] += c * r6[(k, j)] * fl;
                    }
                }
            }
        }
        // the screw's own elastic forces are internal: a rigid motion does not strain it
        if let Some(inp) = self.inputs.get("motor.torque") {
            f[3] -= inp.value;
        }
        Ok((
            f.fixed_rows::<3>(0).into_owned(),
            f.fixed_rows::<3>(3).into_owned(),
        ))
    }

    /// The table's absolute acceleration in the drive's axes (translation at the nut centre
    /// and angular): relative acceleration plus the base acceleration.
    #[must_use]
    pub fn table_acceleration_local(&self) -> Vector6<f64> {
        self.table_rows(&self.a)
            + Vector6::new(
                self.base_accel.x,
                self.base_accel.y,
                self.base_accel.z,
                0.0,
                0.0,
                0.0,
            )
    }

    /// The step of the last [`FeedDrive::step`] [s].
    pub(super) fn step_size(&self) -> f64 {
        self.h
    }

    /// The table's velocity relative to the frame, in the drive's axes (translation of the nut
    /// centre [m/s], angular [rad/s]).
    #[must_use]
    pub fn table_velocity_local(&self) -> Vector6<f64> {
        self.table_rows(&self.v)
    }

    /// The table's six physical coordinates of a reduced vector (`T_table x`).
    fn table_rows(&self, x: &DVector<f64>) -> Vector6<f64> {
        let mut t6 = Vector6::zeros();
        gemv_slices(
            t6.as_mut_slice(),
            1.0,
            &self.rigid.t_table,
            x.as_slice(),
            0.0,
        );
        t6
    }

    /// The motor rotor's angular velocity relative to the frame [rad/s].
    pub(super) fn motor_velocity(&self) -> f64 {
        dot(self.rigid.t_motor.as_slice(), self.v.as_slice())
    }

    /// The nonlinear elements' stored energy at `q`.
    fn nonlinear_potential(&self, q: &DVector<f64>) -> f64 {
        self.nonlinear
            .iter()
            .map(|&i| {
                let d = &self.sys.element_b[i] * q;
                self.element(i).potential(d.as_slice()).unwrap_or(0.0)
            })
            .sum()
    }

    /// Kinetic plus potential energy of the state now (`tmp`: scratch).
    fn mechanical_energy(&self, tmp: &mut DVector<f64>) -> f64 {
        gemv(tmp, 1.0, &self.sys.m, &self.v, 0.0);
        0.5 * self.v.dot(tmp) + self.potential(&self.q, tmp)
    }

    /// Replace body coordinates by what the Rapier world made of them during its step (each
    /// `(reduced column, q, q̇)`, columns from [`BodyColumns`]), restore the equilibrium
    /// acceleration `q̈ = M⁻¹ (f − f_int(q, q̇))` that the average-acceleration scheme starts
    /// from, and book the change of kinetic plus potential energy as the world's work.
    pub(super) fn impose_body_state(&mut self, set: &[(usize, f64, f64)]) -> Result<(), SimError> {
        if !set.iter().all(|(_, q, v)| q.is_finite() && v.is_finite()) {
            return Err(SimError::NonFinite { t: self.time });
        }
        // nothing touched the bodies (their velocities came back bit for bit, their poses to
        // the round-off of Rapier's position sums): the drive's state stands, and the next
        // drift starts from Rapier's pose, so the round-off does not accumulate
        let untouched = set.iter().all(|&(c, q, v)| {
            v == self.v[c] && (q - self.q[c]).abs() <= 1e-14 + 16.0 * f64::EPSILON * q.abs()
        });
        if untouched {
            return Ok(());
        }
        if !self.nonlinear.is_empty() {
            return self.impose_body_state_nonlinear(set);
        }
        // linear drive: the changes `Δq`, `Δq̇` sit in a few coordinates, so the energy change
        // `Δq̇ᵀM q̇ + ½ Δq̇ᵀM Δq̇ + Δqᵀ K q + ½ Δqᵀ K Δq` and the acceleration change
        // `Δq̈ = −M⁻¹ (K Δq + C Δq̇)` (the previous state was in equilibrium) are sums over them
        // — and free of the cancellation of two large energies
        let n = self.q.len();
        let (m, k) = (&self.sys.m, &self.k_lin_pot);
        let mut de = 0.0;
        for (i, &(ci, q, v)) in set.iter().enumerate() {
            let (dq, dv) = (q - self.q[ci], v - self.v[ci]);
            // (columns: M and the conservative K are symmetric)
            de += dv * dot(col(m, ci, n), self.v.as_slice())
                + dq * dot(col(k, ci, n), self.q.as_slice());
            for &(cj, qj, vj) in set.iter().take(i + 1) {
                let (dqj, dvj) = (qj - self.q[cj], vj - self.v[cj]);
                let w = if cj == ci { 0.5 } else { 1.0 };
                de += w * (dv * m[(ci, cj)] * dvj + dq * k[(ci, cj)] * dqj);
            }
        }
        for &(c, q, v) in set {
            let (dq, dv) = (q - self.q[c], v - self.v[c]);
            let (mk, mc) = (col(&self.mk, c, n), col(&self.mc, c, n));
            for ((a, &x), &y) in self.a.as_mut_slice().iter_mut().zip(mk).zip(mc) {
                *a -= dq * x + dv * y;
            }
        }
        for &(c, q, v) in set {
            self.q[c] = q;
            self.v[c] = v;
        }
        self.energy.world_work += de;
        self.update_physical();
        Ok(())
    }

    /// [`FeedDrive::impose_body_state`] with nonlinear elements: the equilibrium and the
    /// energies evaluated whole.
    fn impose_body_state_nonlinear(&mut self, set: &[(usize, f64, f64)]) -> Result<(), SimError> {
        let mut tmp = DVector::zeros(self.q.len());
        let e0 = self.mechanical_energy(&mut tmp);
        let v_nl0 = self.nonlinear_potential(&self.q);
        for &(c, q, v) in set {
            self.q[c] = q;
            self.v[c] = v;
        }
        let r = &self.f_ext - self.internal(&self.q, &self.v);
        gemv(&mut self.a, 1.0, &self.m_inv, &r, 0.0);
        let e1 = self.mechanical_energy(&mut tmp);
        self.energy.world_work += e1 - e0;
        self.nonlinear_state_moved(v_nl0);
        self.update_physical();
        Ok(())
    }

    /// The state moved outside a step (a basis projection, the Rapier world's change of the
    /// bodies) with the nonlinear elements' stored energy at `v_nl_before`: their change of
    /// stored energy is booked as work on them (so that it is not taken for dissipation; the
    /// caller books it as the projection's or the world's), and the next step's trapezoidal work
    /// starts from their forces at the new state.
    fn nonlinear_state_moved(&mut self, v_nl_before: f64) {
        self.nl_work += self.nonlinear_potential(&self.q) - v_nl_before;
        for (j, &i) in self.nonlinear.iter().enumerate() {
            let b = &self.sys.element_b[i];
            self.nl_prev[j] = self
                .element(i)
                .force((b * &self.q).as_slice(), (b * &self.v).as_slice());
        }
    }

    /// A load given in world coordinates as the drive sees it: force and torque about the nut
    /// centre in the drive's axes.
    pub(super) fn wrench_to_local(&self, w: &Wrench) -> Vector6<f64> {
        let frame = self.frame();
        let nut =
            frame * nalgebra::Point3::new(self.x0 + self.table6[0], self.table6[1], self.table6[2]);
        let at = w.about(nut.coords);
        let inv = frame.rotation.inverse();
        let f = inv * at.force;
        let t = inv * at.torque;
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::samples::default_drive;

    /// The energy check fails on a balance that is not a number (an energy term overflowed:
    /// IEEE 754 inf − inf = NaN), and passes the exact balance of a drive at rest.
    #[test]
    fn energy_check_fails_on_a_nan_balance() {
        let mut d = FeedDrive::new(&default_drive(), 0.2, &SimOptions::default()).unwrap();
        assert!(d.check_energy().is_ok());
        d.energy.input_work = f64::INFINITY;
        d.energy.kinetic = f64::INFINITY;
        assert!(d.energy.balance_error().is_nan());
        assert!(matches!(
            d.check_energy(),
            Err(SimError::EnergyImbalance { .. })
        ));
    }
}
