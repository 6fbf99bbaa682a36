//! The element library: one file per physical effect. Each element knows
//!
//! * its **kinematics**: a linear map `d = B q` from the drive coordinates ([`crate::coords`]) to
//!   its local deformation coordinates (rebuilt when the table moves: the nut interface and the
//!   guide carriages move with it),
//! * its **force law** `f(d, ḋ)` (local generalised force, work-conjugate to `d`; the force on the
//!   drive is `Q = −Bᵀ f`), possibly nonlinear, for the time-domain co-simulation, and
//! * its **tangent** `K = ∂f/∂d`, `C = ∂f/∂ḋ` at an operating point, for the linear analysis,
//! * and, for hysteretic elements only (the friction bristle of [`friction`]), an internal
//!   **state** committed once per accepted time step ([`Element::update_state`]; saved and
//!   restored with [`Element::state`] / [`Element::set_state`]). Within a step `force` and
//!   `tangent` remain pure functions of `(d, ḋ)` at the committed state; the other elements
//!   keep the no-op defaults.
//!
//! Both consumers (time domain, linear) call these same functions: physics is written once
//! (the design principle "one element, two consumers"). `testing::check_tangent` holds force
//! law and tangent together by central differences.

pub mod backlash;
pub mod contact_damping;
pub mod coupling;
pub mod friction;
pub mod guideway;
pub mod nut_interface;
pub mod parameter;
pub mod preload;
pub mod rotor_damper;
pub mod springs;
pub mod support_bearings;
pub mod thrust_torque;

use crate::coords::{DriveCoords, SparseRow};
use crate::model::{DriveModel, Effect};
use crate::screw::{ScrewError, ScrewMesh};
use nalgebra::DMatrix;

pub use backlash::Backlash;
pub use coupling::Coupling;
pub use friction::{Friction, FrictionLaw, FrictionSite};
pub use guideway::Guideway;
pub use nut_interface::NutInterface;
pub use parameter::ParameterError;
pub use preload::PreloadedNut;
pub use rotor_damper::RotorDamper;
pub use support_bearings::{RadialBearing, ThrustBearing};
pub use thrust_torque::ThrustTorque;

/// Where the elements are evaluated: the coordinate layout, the screw mesh and the table position.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// Coordinate layout.
    pub coords: DriveCoords,
    /// The screw mesh.
    pub mesh: &'a ScrewMesh,
    /// Table position x_t \[m\] (nut centre from the thrust bearing).
    pub x_t: f64,
}

impl Context<'_> {
    /// The six rows `[u_x, u_y, u_z, θ_x, θ_y, θ_z]` of the screw section at axial position `x`,
    /// in drive coordinates (from the beam's own shape functions).
    pub fn screw_section_rows(&self, x: f64) -> Result<[SparseRow; 6], ScrewError> {
        let p = self.mesh.interpolation(x)?;
        let s0 = self.coords.screw_start();
        Ok(std::array::from_fn(|r| {
            (0..12)
                .filter(|&j| p.n[(r, j)] != 0.0)
                .map(|j| (s0 + p.dofs[j], p.n[(r, j)]))
                .collect()
        }))
    }
}

/// Local stiffness and damping of an element at an operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Tangent {
    /// `∂f/∂d` [N/m, N·m/rad, …].
    pub k: DMatrix<f64>,
    /// `∂f/∂ḋ` [N·s/m, …].
    pub c: DMatrix<f64>,
}

impl Tangent {
    /// The tangent of `n` uncoupled local coordinates: `(∂f_i/∂d_i, ∂f_i/∂ḋ_i)` of each on
    /// the diagonal (ball-by-ball contact laws).
    pub fn diagonal(n: usize, mut kc: impl FnMut(usize) -> (f64, f64)) -> Self {
        let mut t = Tangent {
            k: DMatrix::zeros(n, n),
            c: DMatrix::zeros(n, n),
        };
        for i in 0..n {
            let (k, c) = kc(i);
            t.k[(i, i)] = k;
            t.c[(i, i)] = c;
        }
        t
    }
}

