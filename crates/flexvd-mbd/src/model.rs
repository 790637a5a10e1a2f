//! The compiled, immutable model (MuJoCo's mjModel): bodies with their coordinate
//! offsets, markers, joints with their constraint rows, force elements, the initial state
//! and the settings. Built once by [`ModelBuilder`] (directly, or from the TOML description
//! in [`crate::description`]); the solver never special-cases a body, joint or vehicle.

use crate::body::{Body, BodyDynamics, EULER_OFFSET};
use crate::force::ForceElement;
use crate::joint::{Joint, JointKind};
use crate::marker::Marker;
use crate::settings::Settings;
use crate::tree::{ConstraintSolver, TreePlan};
use nalgebra::{DVector, Vector3, Vector4};

/// Which side of a joint a body is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    I,
    J,
}

#[derive(Debug)]
pub struct Model {
    pub name: String,
    pub bodies: Vec<Body>,
    pub markers: Vec<Marker>,
    pub joints: Vec<Joint>,
    pub forces: Vec<Box<dyn ForceElement>>,
    /// Number of generalized coordinates.
    pub n_q: usize,
    /// Number of joint constraint equations (normalization constraints are per body and
    /// not counted here).
    pub n_c: usize,
    /// Initial state as described (before projection or equilibrium).
    pub q0: DVector<f64>,
    pub qdot0: DVector<f64>,
    /// For each body, the joints attached to it and on which side.
    pub attachments: Vec<Vec<(usize, Side)>>,
    /// Per marker: used by a joint (needs its axes); the others carry forces at points.
    pub joint_marker: Vec<bool>,
    pub settings: Settings,
    /// The bodies' elimination order when the joints form a tree (`None`: a closed loop).
    pub tree: Option<TreePlan>,
    /// Which linear solve [`crate::dynamics::forward`] and the projection use.
    pub constraint_solver: ConstraintSolver,
}

impl Model {
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.markers.iter().position(|m| m.name == name)
    }
    pub fn force_index(&self, name: &str) -> Option<usize> {
        self.forces.iter().position(|f| f.name() == name)
    }
    /// The tree elimination's plan, if the solve uses it: a tree plan exists and the
    /// solver is not [`ConstraintSolver::Schur`].
    pub fn tree_plan(&self) -> Option<&TreePlan> {
        match self.constraint_solver {
            ConstraintSolver::Auto => self.tree.as_ref(),
            ConstraintSolver::Schur => None,
        }
    }
    /// The linear solve in use: `"tree"` (the tree elimination) or `"schur"`.
    pub fn constraint_solve(&self) -> &'static str {
        if self.tree_plan().is_some() {
            "tree"
        } else {
            "schur"
        }
    }
    /// Largest body coordinate block.
    pub fn max_body_coords(&self) -> usize {
        self.bodies.iter().map(|b| b.n_coords()).max().unwrap_or(0)
    }
    /// Body and equation index of a system constraint row.
    pub fn joint_of_row(&self, row: usize) -> (usize, usize) {
        for (k, j) in self.joints.iter().enumerate() {
            if row >= j.row && row < j.row + j.n_equations() {
                return (k, row - j.row);
            }
        }
        (self.joints.len(), 0)
    }
}

/// Programmatic construction of a [`Model`]; names are checked unique by the caller
/// (the description compiler reports duplicates with their location).
pub struct ModelBuilder {
    name: String,
    bodies: Vec<Body>,
    q0: Vec<f64>,
    qdot0: Vec<f64>,
    markers: Vec<Marker>,
    joints: Vec<Joint>,
    forces: Vec<Box<dyn ForceElement>>,
    settings: Settings,
}

