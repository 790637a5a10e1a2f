//! Euler-parameter kinematics (docs/theory.md sec. 1): the rotation matrix `A`, the
//! matrices `E` and `G`, and the exact partial derivative of a rotated body-fixed
//! vector with respect to the Euler parameters. Owns no state; every function is pure.
//!
//! The solver uses the *exact* partial `d(A a)/d th` (valid in every direction of `th`,
//! also off the unit sphere), so constraint Jacobians and spring forces are true
//! gradients and can be checked by finite differences in all directions. The
//! difference to the tangent-only form `-2 A a~ G` lies along `th` and is absorbed by
//! the normalization multiplier.

use nalgebra::{Matrix3, Matrix3x4, Vector3, Vector4};

/// Skew matrix `a~` with `a~ b = a x b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation matrix body -> inertial, `A = (2 th0^2 - 1) I + 2 (e e^T + th0 e~)`.
/// Not orthogonal if `|th| != 1`; the normalization constraint keeps `|th| = 1`.
pub fn rotation_matrix(th: &Vector4<f64>) -> Matrix3<f64> {
    let th0 = th[0];
    let e = Vector3::new(th[1], th[2], th[3]);
    Matrix3::identity() * (2.0 * th0 * th0 - 1.0) + (e * e.transpose() + skew(&e) * th0) * 2.0
}

/// `E = [-e, e~ + th0 I]` (3x4, linear in `th`): inertial angular velocity `2 E thdot`.
pub fn e_matrix(th: &Vector4<f64>) -> Matrix3x4<f64> {
    let e = Vector3::new(th[1], th[2], th[3]);
    let s = skew(&e) + Matrix3::identity() * th[0];
    let mut m = Matrix3x4::zeros();
    m.set_column(0, &(-e));
    m.fixed_view_mut::<3, 3>(0, 1).copy_from(&s);
    m
}

/// `G = [-e, -e~ + th0 I]` (3x4, linear in `th`): body angular velocity `w = 2 G thdot`.
pub fn g_matrix(th: &Vector4<f64>) -> Matrix3x4<f64> {
    let e = Vector3::new(th[1], th[2], th[3]);
    let s = -skew(&e) + Matrix3::identity() * th[0];
    let mut m = Matrix3x4::zeros();
    m.set_column(0, &(-e));
    m.fixed_view_mut::<3, 3>(0, 1).copy_from(&s);
    m
}

/// Exact partial derivative `B(th, a) = d(A(th) a)/d th` (3x4) for a body-fixed `a`.
/// It is linear in `th`, hence `d/dt (A a) = B(th, a) thdot` and the convective term
/// `(B(th, a) thdot)_th thdot = B(thdot, a) thdot` (used for `gamma`).
/// On `|th| = 1` it equals docs/theory.md's `-2 A a~ G + 2 A a th^T` plus `2 a th^T`: that form
/// differentiates the homogeneous extension `A = E G^T`, this one the `(2 th0^2 - 1)` form
/// above; the two differ only along `th` (absorbed by the normalization multiplier).
pub fn rotated_vector_partial(th: &Vector4<f64>, a: &Vector3<f64>) -> Matrix3x4<f64> {
    let th0 = th[0];
    let e = Vector3::new(th[1], th[2], th[3]);
    let mut m = Matrix3x4::zeros();
    // d/d th0 of (2 th0^2 - 1) a + 2 th0 e x a
    m.set_column(0, &(a * (4.0 * th0) + e.cross(a) * 2.0));
    // d/d e of 2 e (e.a) + 2 th0 e x a
    let de =
        Matrix3::identity() * (2.0 * e.dot(a)) + e * a.transpose() * 2.0 - skew(a) * (2.0 * th0);
    m.fixed_view_mut::<3, 3>(0, 1).copy_from(&de);
    m
}

/// `B(th, a) x` (see [`rotated_vector_partial`]) without forming `B`:
/// `4 th0 x0 a + 2 x0 (e x a) + 2 (e . a) x_e + 2 (x_e . a) e + 2 th0 (x_e x a)`.
/// The same up to round-off; fewer operations where only the product is needed.
pub fn rotated_vector_rate(th: &Vector4<f64>, x: &Vector4<f64>, a: &Vector3<f64>) -> Vector3<f64> {
    let e = Vector3::new(th[1], th[2], th[3]);
    let xe = Vector3::new(x[1], x[2], x[3]);
    a * (4.0 * th[0] * x[0])
        + e.cross(a) * (2.0 * x[0])
        + xe * (2.0 * e.dot(a))
        + e * (2.0 * xe.dot(a))
        + xe.cross(a) * (2.0 * th[0])
}

