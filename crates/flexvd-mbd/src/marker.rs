//! Markers: body-attached points with a frame, the only thing joints and force
//! elements attach to. The model stores the geometry ([`Marker`]); the data stores the
//! kinematics at the current state ([`MarkerState`]), filled by the owning body kind
//! (so a flexible body can add nodal translational and rotational mode rows).

use nalgebra::{Matrix3, Matrix3xX, Vector3};

/// Geometry of a marker (immutable, part of the model).
#[derive(Debug, Clone)]
pub struct Marker {
    pub name: String,
    /// Owning body index; `None` for ground (then `point` and `axes` are inertial).
    pub body: Option<usize>,
    /// Undeformed position in the body frame (inertial for ground).
    pub point: Vector3<f64>,
    /// Columns: the marker's x, y, z unit axes in the body frame. A joint axis is z.
    pub axes: Matrix3<f64>,
    /// FE node the marker sits on (flexible bodies, issue 4); `None` on rigid bodies.
    pub node: Option<usize>,
}

/// Kinematics of a marker at the current state (one per marker, preallocated).
/// With `q_b` the owning body's coordinates: `r = position`, `rdot = jac_pos qdot_b`,
/// `rddot = jac_pos qddot_b + conv_pos`; likewise for each axis.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerState {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// d r / d q_b (3 x n_b).
    pub jac_pos: Matrix3xX<f64>,
    /// Convective acceleration `(jac_pos qdot_b)_q qdot_b` (enters `gamma`).
    pub conv_pos: Vector3<f64>,
    /// Inertial directions of the marker's x, y, z axes.
    pub axes: [Vector3<f64>; 3],
    pub axes_dot: [Vector3<f64>; 3],
    pub jac_axes: [Matrix3xX<f64>; 3],
    pub conv_axes: [Vector3<f64>; 3],
    /// The point and the axes in the body frame, deformed (a flexible body's `u` and
    /// `v`), as the last position-level kinematics found them: what an update of the
    /// rates alone reads ([`crate::body::BodyDynamics::marker_rates`]).
    pub point_body: Vector3<f64>,
    pub axes_body: [Vector3<f64>; 3],
}

impl MarkerState {
    pub fn new(n_body_coords: usize) -> Self {
        let z = Matrix3xX::zeros(n_body_coords);
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            jac_pos: z.clone(),
            conv_pos: Vector3::zeros(),
            axes: [Vector3::x(), Vector3::y(), Vector3::z()],
            axes_dot: [Vector3::zeros(); 3],
            jac_axes: [z.clone(), z.clone(), z],
            conv_axes: [Vector3::zeros(); 3],
            point_body: Vector3::zeros(),
            axes_body: [Vector3::x(), Vector3::y(), Vector3::z()],
        }
    }

    /// A ground marker: fixed point and axes, no coordinates.
    pub fn set_ground(&mut self, m: &Marker) {
        self.position = m.point;
        self.velocity = Vector3::zeros();
        self.conv_pos = Vector3::zeros();
        for k in 0..3 {
            self.axes[k] = m.axes.column(k).into_owned();
            self.axes_dot[k] = Vector3::zeros();
            self.conv_axes[k] = Vector3::zeros();
        }
    }
}
