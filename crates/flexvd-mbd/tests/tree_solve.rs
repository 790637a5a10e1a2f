//! The tree elimination (`flexvd_mbd::tree`) against the Schur-complement solve and a
//! dense LU solve of the whole augmented system (three independent eliminations of one
//! linear system): accelerations, multipliers and the projection, on a ground-rooted
//! double pendulum and 5-rod chain, and on a free-floating tree with every joint kind and
//! two levels. A closed loop (an RSSR four-bar) has no tree plan and runs on the Schur
//! path with its energy conserved.

mod common;
use common::{identity, marker};
use flexvd_mbd::body::rigid::RigidBody;
use flexvd_mbd::data::Data;
use flexvd_mbd::dynamics::{assemble_forces, dense_reference, forward};
use flexvd_mbd::force::gravity::Gravity;
use flexvd_mbd::joint::JointKind;
use flexvd_mbd::model::Side;
use flexvd_mbd::settings::Method;
use flexvd_mbd::{ConstraintSolver, Control, InitOptions, Model, ModelBuilder, Solver};
use nalgebra::{Matrix3, Vector3};

/// A free body (not joined to ground) with three children, by a revolute, a spherical and
/// a fixed joint, the revolute child carrying a grandchild on a spherical joint; beside it
/// a two-rod pendulum hanging from ground; gravity.
fn free_tree() -> Model {
    let rb = |m: f64, a: f64, b: f64, c: f64| RigidBody {
        mass: m,
        inertia: Matrix3::from_diagonal(&Vector3::new(a, b, c)),
    };
    let mut b = ModelBuilder::new("free tree");
    let z = Vector3::zeros();
    let hub = b.add_rigid_body("hub", rb(5.0, 0.4, 0.5, 0.6), z, identity(), z, z);
    let c1 = b.add_rigid_body(
        "c1",
        rb(1.0, 0.02, 0.03, 0.04),
        Vector3::new(1.0, 0.0, 0.0),
        identity(),
        z,
        z,
    );
    let c2 = b.add_rigid_body(
        "c2",
        rb(0.7, 0.01, 0.02, 0.015),
        Vector3::new(0.0, 1.0, 0.0),
        identity(),
        z,
        z,
    );
    let c3 = b.add_rigid_body(
        "c3",
        rb(0.5, 0.01, 0.01, 0.02),
        Vector3::new(0.0, 0.0, 1.0),
        identity(),
        z,
        z,
    );
    let g = b.add_rigid_body(
        "grandchild",
        rb(0.3, 0.004, 0.005, 0.006),
        Vector3::new(2.0, 0.0, 0.0),
        identity(),
        z,
        z,
    );
    let p = |x: f64, y: f64, zz: f64| Vector3::new(x, y, zz);
    let h1 = b.add_marker(marker("h1", Some(hub), p(0.5, 0.0, 0.0), p(0.0, 0.3, 1.0)));
    let k1 = b.add_marker(marker("k1", Some(c1), p(-0.5, 0.0, 0.0), p(0.0, 0.3, 1.0)));
    let h2 = b.add_marker(marker("h2", Some(hub), p(0.0, 0.5, 0.0), p(1.0, 0.0, 0.0)));
    let k2 = b.add_marker(marker("k2", Some(c2), p(0.0, -0.5, 0.0), p(1.0, 0.0, 0.0)));
    let h3 = b.add_marker(marker("h3", Some(hub), p(0.0, 0.0, 0.5), p(0.0, 0.0, 1.0)));
    let k3 = b.add_marker(marker("k3", Some(c3), p(0.0, 0.0, -0.5), p(0.0, 0.0, 1.0)));
    let t1 = b.add_marker(marker("t1", Some(c1), p(0.5, 0.0, 0.0), p(0.0, 1.0, 0.0)));
    let gk = b.add_marker(marker("gk", Some(g), p(-0.5, 0.0, 0.0), p(0.0, 1.0, 0.0)));
    // Children's joints listed before the hub's, the grandchild's first: the plan does
    // not depend on the order of the description.
    b.add_joint("grand", JointKind::Spherical, t1, gk);
    b.add_joint("rev", JointKind::Revolute, h1, k1);
    b.add_joint("sph", JointKind::Spherical, k2, h2);
    b.add_joint("fix", JointKind::Fixed, h3, k3);
    // A second component: a rod hanging from ground on a spherical joint (a body joined
    // to ground with a child of its own), the child on a revolute joint.
    let rod = rb(0.8, 0.05, 0.05, 0.002);
    let r1 = b.add_rigid_body("rod1", rod.clone(), p(3.0, 0.0, -0.5), identity(), z, z);
    let r2 = b.add_rigid_body("rod2", rod, p(3.0, 0.0, -1.5), identity(), z, z);
    let gp = b.add_marker(marker("gp", None, p(3.0, 0.0, 0.0), p(0.0, 1.0, 0.0)));
    let r1t = b.add_marker(marker("r1t", Some(r1), p(0.0, 0.0, 0.5), p(0.0, 1.0, 0.0)));
    let r1b = b.add_marker(marker("r1b", Some(r1), p(0.0, 0.0, -0.5), p(0.0, 1.0, 0.0)));
    let r2t = b.add_marker(marker("r2t", Some(r2), p(0.0, 0.0, 0.5), p(0.0, 1.0, 0.0)));
    b.add_joint("hang", JointKind::Spherical, r1t, gp);
    b.add_joint("knee", JointKind::Revolute, r2t, r1b);
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g: Vector3::new(0.0, 0.0, -9.81),
    }));
    b.build()
}