/// The convective term `B(x, a) x` of a body-fixed vector `a` at Euler-parameter rate
/// `x` ([`rotated_vector_rate`] with `th = x`):
/// `4 x0^2 a + 4 x0 (x_e x a) + 4 (x_e . a) x_e`.
pub fn rotated_vector_convective(x: &Vector4<f64>, a: &Vector3<f64>) -> Vector3<f64> {
    let xe = Vector3::new(x[1], x[2], x[3]);
    (a * x[0] + xe.cross(a)) * (4.0 * x[0]) + xe * (4.0 * xe.dot(a))
}

/// Euler parameters of a rotation by `angle` (rad) about unit `axis`.
pub fn from_axis_angle(axis: &Vector3<f64>, angle: f64) -> Vector4<f64> {
    let n = axis.normalize();
    let (s, c) = (0.5 * angle).sin_cos();
    Vector4::new(c, n.x * s, n.y * s, n.z * s)
}

/// Euler parameters of a proper rotation matrix (Shepperd's method picks the largest
/// pivot so the result is accurate for every rotation).
pub fn from_rotation_matrix(a: &Matrix3<f64>) -> Vector4<f64> {
    let tr = a.trace();
    let cands = [tr, a[(0, 0)], a[(1, 1)], a[(2, 2)]];
    let mut k = 0;
    for i in 1..4 {
        if cands[i] > cands[k] {
            k = i;
        }
    }
    let th = match k {
        0 => {
            let t0 = 0.5 * (1.0 + tr).sqrt();
            let f = 0.25 / t0;
            Vector4::new(
                t0,
                (a[(2, 1)] - a[(1, 2)]) * f,
                (a[(0, 2)] - a[(2, 0)]) * f,
                (a[(1, 0)] - a[(0, 1)]) * f,
            )
        }
        1 => {
            let t1 = 0.5 * (1.0 + 2.0 * a[(0, 0)] - tr).sqrt();
            let f = 0.25 / t1;
            Vector4::new(
                (a[(2, 1)] - a[(1, 2)]) * f,
                t1,
                (a[(0, 1)] + a[(1, 0)]) * f,
                (a[(0, 2)] + a[(2, 0)]) * f,
            )
        }
        2 => {
            let t2 = 0.5 * (1.0 + 2.0 * a[(1, 1)] - tr).sqrt();
            let f = 0.25 / t2;
            Vector4::new(
                (a[(0, 2)] - a[(2, 0)]) * f,
                (a[(0, 1)] + a[(1, 0)]) * f,
                t2,
                (a[(1, 2)] + a[(2, 1)]) * f,
            )
        }
        _ => {
            let t3 = 0.5 * (1.0 + 2.0 * a[(2, 2)] - tr).sqrt();
            let f = 0.25 / t3;
            Vector4::new(
                (a[(1, 0)] - a[(0, 1)]) * f,
                (a[(0, 2)] + a[(2, 0)]) * f,
                (a[(1, 2)] + a[(2, 1)]) * f,
                t3,
            )
        }
    };
    if th[0] < 0.0 { -th } else { th }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_products_equal_the_partial_times_the_rate() {
        // Off the unit sphere too: both forms are exact for every th. Tolerance: a few
        // ulps of the terms' size (|th| |x| |a| ~ 1 here), the same sums in other orders.
        let th = Vector4::new(0.3, -0.5, 0.7, 0.2) * 1.3;
        let x = Vector4::new(-1.1, 0.4, 2.0, -0.6);
        let a = Vector3::new(0.25, -1.5, 0.8);
        let b = rotated_vector_partial(&th, &a) * x;
        assert!((rotated_vector_rate(&th, &x, &a) - b).norm() < 1e-14 * b.norm());
        let c = rotated_vector_partial(&x, &a) * x;
        assert!((rotated_vector_convective(&x, &a) - c).norm() < 1e-14 * c.norm());
        assert!((rotated_vector_rate(&x, &x, &a) - c).norm() < 1e-14 * c.norm());
        // Not vacuous: the terms are of order one.
        assert!(b.norm() > 0.5 && c.norm() > 0.5);
    }

    #[test]
    fn identities_hold_at_a_unit_th() {
        let th = Vector4::new(0.3, -0.5, 0.7, 0.2).normalize();
        let a = rotation_matrix(&th);
        // Round-off level: every identity is exact algebra on a unit th.
        assert!((a * a.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((e_matrix(&th) * g_matrix(&th).transpose() - a).norm() < 1e-14);
        assert!((g_matrix(&th) * th).norm() < 1e-15);
        assert!((g_matrix(&th) * g_matrix(&th).transpose() - Matrix3::identity()).norm() < 1e-14);
        let back = from_rotation_matrix(&a);
        assert!((back - th).norm() < 1e-14);
    }
}