impl ModelBuilder {
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            bodies: vec![],
            q0: vec![],
            qdot0: vec![],
            markers: vec![],
            joints: vec![],
            forces: vec![],
            settings: Settings::default(),
        }
    }

    pub fn settings(&mut self, s: Settings) -> &mut Self {
        self.settings = s;
        self
    }

    /// Adds a body with its initial coordinates `q0 = [R, th, elastic]` and rates.
    /// Returns its index.
    pub fn add_body(
        &mut self,
        name: &str,
        dynamics: Box<dyn BodyDynamics>,
        q0: &[f64],
        qdot0: &[f64],
    ) -> usize {
        assert_eq!(q0.len(), dynamics.n_coords(), "q0 length of body {name}");
        assert_eq!(
            qdot0.len(),
            dynamics.n_coords(),
            "qdot0 length of body {name}"
        );
        let offset = self.q0.len();
        self.q0.extend_from_slice(q0);
        self.qdot0.extend_from_slice(qdot0);
        self.bodies.push(Body {
            name: name.to_string(),
            offset,
            dynamics,
        });
        self.bodies.len() - 1
    }

    /// Convenience for a rigid body: position, Euler parameters, linear velocity and
    /// inertial angular velocity.
    pub fn add_rigid_body(
        &mut self,
        name: &str,
        body: crate::body::rigid::RigidBody,
        position: Vector3<f64>,
        th: Vector4<f64>,
        velocity: Vector3<f64>,
        angular_velocity_inertial: Vector3<f64>,
    ) -> usize {
        let th = th.normalize();
        // thdot = 1/2 E^T w_inertial (since w_inertial = 2 E thdot and E E^T = I).
        let thd = crate::rotation::e_matrix(&th).transpose() * angular_velocity_inertial * 0.5;
        let mut q = [0.0; 7];
        let mut qd = [0.0; 7];
        q[..3].copy_from_slice(position.as_slice());
        q[EULER_OFFSET..7].copy_from_slice(th.as_slice());
        qd[..3].copy_from_slice(velocity.as_slice());
        qd[EULER_OFFSET..7].copy_from_slice(thd.as_slice());
        self.add_body(name, Box::new(body), &q, &qd)
    }

    pub fn add_marker(&mut self, marker: Marker) -> usize {
        self.markers.push(marker);
        self.markers.len() - 1
    }

    pub fn add_joint(
        &mut self,
        name: &str,
        kind: JointKind,
        marker_i: usize,
        marker_j: usize,
    ) -> usize {
        let body_i = self.markers[marker_i].body;
        let body_j = self.markers[marker_j].body;
        let row = self.joints.iter().map(|j| j.n_equations()).sum();
        self.joints.push(Joint {
            name: name.to_string(),
            kind,
            marker_i,
            marker_j,
            body_i,
            body_j,
            row,
        });
        self.joints.len() - 1
    }

    pub fn add_force(&mut self, f: Box<dyn ForceElement>) -> usize {
        self.forces.push(f);
        self.forces.len() - 1
    }

    pub fn marker_count(&self) -> usize {
        self.markers.len()
    }
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    pub fn build(self) -> Model {
        let n_q = self.q0.len();
        let n_c = self.joints.iter().map(|j| j.n_equations()).sum();
        let mut attachments = vec![Vec::new(); self.bodies.len()];
        for (k, j) in self.joints.iter().enumerate() {
            if let Some(b) = j.body_i {
                attachments[b].push((k, Side::I));
            }
            if let Some(b) = j.body_j {
                attachments[b].push((k, Side::J));
            }
        }
        let mut joint_marker = vec![false; self.markers.len()];
        for j in &self.joints {
            joint_marker[j.marker_i] = true;
            joint_marker[j.marker_j] = true;
        }
        let tree = TreePlan::new(
            self.bodies.iter().map(|b| b.range()).collect(),
            &self.joints,
        );
        Model {
            tree,
            constraint_solver: ConstraintSolver::Auto,
            joint_marker,
            name: self.name,
            bodies: self.bodies,
            markers: self.markers,
            joints: self.joints,
            forces: self.forces,
            n_q,
            n_c,
            q0: DVector::from_vec(self.q0),
            qdot0: DVector::from_vec(self.qdot0),
            attachments,
            settings: self.settings,
        }
    }
}