/// An RSSR four-bar: crank and rocker on revolute joints to ground (axes y), the coupler
/// on spherical joints to both: a closed loop without redundant equations (2 degrees of
/// freedom: the crank angle and the coupler's spin about its own axis).
fn four_bar() -> Model {
    let rod = |l: f64| {
        let ic = l * l / 12.0;
        RigidBody {
            mass: 1.0,
            inertia: Matrix3::from_diagonal(&Vector3::new(ic, ic, 1e-2 * ic)),
        }
    };
    let mut b = ModelBuilder::new("four-bar");
    let mut s = flexvd_mbd::settings::Settings::default();
    s.integrator.rtol = 1e-10;
    s.integrator.atol = 1e-12;
    s.output.sample_rate = 50.0;
    b.settings(s);
    let z = Vector3::zeros();
    // Crank A-B (1 m) and rocker D-C (1.5 m) leaning, so that gravity drives the loop.
    let (a, bb, c, d) = (
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.6, 0.0, 0.8),
        Vector3::new(1.6, 0.0, 1.2),
        Vector3::new(2.5, 0.0, 0.0),
    );
    let along =
        |v: Vector3<f64>| flexvd_mbd::rotation::from_axis_angle(&Vector3::y(), v.x.atan2(v.z));
    let bc: Vector3<f64> = c - bb;
    let crank = b.add_rigid_body("crank", rod(1.0), (a + bb) / 2.0, along(bb - a), z, z);
    let coupler = b.add_rigid_body("coupler", rod(bc.norm()), (bb + c) / 2.0, along(bc), z, z);
    let rocker = b.add_rigid_body("rocker", rod(1.5), (c + d) / 2.0, along(c - d), z, z);
    let y = Vector3::y();
    let ga = b.add_marker(marker("ga", None, a, y));
    let gd = b.add_marker(marker("gd", None, d, y));
    let ca = b.add_marker(marker("ca", Some(crank), Vector3::new(0.0, 0.0, -0.5), y));
    let cb = b.add_marker(marker("cb", Some(crank), Vector3::new(0.0, 0.0, 0.5), y));
    let h = bc.norm() / 2.0;
    let kb = b.add_marker(marker("kb", Some(coupler), Vector3::new(0.0, 0.0, -h), y));
    let kc = b.add_marker(marker("kc", Some(coupler), Vector3::new(0.0, 0.0, h), y));
    let rc = b.add_marker(marker("rc", Some(rocker), Vector3::new(0.0, 0.0, 0.75), y));
    let rd = b.add_marker(marker("rd", Some(rocker), Vector3::new(0.0, 0.0, -0.75), y));
    assert!(((c - d).norm() - 1.5).abs() < 1e-12 && ((bb - a).norm() - 1.0).abs() < 1e-12);
    b.add_joint("A", JointKind::Revolute, ga, ca);
    b.add_joint("B", JointKind::Spherical, cb, kb);
    b.add_joint("C", JointKind::Spherical, kc, rc);
    b.add_joint("D", JointKind::Revolute, gd, rd);
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g: Vector3::new(0.0, 0.0, -9.81),
    }));
    b.build()
}

