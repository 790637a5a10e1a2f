//! Bodies and the pluggable body-kind interface. Each body owns a block of generalized
//! coordinates `[R (3), th (4), elastic (n_e)]` (docs/theory.md sec. 1); ground is a fixed
//! body without coordinates and is not in this list. The rigid body is the first kind;
//! a flexible FFRF body (issue 4) implements the same trait.

pub mod rigid;

use crate::marker::{Marker, MarkerState};
use nalgebra::{DMatrix, Vector3};

/// Offset of the Euler parameters inside every body's coordinate block.
pub const EULER_OFFSET: usize = 3;

/// What the equations of motion need from one body kind. All slices are the body's own
/// coordinate block (`q_b`, `qdot_b`, length `n_coords`). Implementations must not
/// allocate: they are called at every right-hand-side evaluation.
pub trait BodyDynamics: std::fmt::Debug + Send + Sync {
    /// Short kind name for messages ("rigid", "flexible").
    fn kind(&self) -> &'static str;
    /// `7 + n_e`.
    fn n_coords(&self) -> usize;
    /// Mass matrix block `M_b(q_b)` (n x n), overwritten. With Euler parameters it is
    /// singular along `th`; the solver closes that direction with the normalization
    /// constraint.
    fn mass_matrix(&self, q: &[f64], m: &mut DMatrix<f64>);
    /// Quadratic-velocity forces `Q_v = -((M qdot)_q qdot - T_q)`, overwritten: the
    /// Lagrange form, so that `M qddot - Q_v = d/dt(T_qdot) - T_q` exactly.
    fn quadratic_velocity_forces(&self, q: &[f64], qdot: &[f64], out: &mut [f64]);
    /// [`BodyDynamics::mass_matrix`] and [`BodyDynamics::quadratic_velocity_forces`] at
    /// one state in one call, so that a body kind can share their work (the flexible
    /// body's `W_a` and inertia moments); the same values as the two calls. Default: the
    /// two calls.
    fn mass_matrix_and_velocity_forces(
        &self,
        q: &[f64],
        qdot: &[f64],
        m: &mut DMatrix<f64>,
        out: &mut [f64],
    ) {
        self.mass_matrix(q, m);
        self.quadratic_velocity_forces(q, qdot, out);
    }
    /// Adds internal (elastic, material damping) forces. Rigid: nothing.
    fn add_internal_forces(&self, _q: &[f64], _qdot: &[f64], _out: &mut [f64]) {}
    /// Strain energy of the internal forces' conservative part.
    fn strain_energy(&self, _q: &[f64]) -> f64 {
        0.0
    }
    /// Adds the generalized gravity forces for acceleration `g` (inertial).
    fn add_gravity_forces(&self, q: &[f64], g: &Vector3<f64>, out: &mut [f64]);
    /// Gravity potential `-integral rho g . r dV`.
    fn gravity_potential(&self, q: &[f64], g: &Vector3<f64>) -> f64;
    /// Kinetic energy `T(q, qdot)`.
    fn kinetic_energy(&self, q: &[f64], qdot: &[f64]) -> f64;
    /// Linear momentum and angular momentum about the inertial origin (inertial frame).
    fn momentum(&self, q: &[f64], qdot: &[f64]) -> (Vector3<f64>, Vector3<f64>);
    /// `Some((m, J))` if the mass matrix is exactly `diag(m I, 4 G^T J G)` (a rigid body
    /// with its frame at the centre of mass, `J` its inertia tensor in body axes): the
    /// tree elimination then solves the body's normalization-condensed system in closed
    /// form ([`crate::tree`]). Default `None`.
    fn rigid_inertia(&self) -> Option<(f64, nalgebra::Matrix3<f64>)> {
        None
    }
    /// Marker kinematics: position, velocity, Jacobian rows w.r.t. `q_b`, convective
    /// terms, for the marker's point and its three axes.
    fn marker_kinematics(&self, marker: &Marker, q: &[f64], qdot: &[f64], out: &mut MarkerState);
    /// The rates part of [`BodyDynamics::marker_kinematics`] at new rates `qdot` and the
    /// same `q` as the last full marker kinematics into `out`: `velocity`, `conv_pos`,
    /// `axes_dot`, `conv_axes`, from the position-level fields that call left
    /// (`position`, the Jacobians, `point_body`, `axes_body`), which stay as they are. The
    /// same values as the full kinematics at `(q, qdot)`, bit for bit: the projection's
    /// velocity stage uses it in place of a full evaluation. Default: the full kinematics.
    fn marker_rates(&self, marker: &Marker, q: &[f64], qdot: &[f64], out: &mut MarkerState) {
        self.marker_kinematics(marker, q, qdot, out)
    }
    /// The point part of [`BodyDynamics::marker_kinematics`] only (position, velocity,
    /// `jac_pos`, `conv_pos`; the axes are left as they were): for markers that no joint
    /// uses, since force elements attach to points. Default: the full kinematics.
    fn marker_point_kinematics(
        &self,
        marker: &Marker,
        q: &[f64],
        qdot: &[f64],
        out: &mut MarkerState,
    ) {
        self.marker_kinematics(marker, q, qdot, out)
    }
}

/// A body of the compiled model.
#[derive(Debug)]
pub struct Body {
    pub name: String,
    /// First index of this body's coordinates in the system vector `q`.
    pub offset: usize,
    pub dynamics: Box<dyn BodyDynamics>,
}

impl Body {
    pub fn n_coords(&self) -> usize {
        self.dynamics.n_coords()
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.n_coords()
    }
}
