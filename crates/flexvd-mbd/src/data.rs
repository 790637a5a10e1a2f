//! Per-state buffers (MuJoCo's mjData): the state, everything the equations of motion
//! compute from it, and all scratch space, allocated once from the model so that no
//! evaluation allocates. Each field says which stage of [`crate::dynamics`] fills it.

use crate::joint::JointState;
use crate::marker::MarkerState;
use crate::model::Model;
use crate::tree::TreeFactor;
use nalgebra::{DMatrix, DVector};

#[derive(Debug, Clone)]
pub struct Data {
    pub t: f64,
    /// Generalized coordinates (n_q) and their rates: the state.
    pub q: DVector<f64>,
    pub qdot: DVector<f64>,
    /// Accelerations (n_q): `forward`.
    pub qddot: DVector<f64>,
    /// Joint multipliers (n_c), sign convention `M qddot + Phi_q^T lambda = Q`: `forward`.
    pub lambda: DVector<f64>,
    /// Marker kinematics: `kinematics`.
    pub markers: Vec<MarkerState>,
    /// Joint constraint values and Jacobian blocks: `constraints`.
    pub joints: Vec<JointState>,
    /// Primary value of every force element (spring tension, ...): `forward`.
    pub force_values: Vec<f64>,
    /// Generalized applied + quadratic-velocity + internal forces (n_q): `forward`.
    pub generalized_forces: DVector<f64>,
    /// Per body: the mass matrix `M_b` (`assemble_forces`), then on the Schur path the
    /// Cholesky factor of `M_b + k th th^T` (lower triangle): `forward`.
    pub(crate) mass_factor: Vec<DMatrix<f64>>,
    /// Per body: `u = (M + k c c^T)^-1 c` with `c` the normalization gradient, and `c.u`.
    pub(crate) norm_u: Vec<DVector<f64>>,
    pub(crate) norm_sigma: Vec<f64>,
    /// Per joint: `P_b J^T` for the body on side i / j (n_b x m), P the body's
    /// normalization-constrained inverse mass: `forward`, reused by `projection`.
    pub(crate) y_i: Vec<DMatrix<f64>>,
    pub(crate) y_j: Vec<DMatrix<f64>>,
    /// Schur complement `Phi_q P Phi_q^T` (n_c x n_c), factored in place: `forward`.
    pub(crate) schur: DMatrix<f64>,
    /// True once `schur`, `y_i`, `y_j` (or, with `tree_factor`, the tree elimination's
    /// factor) hold a valid factorization (projection needs it).
    pub(crate) factor_valid: bool,
    /// The valid factorization is the tree elimination's, `tree` (`forward`; it keeps its
    /// own copies of the articulated masses' factors, `mass_factor` keeps the bodies'
    /// mass matrices).
    pub(crate) tree_factor: bool,
    pub(crate) tree: TreeFactor,
    pub(crate) rhs_c: Vec<f64>,
    pub(crate) scratch: Vec<f64>,
    /// `qdot` as the projection found it (n_q): `projection`.
    pub(crate) qdot_saved: DVector<f64>,
    /// `[q; qdot]` (2 n_q) at which the projection left the joints' markers and `joints`
    /// evaluated, valid while `joints_at_valid` (cleared by every stage that writes them):
    /// `forward` at that very state skips recomputing them (the same numbers).
    pub(crate) joints_at: Vec<f64>,
    pub(crate) joints_at_valid: bool,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let markers = model
            .markers
            .iter()
            .map(|m| MarkerState::new(m.body.map(|b| model.bodies[b].n_coords()).unwrap_or(0)))
            .collect();
        let nb = |b: Option<usize>| b.map(|b| model.bodies[b].n_coords()).unwrap_or(0);
        let joints = model
            .joints
            .iter()
            .map(|j| JointState::new(j.n_equations(), nb(j.body_i), nb(j.body_j)))
            .collect();
        let y_i = model
            .joints
            .iter()
            .map(|j| DMatrix::zeros(nb(j.body_i), j.n_equations()))
            .collect();
        let y_j = model
            .joints
            .iter()
            .map(|j| DMatrix::zeros(nb(j.body_j), j.n_equations()))
            .collect();
        let mut data = Self {
            t: 0.0,
            q: model.q0.clone(),
            qdot: model.qdot0.clone(),
            qddot: DVector::zeros(model.n_q),
            lambda: DVector::zeros(model.n_c),
            markers,
            joints,
            force_values: vec![0.0; model.forces.len()],
            generalized_forces: DVector::zeros(model.n_q),
            mass_factor: model
                .bodies
                .iter()
                .map(|b| DMatrix::zeros(b.n_coords(), b.n_coords()))
                .collect(),
            norm_u: model
                .bodies
                .iter()
                .map(|b| DVector::zeros(b.n_coords()))
                .collect(),
            norm_sigma: vec![1.0; model.bodies.len()],
            y_i,
            y_j,
            schur: DMatrix::zeros(model.n_c, model.n_c),
            factor_valid: false,
            tree_factor: false,
            tree: TreeFactor::new(model.tree.as_ref(), &model.bodies, &model.joints, model.n_q),
            rhs_c: vec![0.0; model.n_c],
            // A body block's worth of right-hand sides per joint side (forward), or n_c.
            scratch: vec![
                0.0;
                (model.max_body_coords()
                    * model
                        .joints
                        .iter()
                        .map(|j| j.n_equations())
                        .max()
                        .unwrap_or(1))
                .max(model.n_c)
            ],
            qdot_saved: DVector::zeros(model.n_q),
            joints_at: vec![0.0; 2 * model.n_q],
            joints_at_valid: false,
        };
        data.t = 0.0;
        data
    }

    /// Record that the joints' markers and `joints` now hold the current state's values.
    pub(crate) fn mark_joints_evaluated(&mut self) {
        let n = self.q.len();
        self.joints_at[..n].copy_from_slice(self.q.as_slice());
        self.joints_at[n..].copy_from_slice(self.qdot.as_slice());
        self.joints_at_valid = true;
    }

    /// The joints' markers and `joints` hold the current state's values (bit for bit the
    /// state the projection left them at).
    pub(crate) fn joints_evaluated(&self) -> bool {
        let n = self.q.len();
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        self.joints_at_valid
            && same(&self.joints_at[..n], self.q.as_slice())
            && same(&self.joints_at[n..], self.qdot.as_slice())
    }
}