/// States to compare at: after some steps of a run, with the velocities and positions
/// perturbed (the solves need no consistent state).
fn states(mut model: Model, steps: usize, spin: f64) -> (Model, Vec<Data>) {
    model.constraint_solver = ConstraintSolver::Auto;
    let mut s = Solver::new(model);
    s.initialize(&InitOptions::default()).unwrap();
    let mut out = vec![];
    for k in 0..steps {
        s.step().unwrap();
        if k % 5 == 0 {
            let mut d = s.data().clone();
            for i in 0..d.q.len() {
                d.qdot[i] += spin * ((i * 7 + k) as f64 * 0.91).sin();
                d.q[i] += 1e-3 * ((i * 3 + k) as f64 * 1.3).cos();
            }
            out.push(d);
        }
    }
    (s.into_model(), out)
}

/// Largest difference relative to the largest entry.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Tree, Schur and dense LU agree on accelerations and multipliers (relative to the
/// largest entry); returns the largest relative differences (tree vs Schur, tree vs LU).
fn agree(model: Model, steps: usize, spin: f64) -> (f64, f64) {
    assert!(model.tree.is_some(), "{} is a tree", model.name);
    let (mut model, datas) = states(model, steps, spin);
    let (mut d_schur, mut d_lu) = (0.0_f64, 0.0_f64);
    for d in datas {
        // Without and with Baumgarte terms (the right sides of every elimination).
        for baumgarte in [None, Some((5.0, 10.0))] {
            model.constraint_solver = ConstraintSolver::Auto;
            let mut t = d.clone();
            forward(&model, &mut t, baumgarte).unwrap();
            model.constraint_solver = ConstraintSolver::Schur;
            let mut s = d.clone();
            forward(&model, &mut s, baumgarte).unwrap();
            let (a, l, cond) = dense_reference(&model, &s, baumgarte).expect("a regular system");
            // The eliminations solve through Schur complements `J P J^T`, whose
            // condition can be the square of the augmented matrix's (a normal-equations
            // form); the tree's are each joint's own (5 x 5 for a revolute joint) and stay
            // within 10 eps cond^2 of the dense LU (measured: 1.2e-11 on the chain, cond
            // 5.6e2; a wrong or missing term changes the answer at order 1e-1). The Schur
            // path's one complement of all joints is the less accurate (7e-11 on the
            // chain, 2.7e-12 on the double pendulum with Baumgarte terms): it is compared
            // for the record, not bounded here (its own tests bound it).
            let tol = 10.0 * f64::EPSILON * cond * cond;
            let ds = rel(t.qddot.as_slice(), s.qddot.as_slice())
                .max(rel(t.lambda.as_slice(), s.lambda.as_slice()));
            let dl =
                rel(t.qddot.as_slice(), a.as_slice()).max(rel(t.lambda.as_slice(), l.as_slice()));
            assert!(
                dl < tol,
                "{} {baumgarte:?}: tree vs LU {dl:e}, cond {cond:e}",
                model.name
            );
            d_schur = d_schur.max(ds);
            d_lu = d_lu.max(dl);
        }
    }
    (d_schur, d_lu)
}

#[test]
fn the_tree_solve_agrees_on_a_ground_rooted_chain() {
    for (model, spin) in [
        (
            common::double_pendulum(1.2, -0.4, Method::Adams, 1e-9, 1e-11),
            0.5,
        ),
        (common::chain(5, 0.7), 2.0),
    ] {
        let name = model.name.clone();
        let (ds, dl) = agree(model, 40, spin);
        eprintln!("{name}: tree vs Schur {ds:.1e}, tree vs LU {dl:.1e}");
    }
}