/// One physical effect acting between parts of the drive.
pub trait Element: std::fmt::Debug + Send + Sync {
    /// A short name, e.g. `"thrust_bearing"`.
    fn name(&self) -> &str;
    /// The effect of the vocabulary this element represents.
    fn effect(&self) -> Effect;
    /// Number of local coordinates.
    fn n_local(&self) -> usize;
    /// The rows of `B` (`d = B q`) at the context's table position.
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError>;
    /// Local force `f(d, ḋ)`; the generalised force on the drive is `−Bᵀ f`.
    fn force(&self, d: &[f64], v: &[f64]) -> Vec<f64>;
    /// Tangent `(∂f/∂d, ∂f/∂ḋ)` at `(d, ḋ)`.
    fn tangent(&self, d: &[f64], v: &[f64]) -> Tangent;
    /// Is the force law linear, `f = K d + C ḋ` with the constant tangent? Consumers may then
    /// use the tangent in place of the force law (it is the same law; `check_tangent` tests
    /// hold them together). Nonlinear elements must return `false` (default: `true`).
    fn is_linear(&self) -> bool {
        true
    }
    /// Does the element move with the table (its kinematics depend on `x_t`)? The screw
    /// reduction treats the DOFs of the fixed elements as its boundary and builds attachment
    /// vectors for the moving ones.
    fn moves_with_table(&self) -> bool {
        false
    }
    /// Potential energy stored at `d` \[J\] (for energy bookkeeping; `None` if the force has no
    /// potential, e.g. a follower torque).
    fn potential(&self, d: &[f64]) -> Option<f64>;

    /// Internal state of a hysteretic element (e.g. the slider position of a friction bristle,
    /// [`friction`]); empty for the memoryless elements (the default). `force`, `tangent` and
    /// `potential` are evaluated from the state committed by the last
    /// [`Element::update_state`], so they stay pure functions of `(d, ḋ)` within a step.
    fn state(&self) -> &[f64] {
        &[]
    }
    /// Restore a state saved from [`Element::state`] (reset, rejected step). No-op by default.
    fn set_state(&mut self, _state: &[f64]) {}
    /// Commit an accepted time step of length `dt` \[s\] that ended at `(d, ḋ)`: call once per
    /// step, after the step's last `force` evaluation, with the same `d`, `ḋ`. No-op for the
    /// memoryless elements (the default), so a plugin may call it on every element.
    fn update_state(&mut self, _d: &[f64], _v: &[f64], _dt: f64) {}
}

/// Handle of an element in an [`ElementSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ElementHandle(pub usize);

/// The elements of a drive.
#[derive(Debug, Default)]
pub struct ElementSet {
    elements: Vec<Box<dyn Element>>,
}

