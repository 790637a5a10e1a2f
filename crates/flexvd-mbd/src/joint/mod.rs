//! Joints (docs/theory.md sec. 5, paper eqns 15-19): each kind is a list of two primitive
//! constraint equations between marker `i` and marker `j`:
//! - point coincidence `r_j - r_i = 0` (3 rows, [`primitives::point`]);
//! - perpendicularity `a_i . b_j = 0` of two marker axes (1 row, [`primitives::dot`]).
//!
//! Spherical = point. Revolute = point + `h1_i . v_j = 0`, `h2_i . v_j = 0` with `h1, h2`
//! the x, y axes of marker i and `v` the z axis of marker j: the always well-conditioned
//! form of sec. 5 (no choice of two of the three cross-product components). Fixed =
//! point + `x_i.y_j = x_i.z_j = y_i.z_j = 0` (aligned frames).

pub mod primitives;

use crate::marker::MarkerState;
use nalgebra::DMatrix;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Spherical,
    Revolute,
    Fixed,
}

/// One primitive equation block.
#[derive(Debug, Clone, Copy)]
pub enum Primitive {
    Point,
    /// Axis index of marker i, axis index of marker j (0 = x, 1 = y, 2 = z).
    Dot(usize, usize),
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Spherical => "spherical",
            JointKind::Revolute => "revolute",
            JointKind::Fixed => "fixed",
        }
    }
    pub fn primitives(self) -> &'static [Primitive] {
        match self {
            JointKind::Spherical => &[Primitive::Point],
            JointKind::Revolute => &[Primitive::Point, Primitive::Dot(0, 2), Primitive::Dot(1, 2)],
            JointKind::Fixed => &[
                Primitive::Point,
                Primitive::Dot(0, 1),
                Primitive::Dot(0, 2),
                Primitive::Dot(1, 2),
            ],
        }
    }
    pub fn n_equations(self) -> usize {
        self.primitives()
            .iter()
            .map(|p| match p {
                Primitive::Point => 3,
                Primitive::Dot(..) => 1,
            })
            .sum()
    }
}

/// A joint of the compiled model between markers `marker_i` and `marker_j`.
#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub marker_i: usize,
    pub marker_j: usize,
    /// Bodies of the two markers (`None` = ground), copied for the assembly.
    pub body_i: Option<usize>,
    pub body_j: Option<usize>,
    /// First row of this joint in the system constraint vector.
    pub row: usize,
}

impl Joint {
    pub fn n_equations(&self) -> usize {
        self.kind.n_equations()
    }
}

/// Constraint values and derivatives of one joint at the current state (preallocated).
#[derive(Debug, Clone)]
pub struct JointState {
    /// `Phi` (m).
    pub phi: Vec<f64>,
    /// `Phidot = Phi_q qdot` (m).
    pub phi_dot: Vec<f64>,
    /// `gamma = -(Phi_q qdot)_q qdot` (m).
    pub gamma: Vec<f64>,
    /// `Phi_q` restricted to body i (m x n_i) and body j (m x n_j); 0 columns on ground.
    pub jac_i: DMatrix<f64>,
    pub jac_j: DMatrix<f64>,
}

impl JointState {
    pub fn new(m: usize, n_i: usize, n_j: usize) -> Self {
        Self {
            phi: vec![0.0; m],
            phi_dot: vec![0.0; m],
            gamma: vec![0.0; m],
            jac_i: DMatrix::zeros(m, n_i),
            jac_j: DMatrix::zeros(m, n_j),
        }
    }
}

/// Evaluate a joint from its markers' kinematics.
pub fn evaluate(kind: JointKind, mi: &MarkerState, mj: &MarkerState, out: &mut JointState) {
    let mut row = 0;
    for p in kind.primitives() {
        match *p {
            Primitive::Point => {
                primitives::point(mi, mj, row, out);
                row += 3;
            }
            Primitive::Dot(a, b) => {
                primitives::dot(mi, a, mj, b, row, out);
                row += 1;
            }
        }
    }
}

/// The rates part of [`evaluate`] (`phi_dot`, `gamma`), after new marker rates at the same
/// positions: the same values as [`evaluate`] would give, `phi` and the Jacobian blocks
/// left as they are.
pub fn evaluate_rates(kind: JointKind, mi: &MarkerState, mj: &MarkerState, out: &mut JointState) {
    let mut row = 0;
    for p in kind.primitives() {
        match *p {
            Primitive::Point => {
                primitives::point_rates(mi, mj, row, out);
                row += 3;
            }
            Primitive::Dot(a, b) => {
                primitives::dot_rates(mi, a, mj, b, row, out);
                row += 1;
            }
        }
    }
}