#[test]
fn the_tree_solve_agrees_on_a_free_tree_with_every_joint_kind() {
    let model = free_tree();
    let plan = model.tree.clone().unwrap();
    // Rooted at the hub (most joints), every body after its children.
    let hub = model.body_index("hub").unwrap();
    assert_eq!(plan.up[hub], None);
    // Every body after its children (its parent later in the order).
    let at = |b: usize| plan.order.iter().position(|&x| x == b).unwrap();
    for b in 0..model.bodies.len() {
        if let Some(p) = plan.parent[b] {
            assert!(at(b) < at(p), "{} before its parent", model.bodies[b].name);
        }
    }
    // The pendulum: rod1 joined to ground (no parent body), rod2 its child; rod2 is on
    // side I of "knee", rod1 on side I of "hang".
    let (r1, r2) = (
        model.body_index("rod1").unwrap(),
        model.body_index("rod2").unwrap(),
    );
    assert_eq!(plan.parent[r1], None);
    assert_eq!(plan.up[r1].map(|u| u.1), Some(Side::I));
    assert_eq!(plan.parent[r2], Some(r1));
    let pos = |name: &str| {
        let b = model.body_index(name).unwrap();
        plan.order.iter().position(|&x| x == b).unwrap()
    };
    assert!(pos("grandchild") < pos("c1"));
    assert_eq!(
        plan.parent[model.body_index("grandchild").unwrap()],
        Some(model.body_index("c1").unwrap())
    );
    // c2 is on side I of its joint ("sph" joins k2 on c2 to h2 on the hub).
    assert_eq!(
        plan.up[model.body_index("c2").unwrap()].map(|u| u.1),
        Some(Side::I)
    );
    let (ds, dl) = agree(model, 40, 3.0);
    eprintln!("free tree: tree vs Schur {ds:.1e}, tree vs LU {dl:.1e}");
}

/// The projection's correction: moved off the constraints by 1e-6, the state comes back
/// to the same point with either factor (the correction of ~1e-6 m differs by round-off;
/// the Newton iterations stop at residuals of 1e-12, so 1e-12 m bounds the difference).
/// In the first 20 steps the free tree stays within metres of the origin (later it has
/// fallen far enough that a position's last bit, 7e-12 m at 5e4 m, exceeds 1e-12).
#[test]
fn the_tree_projection_moves_to_the_schur_projection_point() {
    let (mut model, datas) = states(free_tree(), 20, 1.0);
    let mut moved = 0;
    for d in datas {
        let mut pair = vec![];
        for solver in [ConstraintSolver::Auto, ConstraintSolver::Schur] {
            model.constraint_solver = solver;
            let mut x = d.clone();
            // A consistent point first, then off it by 1e-6.
            forward(&model, &mut x, None).unwrap();
            let r0 = flexvd_mbd::projection::project(&model, &mut x, 1e-12, 20);
            assert!(r0 <= 1e-12, "{r0:e}");
            forward(&model, &mut x, None).unwrap();
            for i in 0..x.q.len() {
                x.q[i] += 1e-6 * ((i * 5) as f64 * 0.77).sin();
                x.qdot[i] += 1e-6 * ((i * 11) as f64 * 0.31).cos();
            }
            let before = x.q.clone();
            let r = flexvd_mbd::projection::project_detailed(&model, &mut x, 1e-12, 20);
            assert!(r.position <= 1e-12 && r.corrected, "{r:?}");
            moved += ((&x.q - before).amax() > 1e-8) as usize;
            pair.push(x);
        }
        assert!(pair[0].q.amax() < 100.0, "{}", pair[0].q.amax());
        let dq = (&pair[0].q - &pair[1].q).amax();
        let dv = (&pair[0].qdot - &pair[1].qdot).amax();
        assert!(dq < 1e-12 && dv < 1e-12, "dq {dq:e} dv {dv:e}");
    }
    assert!(moved > 0, "the projection corrected something");
}

/// A closed loop has no tree plan: it runs on the Schur path, and conserves energy with
/// its constraints at round-off (the checks of the double pendulum's test).
#[test]
fn a_closed_loop_runs_on_the_schur_path() {
    let model = four_bar();
    assert!(model.tree.is_none() && model.tree_plan().is_none());
    let mut s = Solver::new(model);
    s.initialize(&InitOptions::default()).unwrap();
    let e0 = s.energy().total();
    let (mut de, mut res) = (0.0_f64, 0.0_f64);
    let q0 = s.data().q.clone();
    let mut moved = 0.0_f64;
    s.run(2.0, |smp| {
        // The crank's centre moves on a circle of radius 0.5 m about A.
        let dx = (smp.data.q[0] - q0[0]).hypot(smp.data.q[2] - q0[2]);
        moved = moved.max(2.0 * (dx / 1.0).min(1.0).asin());
        de = de.max((smp.energy().total() - e0).abs());
        res = res.max(smp.residuals().position);
        Control::Continue
    })
    .unwrap();
    eprintln!("four-bar: max |dE| {de:e} J, max |Phi| {res:e} m, crank moved {moved:.3} rad");
    // It moves (released off its dead centre).
    assert!(moved > 0.1, "{moved}");
    // |E| ~ 20 J, rtol 1e-10 over 2 s: the local errors add to ~1e-8 J (as for the
    // double pendulum); projection keeps the residual at round-off.
    assert!(de < 1e-7, "energy drift {de}");
    assert!(res < 1e-10, "residual {res}");
}

