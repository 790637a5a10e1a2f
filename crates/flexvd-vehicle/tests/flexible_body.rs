//! The flexible body against independent computations (docs/theory.md sec. 11):
//! finite differences of its kinetic energy (mass matrix, Lagrange-form quadratic-velocity
//! forces), a brute-force sum over the chassis quadrature points, finite differences of
//! nodal marker kinematics (points and revolute axes carrying the nodal rotation), and
//! gravity as minus the gradient of its potential. States are random with nonzero `p`,
//! `pdot` and `|th| != 1`: every formula is exact everywhere, so every direction is checked.

use flexvd_fem::{Chassis, PrepSettings, prepare};
use flexvd_files::ModesFile;
use flexvd_mbd::body::BodyDynamics;
use flexvd_mbd::marker::{Marker, MarkerState};
use flexvd_mbd::rotation::{rotated_vector_partial, rotation_matrix};
use flexvd_vehicle::flexible::{FlexibleBody, MaterialDamping};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Vector3, Vector4};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn modes(n: usize) -> ModesFile {
    prepare(
        &Chassis::dune_buggy(),
        &PrepSettings {
            modes: n,
            ..Default::default()
        },
    )
    .expect("modes")
    .file
}

fn body(file: &ModesFile) -> FlexibleBody {
    FlexibleBody::from_modes_file(file, None, MaterialDamping::Modal { ratio: 0.05 }).unwrap()
}

/// Random state: R, rates O(1); th off the unit sphere; p O(0.3) (mass-normalized modes
/// of a 989 kg body: p = 0.3 is a nodal deflection of ~1 cm, far beyond the runs'),
/// pdot O(3).
fn random_state(r: &mut StdRng, nm: usize) -> (Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..7 + nm).map(|_| r.random_range(-1.0..1.0)).collect();
    let mut qd: Vec<f64> = (0..7 + nm).map(|_| r.random_range(-1.0..1.0)).collect();
    for a in 0..nm {
        q[7 + a] *= 0.3;
        qd[7 + a] *= 3.0;
    }
    (q, qd)
}

#[test]
fn mass_matrix_and_quadratic_velocity_forces_match_the_kinetic_energy() {
    let file = modes(4);
    let b = body(&file);
    let n = b.n_coords();
    let mut r = StdRng::seed_from_u64(11);
    for _ in 0..10 {
        let (q, qd) = random_state(&mut r, 4);
        let mut m = DMatrix::zeros(n, n);
        b.mass_matrix(&q, &mut m);
        let mut qv = vec![0.0; n];
        b.quadratic_velocity_forces(&q, &qd, &mut qv);
        // The combined call (what the solver uses, sharing W_a and the moments) gives the
        // very numbers of the two checked below: the same arithmetic, so compared exactly;
        // NaN-filled outputs show that it writes every entry.
        let (mut m2, mut qv2) = (DMatrix::from_element(n, n, f64::NAN), vec![f64::NAN; n]);
        b.mass_matrix_and_velocity_forces(&q, &qd, &mut m2, &mut qv2);
        assert!(m2 == m && qv2 == qv, "the combined call differs");
        let t = |q: &[f64], qd: &[f64]| b.kinetic_energy(q, qd);
        let shift = |v: &[f64], i: usize, h: f64| {
            let mut w = v.to_vec();
            w[i] += h;
            w
        };
        // T is quadratic in qdot: central differences of T give M qdot to round-off.
        let h = 1e-4;
        let pm = |q: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| (t(q, &shift(&qd, i, h)) - t(q, &shift(&qd, i, -h))) / (2.0 * h))
                .collect()
        };
        let mqd = &m * DVector::from_column_slice(&qd);
        let scale = m.amax() * 3.0;
        let p0 = pm(&q);
        for i in 0..n {
            // Round-off of T ~ 1e-16 * T(~1e3) / h relative to |M qdot| ~ 1e3.
            assert!(
                (p0[i] - mqd[i]).abs() < 1e-8 * scale,
                "M qdot row {i}: {} vs {}",
                p0[i],
                mqd[i]
            );
        }
        assert!((&m - m.transpose()).amax() < 1e-12 * m.amax());
        assert!(
            (0.5 * qd.iter().zip(mqd.iter()).map(|(a, b)| a * b).sum::<f64>() - t(&q, &qd)).abs()
                < 1e-10 * t(&q, &qd).abs().max(1.0)
        );
        // Lagrange: M qddot - Q_v = d/dt(T_qdot) - T_q; with qddot = 0 the left side is -Q_v.
        let h2 = 1e-5;
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + b * h2).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - b * h2).collect();
        let (pp, pmm) = (pm(&qp), pm(&qm));
        let qscale = qv.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for i in 0..n {
            let dpdt = (pp[i] - pmm[i]) / (2.0 * h2);
            let tq = (t(&shift(&q, i, h2), &qd) - t(&shift(&q, i, -h2), &qd)) / (2.0 * h2);
            // Nested differences: truncation ~h2^2 |T'''| and round-off eps T / (h h2)
            // ~ 1e-16 * 1e3 / 1e-9 ~ 1e-4 on forces of ~1e3: 1e-6 relative to the largest.
            assert!(
                (dpdt - tq + qv[i]).abs() < 1e-6 * qscale,
                "row {i}: {} vs {}",
                tq - dpdt,
                qv[i]
            );
        }
    }
}

