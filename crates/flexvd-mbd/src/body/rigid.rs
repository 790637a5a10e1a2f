//! Rigid body with its frame at the centre of mass (docs/theory.md sec. 1 and 3 with no
//! modes): `M = diag(m I, 4 G^T J G)`, `Q_v,th = -8 Gdot^T J G thdot` (the Lagrange
//! form; it differs from `2 G^T (-w~ J w)` only along `th`, which the normalization
//! multiplier absorbs).

use super::{BodyDynamics, EULER_OFFSET};
use crate::marker::{Marker, MarkerState};
use crate::rotation::{
    g_matrix, rotated_vector_convective, rotated_vector_partial, rotation_matrix,
};
use nalgebra::{DMatrix, Matrix3, Matrix3x4, Vector3, Vector4};

#[derive(Debug, Clone)]
pub struct RigidBody {
    pub mass: f64,
    /// Inertia tensor about the centre of mass, body frame (symmetric positive definite).
    pub inertia: Matrix3<f64>,
}

fn th_of(q: &[f64]) -> Vector4<f64> {
    Vector4::new(
        q[EULER_OFFSET],
        q[EULER_OFFSET + 1],
        q[EULER_OFFSET + 2],
        q[EULER_OFFSET + 3],
    )
}

impl RigidBody {
    /// Body angular velocity `w = 2 G thdot`.
    pub fn body_angular_velocity(q: &[f64], qdot: &[f64]) -> Vector3<f64> {
        g_matrix(&th_of(q)) * th_of(qdot) * 2.0
    }
}