/// Two joints between a body and ground close a loop through ground, and two joints
/// between the same two bodies a loop of their own: neither has a tree plan.
#[test]
fn loops_through_ground_or_between_two_bodies_have_no_plan() {
    use flexvd_mbd::tree::TreePlan;
    let chain = common::chain(2, 0.3);
    assert!(chain.tree.is_some());
    let mut joints = chain.joints.clone();
    let ranges: Vec<_> = chain.bodies.iter().map(|b| b.range()).collect();
    // A second joint from rod1 to ground.
    let mut j = joints[0].clone();
    j.body_j = Some(1);
    joints.push(j);
    assert!(TreePlan::new(ranges.clone(), &joints).is_none());
    // A second joint between rod0 and rod1.
    let mut joints = chain.joints.clone();
    joints.push(chain.joints[1].clone());
    assert!(TreePlan::new(ranges, &joints).is_none());
}

fn rb(m: f64, a: f64, b: f64, c: f64) -> RigidBody {
    RigidBody {
        mass: m,
        inertia: Matrix3::from_diagonal(&Vector3::new(a, b, c)),
    }
}

/// Four components (written by the review of the tree elimination): a body joined to
/// ground (ground on side I) carrying a spherical child (side I) with a revolute
/// grandchild (side J) and a spherical great-grandchild (side I), and a fixed child (side
/// J); a second body joined to ground; a free root with two children; an isolated body.
/// Initial spins, so that the quadratic velocity terms weigh in.
fn mixed() -> Model {
    let mut b = ModelBuilder::new("mixed");
    let z = Vector3::zeros();
    let p = Vector3::new;
    let body = |b: &mut ModelBuilder, name: &str, r: RigidBody, at, v, w| {
        b.add_rigid_body(name, r, at, identity(), v, w)
    };
    let a = body(
        &mut b,
        "A",
        rb(1.0, 0.1, 0.12, 0.02),
        p(0.0, 0.0, -0.5),
        z,
        p(0.0, 0.7, 0.0),
    );
    let bb = body(
        &mut b,
        "B",
        rb(0.8, 0.05, 0.06, 0.01),
        p(0.0, 0.0, -1.5),
        z,
        p(0.3, 0.7, 0.2),
    );
    let c = body(
        &mut b,
        "C",
        rb(0.5, 0.01, 0.02, 0.03),
        p(0.6, 0.0, -0.5),
        z,
        z,
    );
    let d = body(
        &mut b,
        "D",
        rb(0.6, 0.04, 0.05, 0.01),
        p(0.0, 0.0, -2.5),
        z,
        p(1.0, 0.0, 0.0),
    );
    let e = body(
        &mut b,
        "E",
        rb(0.4, 0.02, 0.03, 0.01),
        p(0.0, 0.0, -3.5),
        z,
        p(0.0, 0.0, 2.0),
    );
    let f = body(
        &mut b,
        "F",
        rb(0.7, 0.03, 0.03, 0.01),
        p(2.0, 0.0, -0.5),
        z,
        p(0.5, 0.0, 0.0),
    );
    let v = p(0.1, 0.0, 0.0);
    let w = p(0.0, 0.0, 0.3);
    let h = body(&mut b, "H", rb(3.0, 0.3, 0.4, 0.5), p(5.0, 0.0, 0.0), v, w);
    let k = body(
        &mut b,
        "K",
        rb(0.5, 0.01, 0.02, 0.03),
        p(6.0, 0.0, 0.0),
        v,
        w,
    );
    let l = body(
        &mut b,
        "L",
        rb(0.5, 0.01, 0.02, 0.03),
        p(5.0, 1.0, 0.0),
        v,
        w,
    );
    body(
        &mut b,
        "Z",
        rb(1.0, 0.1, 0.2, 0.3),
        p(10.0, 0.0, 0.0),
        z,
        p(0.1, 0.2, 0.3),
    );
    let (x, y, zz) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut mk = |name: &str, on: Option<usize>, at: Vector3<f64>, axis: Vector3<f64>| {
        b.add_marker(marker(name, on, at, axis))
    };
    let ga = mk("ga", None, p(0.0, 0.0, 0.0), y);
    let at = mk("at", Some(a), p(0.0, 0.0, 0.5), y);
    let ab = mk("ab", Some(a), p(0.0, 0.0, -0.5), y);
    let as_ = mk("as", Some(a), p(0.3, 0.0, 0.0), p(0.2, 0.3, 1.0));
    let cm = mk("cm", Some(c), p(-0.3, 0.0, 0.0), p(0.2, 0.3, 1.0));
    let bt = mk("bt", Some(bb), p(0.0, 0.0, 0.5), y);
    let bbm = mk("bb", Some(bb), p(0.0, 0.0, -0.5), x);
    let dt = mk("dt", Some(d), p(0.0, 0.0, 0.5), x);
    let db = mk("db", Some(d), p(0.0, 0.0, -0.5), y);
    let et = mk("et", Some(e), p(0.0, 0.0, 0.5), y);
    let gf = mk("gf", None, p(2.0, 0.0, 0.0), y);
    let ft = mk("ft", Some(f), p(0.0, 0.0, 0.5), y);
    let h1 = mk("h1", Some(h), p(0.5, 0.0, 0.0), zz);
    let k1 = mk("k1", Some(k), p(-0.5, 0.0, 0.0), zz);
    let h2 = mk("h2", Some(h), p(0.0, 0.5, 0.0), zz);
    let l1 = mk("l1", Some(l), p(0.0, -0.5, 0.0), zz);
    // Listed deepest first.
    b.add_joint("DE", JointKind::Spherical, et, db);
    b.add_joint("BD", JointKind::Revolute, bbm, dt);
    b.add_joint("AC", JointKind::Fixed, as_, cm);
    b.add_joint("AB", JointKind::Spherical, bt, ab);
    b.add_joint("gA", JointKind::Revolute, ga, at);
    b.add_joint("gF", JointKind::Spherical, ft, gf);
    b.add_joint("HK", JointKind::Revolute, h1, k1);
    b.add_joint("LH", JointKind::Spherical, l1, h2);
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g: Vector3::new(0.0, 0.0, -9.81),
    }));
    b.build()
}