#[test]
fn invariant_based_inertia_equals_a_brute_force_sum_over_the_quadrature_points() {
    let file = modes(4);
    let b = body(&file);
    let nm = 4;
    let n = b.n_coords();
    let origin = Vector3::from(file.body_origin);
    let points = flexvd_fem::points::mass_points(&file.mesh, origin);
    let mut r = StdRng::seed_from_u64(12);
    let g = Vector3::new(0.3, -9.81, 0.7);
    for _ in 0..5 {
        let (q, qd) = random_state(&mut r, nm);
        let th = Vector4::new(q[3], q[4], q[5], q[6]);
        let thd = Vector4::new(qd[3], qd[4], qd[5], qd[6]);
        let a = rotation_matrix(&th);
        let mut m_bf = DMatrix::zeros(n, n);
        let mut qv_bf = DVector::zeros(n);
        let mut qg_bf = DVector::zeros(n);
        let mut t_bf = 0.0;
        let mut j = Matrix3xX::zeros(n);
        for pt in &points {
            // S(x) = N(x) B (eqn 48) at this quadrature point.
            let mut s = Matrix3xX::<f64>::zeros(nm);
            for (k, &d) in pt.dofs.iter().enumerate() {
                for md in 0..nm {
                    let bv = file.modal_matrix.get(d, md);
                    for i in 0..3 {
                        s[(i, md)] += pt.n[(i, k)] * bv;
                    }
                }
            }
            let p = DVector::from_column_slice(&q[7..]);
            let pd = DVector::from_column_slice(&qd[7..]);
            let u = pt.x + &s * &p;
            let spd: Vector3<f64> = &s * &pd;
            j.fill(0.0);
            j.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            j.fixed_view_mut::<3, 4>(0, 3)
                .copy_from(&rotated_vector_partial(&th, &u));
            let as_ = a * &s;
            j.view_mut((0, 7), (3, nm)).copy_from(&as_);
            let c = rotated_vector_partial(&thd, &u) * thd
                + rotated_vector_partial(&th, &spd) * thd * 2.0;
            let rdot = &j * DVector::from_column_slice(&qd);
            m_bf += j.transpose() * &j * pt.w;
            qv_bf -= j.transpose() * c * pt.w;
            qg_bf += j.transpose() * g * pt.w;
            t_bf += 0.5 * pt.w * rdot.norm_squared();
        }
        let mut m = DMatrix::zeros(n, n);
        b.mass_matrix(&q, &mut m);
        let mut qv = vec![0.0; n];
        b.quadratic_velocity_forces(&q, &qd, &mut qv);
        let mut qg = vec![0.0; n];
        b.add_gravity_forces(&q, &g, &mut qg);
        // Same sums in another order: round-off ~1e-13 relative to the largest entry.
        let tol = 1e-11;
        assert!(
            (&m - &m_bf).amax() < tol * m_bf.amax(),
            "{}",
            (&m - &m_bf).amax()
        );
        let dqv = (DVector::from_vec(qv) - &qv_bf).amax();
        assert!(dqv < tol * qv_bf.amax(), "Q_v: {dqv} of {}", qv_bf.amax());
        let dqg = (DVector::from_vec(qg) - &qg_bf).amax();
        assert!(dqg < tol * qg_bf.amax(), "Q_g: {dqg}");
        assert!((b.kinetic_energy(&q, &qd) - t_bf).abs() < tol * t_bf);
    }
}