impl ElementSet {
    /// Add an element.
    pub fn insert(&mut self, e: Box<dyn Element>) -> ElementHandle {
        self.elements.push(e);
        ElementHandle(self.elements.len() - 1)
    }
    /// Iterate over the elements.
    pub fn iter(&self) -> impl Iterator<Item = &dyn Element> {
        self.elements.iter().map(|b| b.as_ref())
    }
    /// The element behind a handle.
    #[must_use]
    pub fn get(&self, h: ElementHandle) -> Option<&dyn Element> {
        self.elements.get(h.0).map(|b| b.as_ref())
    }
    /// Iterate mutably (to [`Element::update_state`] the hysteretic elements).
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut (dyn Element + 'static)> {
        self.elements.iter_mut().map(|b| b.as_mut())
    }
    /// The element behind a handle, mutably.
    #[must_use]
    pub fn get_mut(&mut self, h: ElementHandle) -> Option<&mut (dyn Element + 'static)> {
        self.elements.get_mut(h.0).map(|b| b.as_mut())
    }
    /// Number of elements.
    #[must_use]
    pub fn len(&self) -> usize {
        self.elements.len()
    }
    /// No elements?
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The elements a model switches on. Rigid variants of switched-off compliance effects
    /// (`bearing-compliance`, `coupling-compliance`, `guideway-compliance`) are constraints of
    /// the linear model, not elements; see [`crate::linear`].
    ///
    /// The screw–nut interface is one element: the Hertzian double nut ([`PreloadedNut`]) with
    /// `nut-preload` on, else the interface with a dead band ([`Backlash`]) with `backlash` on,
    /// else the linear [`NutInterface`]. `coulomb-friction` adds two [`Friction`] elements
    /// (guideway, thrust bearing). Expects a valid model ([`DriveModel::validate`]): an effect
    /// whose spec is missing or whose parameters its element rejects is left out.
    #[must_use]
    pub fn from_model(m: &DriveModel) -> Self {
        let mut s = ElementSet::default();
        if m.has(Effect::BearingCompliance) {
            s.insert(Box::new(ThrustBearing::from_spec(&m.thrust_bearing)));
            s.insert(Box::new(RadialBearing::from_spec(&m.radial_bearing)));
        }
        if m.has(Effect::CouplingCompliance) {
            s.insert(Box::new(Coupling::from_spec(
                &m.coupling,
                m.thrust_bearing.position,
            )));
        }
        let nut = NutInterface::from_model(m);
        if let (true, Some(tt)) = (m.has(Effect::ThrustTorque), &m.thrust_torque) {
            s.insert(Box::new(ThrustTorque::new(nut.clone(), tt.coefficient)));
        }
        let preloaded = match (m.has(Effect::NutPreload), &m.preload) {
            (true, Some(p)) => PreloadedNut::from_spec(nut.clone(), p).ok(),
            _ => None,
        };
        let backlash = match (m.has(Effect::Backlash), &m.backlash) {
            (true, Some(b)) => Backlash::new(nut.clone(), b.width).ok(),
            _ => None,
        };
        if let Some(p) = preloaded {
            s.insert(Box::new(p));
        } else if let Some(b) = backlash {
            s.insert(Box::new(b));
        } else {
            s.insert(Box::new(nut));
        }
        s.insert(Box::new(Guideway::from_spec(
            &m.guideway,
            m.has(Effect::GuidewayCompliance),
        )));
        if let (true, Some(f)) = (m.has(Effect::CoulombFriction), &m.friction) {
            if let Ok(pair) = Friction::from_spec(f, m.thrust_bearing.position) {
                for e in pair {
                    s.insert(Box::new(e));
                }
            }
        }
        if m.motor.damping > 0.0 {
            s.insert(Box::new(RotorDamper::new(m.motor.damping)));
        }
        s
    }
}

/// Test helpers shared by the element tests.
pub mod testing {
    use super::Element;

    /// Compare `tangent` with central differences of `force` at `(d, v)`; returns the largest
    /// difference relative to the largest tangent entry.
    pub fn check_tangent(e: &dyn Element, d: &[f64], v: &[f64], h: f64) -> f64 {
        let t = e.tangent(d, v);
        let n = e.n_local();
        let scale = t.k.amax().max(t.c.amax()).max(1e-300);
        let mut worst: f64 = 0.0;
        for j in 0..n {
            for (which, m) in [(0, &t.k), (1, &t.c)] {
                let mut dp = d.to_vec();
                let mut vp = v.to_vec();
                let mut dm = d.to_vec();
                let mut vm = v.to_vec();
                if which == 0 {
                    dp[j] += h;
                    dm[j] -= h;
                } else {
                    vp[j] += h;
                    vm[j] -= h;
                }
                let fp = e.force(&dp, &vp);
                let fm = e.force(&dm, &vm);
                for i in 0..n {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    worst = worst.max((fd - m[(i, j)]).abs() / scale);
                }
            }
        }
        worst
    }
}