#[test]
fn the_tree_solve_agrees_on_four_components_of_every_shape() {
    let model = mixed();
    let plan = model.tree.clone().unwrap();
    let bi = |n: &str| model.body_index(n).unwrap();
    assert_eq!(plan.parent[bi("A")], None);
    assert_eq!(plan.up[bi("A")].map(|u| u.1), Some(Side::J));
    assert_eq!(plan.parent[bi("E")], Some(bi("D")));
    assert_eq!(plan.up[bi("E")].map(|u| u.1), Some(Side::I));
    assert_eq!(plan.up[bi("H")], None);
    assert_eq!(plan.up[bi("Z")], None);
    assert!(plan.has_children[bi("A")] && !plan.has_children[bi("E")]);
    // Every joint is some body's joint to its parent.
    let mut seen = vec![false; model.joints.len()];
    for u in plan.up.iter().flatten() {
        seen[u.0] = true;
    }
    assert!(seen.iter().all(|&s| s));
    let (ds, dl) = agree(model, 40, 1.5);
    eprintln!("mixed: tree vs Schur {ds:.1e}, tree vs LU {dl:.1e}");
}

/// Projected after `forward` from a point 1e-6 off the constraints; with `clobber`,
/// `assemble_forces` (a public stage that rewrites the mass blocks) runs in between.
fn projected(model: &mut Model, d: &Data, solver: ConstraintSolver, clobber: bool) -> Data {
    model.constraint_solver = solver;
    let mut x = d.clone();
    forward(model, &mut x, None).unwrap();
    flexvd_mbd::projection::project(model, &mut x, 1e-13, 20);
    forward(model, &mut x, None).unwrap();
    if clobber {
        assemble_forces(model, &mut x).unwrap();
    }
    for i in 0..x.q.len() {
        x.q[i] += 1e-6 * ((i * 5) as f64 * 0.77).sin();
        x.qdot[i] += 1e-6 * ((i * 11) as f64 * 0.31).cos();
    }
    flexvd_mbd::projection::project_detailed(model, &mut x, 1e-13, 1);
    x
}

