//! Shared builders for the test models (each test file uses a subset).
#![allow(dead_code)]

use flexvd_mbd::body::rigid::RigidBody;
use flexvd_mbd::force::gravity::Gravity;
use flexvd_mbd::joint::JointKind;
use flexvd_mbd::marker::Marker;
use flexvd_mbd::settings::{Method, Settings};
use flexvd_mbd::{Model, ModelBuilder};
use nalgebra::{Matrix3, Vector3, Vector4};

pub fn marker(
    name: &str,
    body: Option<usize>,
    point: Vector3<f64>,
    z_axis: Vector3<f64>,
) -> Marker {
    let z = z_axis.normalize();
    let t = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (t - z * z.dot(&t)).normalize();
    let y = z.cross(&x);
    Marker {
        name: name.into(),
        body,
        point,
        axes: Matrix3::from_columns(&[x, y, z]),
        node: None,
    }
}

pub fn identity() -> Vector4<f64> {
    Vector4::new(1.0, 0.0, 0.0, 0.0)
}

/// Planar double pendulum in the x-z plane swinging about y: two uniform rods of length
/// `l`, mass `m`, revolute joints at ground origin and between the rods; gravity -z.
/// Initial angles from the downward vertical `a1`, `a2` (rad), at rest.
pub fn double_pendulum(a1: f64, a2: f64, method: Method, rtol: f64, atol: f64) -> Model {
    let (m, l) = (1.0, 1.0);
    let ic = m * l * l / 12.0;
    let inertia = Matrix3::from_diagonal(&Vector3::new(ic, ic, 1e-3 * ic));
    let mut b = ModelBuilder::new("double pendulum");
    let mut s = Settings::default();
    s.integrator.method = method;
    s.integrator.rtol = rtol;
    s.integrator.atol = atol;
    s.output.sample_rate = 50.0;
    b.settings(s);
    // Rod axis is body z; rotation about inertial y by angle a puts the rod tip at
    // (sin a, 0, -cos a) * l when the rod points along -z in its body frame.
    let th1 = flexvd_mbd::rotation::from_axis_angle(&Vector3::y(), -a1);
    let th2 = flexvd_mbd::rotation::from_axis_angle(&Vector3::y(), -a2);
    let d1 = Vector3::new(a1.sin(), 0.0, -a1.cos());
    let d2 = Vector3::new(a2.sin(), 0.0, -a2.cos());
    let r1 = d1 * (0.5 * l);
    let r2 = d1 * l + d2 * (0.5 * l);
    let rb = RigidBody { mass: m, inertia };
    let b1 = b.add_rigid_body(
        "rod1",
        rb.clone(),
        r1,
        th1,
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let b2 = b.add_rigid_body("rod2", rb, r2, th2, Vector3::zeros(), Vector3::zeros());
    let g0 = b.add_marker(marker("pivot0", None, Vector3::zeros(), Vector3::y()));
    let m1a = b.add_marker(marker(
        "rod1_top",
        Some(b1),
        Vector3::new(0.0, 0.0, 0.5 * l),
        Vector3::y(),
    ));
    let m1b = b.add_marker(marker(
        "rod1_tip",
        Some(b1),
        Vector3::new(0.0, 0.0, -0.5 * l),
        Vector3::y(),
    ));
    let m2a = b.add_marker(marker(
        "rod2_top",
        Some(b2),
        Vector3::new(0.0, 0.0, 0.5 * l),
        Vector3::y(),
    ));
    b.add_joint("hinge0", JointKind::Revolute, g0, m1a);
    b.add_joint("hinge1", JointKind::Revolute, m1b, m2a);
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g: Vector3::new(0.0, 0.0, -9.81),
    }));
    b.build()
}

/// A chain of `n` rods like [`double_pendulum`], all initially at angle `a`.
pub fn chain(n: usize, a: f64) -> Model {
    let (m, l) = (1.0, 1.0);
    let ic = m * l * l / 12.0;
    let inertia = Matrix3::from_diagonal(&Vector3::new(ic, ic, 1e-3 * ic));
    let mut b = ModelBuilder::new("chain");
    let th = flexvd_mbd::rotation::from_axis_angle(&Vector3::y(), -a);
    let d = Vector3::new(a.sin(), 0.0, -a.cos());
    let mut prev = b.add_marker(marker("pivot0", None, Vector3::zeros(), Vector3::y()));
    for k in 0..n {
        let r = d * (l * k as f64 + 0.5 * l);
        let bk = b.add_rigid_body(
            &format!("rod{k}"),
            RigidBody { mass: m, inertia },
            r,
            th,
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let top = b.add_marker(marker(
            &format!("rod{k}_top"),
            Some(bk),
            Vector3::new(0.0, 0.0, 0.5 * l),
            Vector3::y(),
        ));
        b.add_joint(&format!("hinge{k}"), JointKind::Revolute, prev, top);
        prev = b.add_marker(marker(
            &format!("rod{k}_tip"),
            Some(bk),
            Vector3::new(0.0, 0.0, -0.5 * l),
            Vector3::y(),
        ));
    }
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g: Vector3::new(0.0, 0.0, -9.81),
    }));
    b.build()
}
