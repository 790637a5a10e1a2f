//! The paper run (4 s, damped, static equilibrium first, 200 Hz samples, no log) with 4,
//! 10 and 20 modes: wall time per run; steps and function evaluations are printed once
//! per configuration (real-time factor = 4 s / wall time), with the run's A-B and centre of
//! mass differences from the reference integrator at tight tolerance (accuracy unchanged is
//! part of issue 14's targets). The ride run (issue 10):
//! fixtures/dune-buggy-iso-c.toml, 20 s at 10 m/s over an ISO 8608 class C road, 4 modes
//! (`cargo bench -p flexvd-vehicle -- ride`). Each also on one thread (`_serial`: the steps
//! and the samples one after the other, `Solver::set_sample_thread(false)`) and with the
//! Schur complement of all joint equations instead of the tree elimination (`_schur`,
//! `vdyn --schur`, threaded).

use criterion::{Criterion, criterion_group, criterion_main};
use flexvd_mbd::settings::{DriftControl, Method};
use flexvd_mbd::{ConstraintSolver, Control, Solver};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{self, ChassisModel, VehicleDescription};

/// The run's A-B deflection and chassis centre of mass at every sample, with the given
/// linear solve.
fn trace(
    d: &VehicleDescription,
    modes: &flexvd_files::ModesFile,
    linear: ConstraintSolver,
) -> (Vec<f64>, Vec<[f64; 3]>) {
    let v = vehicle::build(d, modes, ChassisModel::Flexible { modes: None }).unwrap();
    let mut model = vehicle::build(d, modes, ChassisModel::Flexible { modes: None })
        .unwrap()
        .model;
    model.constraint_solver = linear;
    let mut s = Solver::new(model);
    let (mut ab, mut com) = (vec![], vec![]);
    let (_, err) = run(&v, &mut s, &RunOptions::from_vehicle(&v), |_, sig| {
        ab.push(sig.ab_deflection);
        com.push(sig.chassis_com);
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    (ab, com)
}

/// Issue 14: the speed is only worth having at unchanged accuracy. Prints, once, the largest
/// differences of the benchmarked run (default tolerance) from the reference integrator
/// (DOP853, not our code, at rtol 1e-9 without drift control: the paper test's reference)
/// in the A-B deflection and the chassis centre of mass over the 801 samples. The
/// reference solves its equations through the Schur complement (the reference path, not
/// the tree elimination the benchmarked run uses).
fn accuracy(d: &VehicleDescription, modes: &flexvd_files::ModesFile) {
    let (ab, com) = trace(d, modes, ConstraintSolver::Auto);
    let mut r = d.clone();
    r.integrator.method = Method::Dop853;
    r.integrator.rtol = 1e-9;
    r.integrator.atol = 1e-11;
    r.integrator.drift = DriftControl::None;
    let (ab_r, com_r) = trace(&r, modes, ConstraintSolver::Schur);
    assert_eq!(ab.len(), ab_r.len(), "both runs sample at the same times");
    let dab = ab
        .iter()
        .zip(&ab_r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dcom = com
        .iter()
        .zip(&com_r)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    let range = ab_r.iter().copied().fold(f64::MIN, f64::max)
        - ab_r.iter().copied().fold(f64::MAX, f64::min);
    eprintln!(
        "{} modes, accuracy against DOP853 at rtol 1e-9: max |d(A-B)| = {dab:.2e} m ({:.1e} of its {:.2} mm range), max |d(CoM)| = {dcom:.2e} m",
        d.chassis.modes,
        dab / range,
        range * 1e3
    );
}

/// One benchmarked run of `v` (described by `d`) on a model of its own, with or without
/// the step thread and with the given linear solve; no log.
fn run_once(
    d: &VehicleDescription,
    modes: &flexvd_files::ModesFile,
    v: &vehicle::Vehicle,
    threaded: bool,
    linear: ConstraintSolver,
) -> flexvd_vehicle::run::RunSummary {
    let mut model = vehicle::build(d, modes, ChassisModel::Flexible { modes: None })
        .unwrap()
        .model;
    model.constraint_solver = linear;
    let mut s = Solver::new(model);
    s.set_sample_thread(threaded);
    let (sum, err) = run(v, &mut s, &RunOptions::from_vehicle(v), |_, _| {
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    sum
}

fn paper(c: &mut Criterion) {
    let modes = flexvd_fem::prepare(
        &flexvd_fem::Chassis::dune_buggy(),
        &flexvd_fem::PrepSettings {
            modes: 20,
            ..Default::default()
        },
    )
    .unwrap()
    .file;
    let mut g = c.benchmark_group("paper_run_4s");
    g.sample_size(10);
    for nm in [4usize, 10, 20] {
        let mut d = vehicle::parse(vehicle::DUNE_BUGGY, "fixture").unwrap();
        d.chassis.modes = nm;
        let v = vehicle::build(&d, &modes, ChassisModel::Flexible { modes: None }).unwrap();
        let run_with = |threaded, linear| run_once(&d, &modes, &v, threaded, linear);
        let once = || run_with(true, ConstraintSolver::Auto);
        let s = once();
        accuracy(&d, &modes);
        eprintln!(
            "{nm} modes: {} steps, {} rejected, {} f-evals, wall {:.1} ms, {:.0}x real time",
            s.stats.steps,
            s.stats.rejected_steps,
            s.stats.function_evaluations,
            s.wall_time.as_secs_f64() * 1e3,
            s.real_time_factor()
        );
        g.bench_function(format!("{nm}_modes"), |b| b.iter(once));
        // The same on one thread (`Solver::set_sample_thread(false)`, vdyn --serial).
        g.bench_function(format!("{nm}_modes_serial"), |b| {
            b.iter(|| run_with(false, ConstraintSolver::Auto))
        });
        // The Schur complement of all joint equations instead of the tree elimination
        // (`vdyn --schur`, the reference path), threaded.
        g.bench_function(format!("{nm}_modes_schur"), |b| {
            b.iter(|| run_with(true, ConstraintSolver::Schur))
        });
    }
    g.finish();
}

fn ride(c: &mut Criterion) {
    let modes = flexvd_fem::prepare(
        &flexvd_fem::Chassis::dune_buggy(),
        &flexvd_fem::PrepSettings {
            modes: 4,
            ..Default::default()
        },
    )
    .unwrap()
    .file;
    let text = include_str!("../../../fixtures/dune-buggy-iso-c.toml");
    let d = vehicle::parse(text, "dune-buggy-iso-c.toml").unwrap();
    let v = vehicle::build(&d, &modes, ChassisModel::Flexible { modes: None }).unwrap();
    let run_with = |threaded, linear| run_once(&d, &modes, &v, threaded, linear);
    let once = || run_with(true, ConstraintSolver::Auto);
    let s = once();
    eprintln!(
        "ride, class C, 10 m/s, 20 s, 4 modes: {} steps, {} rejected, {} f-evals, {} events, wall {:.1} ms, {:.1}x real time",
        s.stats.steps,
        s.stats.rejected_steps,
        s.stats.function_evaluations,
        s.stats.events,
        s.wall_time.as_secs_f64() * 1e3,
        s.real_time_factor()
    );
    let mut g = c.benchmark_group("ride_iso_c_20s");
    g.sample_size(10);
    g.bench_function("4_modes", |b| b.iter(once));
    g.bench_function("4_modes_serial", |b| {
        b.iter(|| run_with(false, ConstraintSolver::Auto))
    });
    g.bench_function("4_modes_schur", |b| {
        b.iter(|| run_with(true, ConstraintSolver::Schur))
    });
    g.finish();
}

criterion_group!(benches, paper, ride);
criterion_main!(benches);