/// One correction from the same point lands at the same state by either factor (to
/// round-off of the 1e-6 correction: 1e-12), also when `assemble_forces` ran after the
/// factorization (the tree keeps its own factors; before, it read the mass blocks
/// `assemble_forces` had overwritten and moved the state by 1e40).
#[test]
fn the_tree_projection_survives_a_later_assemble_forces() {
    let (mut model, datas) = states(mixed(), 20, 1.5);
    for d in &datas {
        let reference = projected(&mut model, d, ConstraintSolver::Schur, false);
        for clobber in [false, true] {
            let t = projected(&mut model, d, ConstraintSolver::Auto, clobber);
            let dq = (&t.q - &reference.q).amax();
            let dv = (&t.qdot - &reference.qdot).amax();
            assert!(dq < 1e-12 && dv < 1e-12, "clobber {clobber}: {dq:e} {dv:e}");
        }
    }
}

/// A massless link between a hinge to ground and a bob: welded to the bob (a fixed
/// joint), its articulated mass is the bob's and the tree elimination solves it (equal
/// to the dense LU of the augmented system, which is regular: the mass is positive on
/// the motions the joints allow); the Schur path needs every body's own mass positive
/// definite and names the link. On a spherical joint the link's rotation about its
/// own axis has no inertia at all: both paths fail and name it (the tree's failure
/// falls back to the Schur path's report).
#[test]
fn a_massless_link_is_solved_by_the_tree_where_its_articulated_mass_allows() {
    let link = |fixed: bool| {
        let mut b = ModelBuilder::new("massless link");
        let z = Vector3::zeros();
        let p = Vector3::new;
        let link = b.add_rigid_body(
            "link",
            rb(0.0, 0.0, 0.0, 0.0),
            p(0.0, 0.0, -0.5),
            identity(),
            z,
            z,
        );
        let bob = b.add_rigid_body(
            "bob",
            rb(1.0, 0.01, 0.01, 0.01),
            p(0.0, 0.0, -1.0),
            identity(),
            z,
            z,
        );
        let y = Vector3::y();
        let g = b.add_marker(marker("g", None, p(0.0, 0.0, 0.0), y));
        let lt = b.add_marker(marker("lt", Some(link), p(0.0, 0.0, 0.5), y));
        let lb = b.add_marker(marker("lb", Some(link), p(0.0, 0.0, -0.5), y));
        let bt = b.add_marker(marker("bt", Some(bob), p(0.0, 0.0, 0.0), y));
        b.add_joint("hinge", JointKind::Revolute, g, lt);
        let kind = if fixed {
            JointKind::Fixed
        } else {
            JointKind::Spherical
        };
        b.add_joint("weld", kind, lb, bt);
        b.add_force(Box::new(Gravity {
            name: "gravity".into(),
            g: Vector3::new(0.0, 0.0, -9.81),
        }));
        b.build()
    };
    let singular_link = |r: Result<(), flexvd_mbd::Failure>| matches!(r, Err(flexvd_mbd::Failure::SingularMass { ref body }) if body == "link");
    let mut m = link(true);
    let mut d = Data::new(&m);
    // Off rest, so that the answer is not trivially zero.
    d.qdot[5] = 0.3;
    d.qdot[12] = 0.3;
    forward(&m, &mut d, None).unwrap();
    let (a, l, cond) = dense_reference(&m, &d, None).expect("a regular system");
    let dl = rel(d.qddot.as_slice(), a.as_slice()).max(rel(d.lambda.as_slice(), l.as_slice()));
    assert!(
        dl < 10.0 * f64::EPSILON * cond * cond,
        "{dl:e} cond {cond:e}"
    );
    m.constraint_solver = ConstraintSolver::Schur;
    let mut d = Data::new(&m);
    assert!(singular_link(forward(&m, &mut d, None)));
    let mut m = link(false);
    for solver in [ConstraintSolver::Auto, ConstraintSolver::Schur] {
        m.constraint_solver = solver;
        let mut d = Data::new(&m);
        assert!(singular_link(forward(&m, &mut d, None)), "{solver:?}");
    }
}
