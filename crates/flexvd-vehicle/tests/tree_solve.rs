//! The tree elimination (issue 14, `flexvd_mbd::tree`) on the paper's vehicle: the
//! flexible chassis with its four trailing arms on revolute joints is a tree rooted at the
//! chassis. At states along the 4 s paper run, `forward` by the tree elimination, by the
//! Schur complement (the reference path) and by a dense LU of the whole augmented system
//! agree; and the paper run integrated with either solve gives the same A-B deflection and
//! centre of mass to well within the integrator's own error.

mod common;
use flexvd_mbd::dynamics::{dense_reference, forward};
use flexvd_mbd::{ConstraintSolver, Control, Solver};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{ChassisModel, Vehicle};

fn vehicle() -> Vehicle {
    common::build(
        &common::paper(true),
        &common::modes(4),
        ChassisModel::Flexible { modes: None },
    )
}

/// The run's samples' states (every 10th) and its A-B deflection and centre of mass.
#[allow(clippy::type_complexity)]
fn paper_run(
    solver: ConstraintSolver,
) -> (Vec<flexvd_mbd::data::Data>, Vec<f64>, Vec<[f64; 3]>, usize) {
    let v = vehicle();
    let mut model = vehicle().take_model();
    model.constraint_solver = solver;
    let mut s = Solver::new(model);
    let (mut states, mut ab, mut com) = (vec![], vec![], vec![]);
    let (summary, err) = run(&v, &mut s, &RunOptions::from_vehicle(&v), |smp, sig| {
        if ab.len() % 10 == 0 {
            states.push(smp.data.clone());
        }
        ab.push(sig.ab_deflection);
        com.push(sig.chassis_com);
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    (states, ab, com, summary.stats.steps)
}

/// The largest acceleration the generalized forces alone would give a coordinate,
/// `max |f_i| / M_ii` (the diagonal of each body's mass matrix).
fn accel_scale(model: &flexvd_mbd::Model, d: &flexvd_mbd::data::Data) -> f64 {
    let mut scale = 0.0_f64;
    for body in &model.bodies {
        let r = body.range();
        let mut m = nalgebra::DMatrix::zeros(r.len(), r.len());
        body.dynamics
            .mass_matrix(&d.q.as_slice()[r.clone()], &mut m);
        for (k, i) in r.enumerate() {
            if m[(k, k)] > 0.0 {
                scale = scale.max(d.generalized_forces[i].abs() / m[(k, k)]);
            }
        }
    }
    scale
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn the_vehicle_is_a_tree_rooted_at_the_chassis() {
    let v = vehicle();
    let plan = v
        .model
        .tree_plan()
        .expect("the vehicle's joints form a tree");
    let chassis = v.chassis;
    assert_eq!(plan.order.last(), Some(&chassis));
    assert_eq!(plan.up[chassis], None);
    let arms = (0..v.model.bodies.len()).filter(|&b| b != chassis);
    for b in arms {
        assert_eq!(plan.parent[b], Some(chassis), "{}", v.model.bodies[b].name);
    }
}

#[test]
fn tree_schur_and_dense_solves_agree_along_the_paper_run() {
    let (states, ..) = paper_run(ConstraintSolver::Auto);
    let mut model = vehicle().take_model();
    let (mut worst_schur, mut worst_tree, mut worst_cond) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (k, d) in states.iter().enumerate() {
        // Every other state with its rates stirred (0.3 in every coordinate's units per
        // second: arms swinging, the chassis spinning and vibrating), so that the
        // quadratic velocity terms and the dampers weigh in.
        let mut d = d.clone();
        if k % 2 == 1 {
            for i in 0..d.qdot.len() {
                d.qdot[i] += 0.3 * ((i * 7 + k) as f64 * 0.91).sin();
            }
        }
        model.constraint_solver = ConstraintSolver::Auto;
        let mut t = d.clone();
        forward(&model, &mut t, None).unwrap();
        model.constraint_solver = ConstraintSolver::Schur;
        let mut s = d.clone();
        forward(&model, &mut s, None).unwrap();
        let (a, l, cond) = dense_reference(&model, &s, None).expect("a regular system");
        // The accelerations are compared on the scale the forces give them, |f_i| / M_ii
        // at most (near rest they are the tiny remainder of forces that cancel: relative
        // to themselves every elimination's round-off looks large); the multipliers on
        // their own scale.
        let scale = accel_scale(&model, &s);
        let da = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
                / scale
        };
        for (name, x, y) in [
            ("tree vs LU", &t, (a.as_slice(), l.as_slice())),
            ("Schur vs LU", &s, (a.as_slice(), l.as_slice())),
        ] {
            let (ea, el) = (da(x.qddot.as_slice(), y.0), rel(y.1, x.lambda.as_slice()));
            // Measured up to ~1e-13 of the scale; 1e-10 leaves three orders for round-off
            // (the system's condition number, 6e8, bounds it only loosely) and is nine
            // below what a wrong or missing term (an arm's inertia left out of the
            // chassis' articulated mass) changes.
            assert!(
                ea < 1e-10 && el < 1e-10,
                "{name}: {ea:e} {el:e}, cond {cond:e}"
            );
            if name == "tree vs LU" {
                worst_tree = worst_tree.max(ea.max(el));
            } else {
                worst_schur = worst_schur.max(ea.max(el));
            }
        }
        worst_cond = worst_cond.max(cond);
    }
    eprintln!(
        "{} states: against the dense LU, tree {worst_tree:.1e}, Schur {worst_schur:.1e} of the force scale; cond up to {worst_cond:.1e}",
        states.len()
    );
}

/// The two solves differ by round-off, which changes the integrator's error estimates in
/// their last bits and with them, now and then, a step size: the two runs differ by the
/// integrator's local errors. Their difference must stay well below the integrator's own
/// error (9.3e-10 m in A-B against DOP853 at rtol 1e-9, `docs/vdyn-performance.md`):
/// 3e-10 m (measured 1.0e-10 m in A-B and in the centre of mass).
#[test]
fn the_paper_run_is_the_same_with_either_solve() {
    let (_, ab_t, com_t, steps_t) = paper_run(ConstraintSolver::Auto);
    let (_, ab_s, com_s, steps_s) = paper_run(ConstraintSolver::Schur);
    assert_eq!(ab_t.len(), 801);
    assert_eq!(ab_t.len(), ab_s.len());
    let dab = ab_t
        .iter()
        .zip(&ab_s)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let dcom = com_t
        .iter()
        .zip(&com_s)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0_f64, f64::max);
    eprintln!(
        "tree vs Schur: max |d(A-B)| {dab:.2e} m, max |d(CoM)| {dcom:.2e} m, steps {steps_t} vs {steps_s}"
    );
    assert!(dab < 3e-10 && dcom < 3e-10, "{dab:e} {dcom:e}");
}