#[test]
fn gravity_force_is_minus_the_potential_gradient_and_strain_energy_matches_k() {
    let file = modes(4);
    let b = body(&file);
    let n = b.n_coords();
    let g = Vector3::new(0.0, -9.81, 0.0);
    let mut r = StdRng::seed_from_u64(13);
    let (q, qd) = random_state(&mut r, 4);
    let mut qg = vec![0.0; n];
    b.add_gravity_forces(&q, &g, &mut qg);
    let h = 1e-6;
    for i in 0..n {
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[i] += h;
        qm[i] -= h;
        let fd = -(b.gravity_potential(&qp, &g) - b.gravity_potential(&qm, &g)) / (2.0 * h);
        // V is quadratic in q: round-off eps |V| / h ~ 1e-16 * 1e4 / 1e-6 = 1e-6.
        assert!((fd - qg[i]).abs() < 1e-5, "row {i}: {fd} vs {}", qg[i]);
    }
    let mut f = vec![0.0; n];
    b.add_internal_forces(&q, &vec![0.0; n], &mut f);
    for a in 0..4 {
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[7 + a] += h;
        qm[7 + a] -= h;
        let fd = -(b.strain_energy(&qp) - b.strain_energy(&qm)) / (2.0 * h);
        assert!((fd - f[7 + a]).abs() < 1e-6 * f[7 + a].abs().max(1.0));
    }
    // Damping: 5 % modal ratio is c_a = 2 zeta w_a.
    let mut fd = vec![0.0; n];
    b.add_internal_forces(&vec![0.0; n], &qd, &mut fd);
    for a in 0..4 {
        let w = 2.0 * std::f64::consts::PI * file.frequencies_hz[a];
        assert!((fd[7 + a] + 0.1 * w * qd[7 + a]).abs() < 1e-12 * w);
    }
}

#[test]
fn nodal_markers_carry_the_nodal_translation_and_rotation() {
    let file = modes(4);
    let b = body(&file);
    let n = b.n_coords();
    let mut r = StdRng::seed_from_u64(14);
    let node = file.mesh.node_set("pivot_front_right").unwrap().nodes[0];
    let axes = {
        let z = Vector3::new(0.2, 0.1, 1.0).normalize();
        let x = Vector3::x() - z * z.x;
        let x = x.normalize();
        Matrix3::from_columns(&[x, z.cross(&x), z])
    };
    // One marker exactly on the node, one offset from it (rigidly attached to the node).
    for offset in [Vector3::zeros(), Vector3::new(0.05, -0.03, 0.02)] {
        let m = Marker {
            name: "m".into(),
            body: Some(0),
            point: b.nodes[node] + offset,
            axes,
            node: Some(node),
        };
        let (q, qd) = random_state(&mut r, 4);
        let eval = |q: &[f64], qd: &[f64]| {
            let mut s = MarkerState::new(n);
            b.marker_kinematics(&m, q, qd, &mut s);
            s
        };
        let s0 = eval(&q, &qd);
        // Hand computation of the point: R + A (x + S_n p + phi_n x offset).
        let (un, phin) = b.node_deformation(node, &q[7..]);
        let th = Vector4::new(q[3], q[4], q[5], q[6]);
        let a = rotation_matrix(&th);
        let hand = Vector3::new(q[0], q[1], q[2]) + a * (m.point + un + phin.cross(&offset));
        assert!((hand - s0.position).norm() < 1e-14);
        for k in 0..3 {
            let v0 = axes.column(k).into_owned();
            assert!((a * (v0 + phin.cross(&v0)) - s0.axes[k]).norm() < 1e-14);
        }
        let h = 1e-6;
        let qdv = DVector::from_column_slice(&qd);
        // Jacobians: central differences along qdot (positions are quadratic in q:
        // exact up to round-off ~1e-10).
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + b * h).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - b * h).collect();
        let (sp, sm) = (eval(&qp, &qd), eval(&qm, &qd));
        let fd = (sp.position - sm.position) / (2.0 * h);
        assert!((&s0.jac_pos * &qdv - fd).norm() < 1e-8);
        assert!((s0.velocity - fd).norm() < 1e-8);
        // Convective term: d/dt (J qdot) at qddot = 0.
        let fdc = (&sp.jac_pos * &qdv - &sm.jac_pos * &qdv) / (2.0 * h);
        assert!(
            (s0.conv_pos - fdc).norm() < 1e-7,
            "{}",
            (s0.conv_pos - fdc).norm()
        );
        for k in 0..3 {
            let fd = (sp.axes[k] - sm.axes[k]) / (2.0 * h);
            assert!((&s0.jac_axes[k] * &qdv - fd).norm() < 1e-8, "axis {k}");
            assert!((s0.axes_dot[k] - fd).norm() < 1e-8);
            let fdc = (&sp.jac_axes[k] * &qdv - &sm.jac_axes[k] * &qdv) / (2.0 * h);
            assert!((s0.conv_axes[k] - fdc).norm() < 1e-7, "axis {k} conv");
        }
        // The modal columns are non-trivial (a test of a zero column would pass vacuously).
        assert!(s0.jac_axes[2].columns(7, 4).amax() > 1e-3);
        assert!(s0.jac_pos.columns(7, 4).amax() > 1e-3);
        // The rates alone at new rates (the projection's velocity stage): every field what
        // the full kinematics gives, to the bit.
        let (_, qd2) = random_state(&mut r, 4);
        let mut rates = s0.clone();
        b.marker_rates(&m, &q, &qd2, &mut rates);
        assert_eq!(rates, eval(&q, &qd2));
        assert_ne!(rates.velocity, s0.velocity, "the rates did change");
    }
}