impl BodyDynamics for RigidBody {
    fn kind(&self) -> &'static str {
        "rigid"
    }
    fn n_coords(&self) -> usize {
        7
    }
    fn rigid_inertia(&self) -> Option<(f64, Matrix3<f64>)> {
        Some((self.mass, self.inertia))
    }
    fn mass_matrix(&self, q: &[f64], m: &mut DMatrix<f64>) {
        m.as_mut_slice().fill(0.0);
        for i in 0..3 {
            m[(i, i)] = self.mass;
        }
        let g = g_matrix(&th_of(q));
        let mtt = g.transpose() * self.inertia * g * 4.0;
        m.fixed_view_mut::<4, 4>(3, 3).copy_from(&mtt);
    }
    fn quadratic_velocity_forces(&self, q: &[f64], qdot: &[f64], out: &mut [f64]) {
        let th = th_of(q);
        let thd = th_of(qdot);
        let w = g_matrix(&th) * thd * 2.0;
        // Q_v,th = -8 Gdot^T J G thdot = -4 Gdot^T J w with Gdot = G(thdot).
        let qv = g_matrix(&thd).transpose() * (self.inertia * w) * -4.0;
        out[..3].fill(0.0);
        out[3..7].copy_from_slice(qv.as_slice());
    }
    fn add_gravity_forces(&self, _q: &[f64], g: &Vector3<f64>, out: &mut [f64]) {
        for i in 0..3 {
            out[i] += self.mass * g[i];
        }
    }
    fn gravity_potential(&self, q: &[f64], g: &Vector3<f64>) -> f64 {
        -self.mass * g.dot(&Vector3::new(q[0], q[1], q[2]))
    }
    fn kinetic_energy(&self, q: &[f64], qdot: &[f64]) -> f64 {
        let v = Vector3::new(qdot[0], qdot[1], qdot[2]);
        let w = Self::body_angular_velocity(q, qdot);
        0.5 * self.mass * v.norm_squared() + 0.5 * w.dot(&(self.inertia * w))
    }
    fn momentum(&self, q: &[f64], qdot: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let r = Vector3::new(q[0], q[1], q[2]);
        let p = Vector3::new(qdot[0], qdot[1], qdot[2]) * self.mass;
        let w = Self::body_angular_velocity(q, qdot);
        let a = rotation_matrix(&th_of(q));
        (p, r.cross(&p) + a * (self.inertia * w))
    }
    fn marker_kinematics(&self, marker: &Marker, q: &[f64], qdot: &[f64], out: &mut MarkerState) {
        self.marker_point_kinematics(marker, q, qdot, out);
        let th = th_of(q);
        let thd = th_of(qdot);
        let a = rotation_matrix(&th);
        for k in 0..3 {
            let v = marker.axes.column(k).into_owned();
            let bv = rotated_vector_partial(&th, &v);
            out.axes[k] = a * v;
            out.axes_dot[k] = bv * thd;
            // Every column written: none on R, B on th.
            let jac = &mut out.jac_axes[k];
            jac.fixed_view_mut::<3, 3>(0, 0).fill(0.0);
            jac.fixed_view_mut::<3, 4>(0, 3).copy_from(&bv);
            out.conv_axes[k] = rotated_vector_convective(&thd, &v);
            out.axes_body[k] = v;
        }
    }
    fn marker_point_kinematics(
        &self,
        marker: &Marker,
        q: &[f64],
        qdot: &[f64],
        out: &mut MarkerState,
    ) {
        // Every Jacobian column is written below (no zero-fill first): the block is 3 x 7.
        debug_assert_eq!(out.jac_pos.ncols(), 7);
        let th = th_of(q);
        let thd = th_of(qdot);
        let a = rotation_matrix(&th);
        let u = marker.point;
        let b = rotated_vector_partial(&th, &u);
        out.position = Vector3::new(q[0], q[1], q[2]) + a * u;
        let bthd = b * thd;
        out.velocity = Vector3::new(qdot[0], qdot[1], qdot[2]) + bthd;
        // Every column written (the block is 3 x 7): I on R, B on th.
        out.jac_pos
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        out.jac_pos.fixed_view_mut::<3, 4>(0, 3).copy_from(&b);
        out.conv_pos = rotated_vector_convective(&thd, &u);
        out.point_body = u;
    }
    fn marker_rates(&self, marker: &Marker, _q: &[f64], qdot: &[f64], out: &mut MarkerState) {
        // The full kinematics' expressions, with B (and each axis' B) read back from the
        // Jacobians' th columns, where that call stored them.
        let thd = th_of(qdot);
        let b: Matrix3x4<f64> = out.jac_pos.fixed_view::<3, 4>(0, 3).into_owned();
        let bthd = b * thd;
        out.velocity = Vector3::new(qdot[0], qdot[1], qdot[2]) + bthd;
        out.conv_pos = rotated_vector_convective(&thd, &marker.point);
        for k in 0..3 {
            let v = marker.axes.column(k).into_owned();
            let bv: Matrix3x4<f64> = out.jac_axes[k].fixed_view::<3, 4>(0, 3).into_owned();
            out.axes_dot[k] = bv * thd;
            out.conv_axes[k] = rotated_vector_convective(&thd, &v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`BodyDynamics::marker_rates`] after the full kinematics at `(q, qdot_1)`, for new
    /// rates `qdot_2`, gives every field the full kinematics at `(q, qdot_2)` gives, to the
    /// bit (the projection's velocity stage relies on it); off the unit sphere and with an
    /// unsymmetric marker, so that no term vanishes by accident.
    #[test]
    fn marker_rates_are_the_full_kinematics_rates() {
        let body = RigidBody {
            mass: 2.0,
            inertia: Matrix3::new(1.0, 0.1, 0.0, 0.1, 2.0, 0.2, 0.0, 0.2, 3.0),
        };
        let axes = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.7).into_inner();
        let m = Marker {
            name: "m".into(),
            body: Some(0),
            point: Vector3::new(0.3, -0.2, 0.5),
            axes,
            node: None,
        };
        let q = [0.1, -0.4, 2.0, 0.9, 0.2, -0.3, 0.25];
        let qd1 = [0.5, 0.1, -0.2, 0.03, -0.4, 0.7, 0.2];
        let qd2 = [-1.5, 0.6, 0.2, -0.3, 0.1, 0.45, -0.6];
        let mut rates = MarkerState::new(7);
        body.marker_kinematics(&m, &q, &qd1, &mut rates);
        let before = rates.clone();
        body.marker_rates(&m, &q, &qd2, &mut rates);
        let mut full = MarkerState::new(7);
        body.marker_kinematics(&m, &q, &qd2, &mut full);
        assert_eq!(rates, full);
        assert_ne!(rates.velocity, before.velocity, "the rates did change");
        assert_ne!(rates.conv_axes, before.conv_axes);
    }
}
