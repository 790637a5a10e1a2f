//! The step thread (issue 14): `Solver::run` takes the Adams steps on a thread of their own
//! (which also interpolates each sample's state and hands it over with the step's
//! factorization) while the calling thread projects and evaluates the samples and calls
//! the callback. On the 4 s paper run (flexible chassis,
//! bump stops and their events, projection) the threaded run must be the serial one bit
//! for bit: every sample's time, state, accelerations, multipliers and force values, the
//! step it lies in, the statistics, and the state `data()` shows afterwards (tolerance 0:
//! the same operations in the same order on the same data, only on two threads; a sample
//! taken from a step the other thread had moved past, or a state shared between the
//! threads, would show as a difference of the size of a step's change). Also: a run the
//! callback stops stands where the serial one does (the step thread, which ran ahead, is
//! rewound: the same statistics, and the same samples on resuming, also at an end time
//! off the sample grid), and a step failure comes after every sample before it.

mod common;
use flexvd_mbd::{ConstraintSolver, Control, Sample, Solver};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{ChassisModel, Vehicle};

/// One sample, as bits: t, step (t, h, order), q, qdot, qddot, lambda, force values.
type Record = Vec<u64>;

fn record(s: &Sample) -> Record {
    let d = s.data;
    let mut r = vec![
        s.t.to_bits(),
        s.step.t.to_bits(),
        s.step.h.to_bits(),
        s.step.order as u64,
    ];
    for v in [
        d.q.as_slice(),
        d.qdot.as_slice(),
        d.qddot.as_slice(),
        d.lambda.as_slice(),
        &d.force_values,
    ] {
        r.extend(v.iter().map(|x| x.to_bits()));
    }
    r
}

fn vehicle() -> Vehicle {
    let modes = common::modes(4);
    common::build(
        &common::paper(true),
        &modes,
        ChassisModel::Flexible { modes: None },
    )
}

/// A solver on a model of its own (the vehicle's own model stays as built).
fn solver(v: &Vehicle, threaded: bool) -> Solver {
    solver_with(v, threaded, ConstraintSolver::Auto)
}

/// [`solver`] with the given linear solve (the default, the tree elimination, or the
/// Schur complement, whose factorization the step thread hands over instead).
fn solver_with(v: &Vehicle, threaded: bool, linear: ConstraintSolver) -> Solver {
    let mut model = vehicle().take_model();
    model.constraint_solver = linear;
    let mut s = Solver::new(model);
    s.model.settings = v.model.settings.clone();
    s.set_sample_thread(threaded);
    s
}

/// The whole run's records, its statistics (as text: every field) and the final data.
fn full_run(v: &Vehicle, threaded: bool) -> (Vec<Record>, String, Record) {
    full_run_with(v, threaded, ConstraintSolver::Auto)
}

fn full_run_with(
    v: &Vehicle,
    threaded: bool,
    linear: ConstraintSolver,
) -> (Vec<Record>, String, Record) {
    let mut s = solver_with(v, threaded, linear);
    let mut recs = vec![];
    let (summary, err) = run(v, &mut s, &RunOptions::from_vehicle(v), |smp, _| {
        recs.push(record(smp));
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    let mut stats = summary.stats.clone();
    stats.wall_time = Default::default();
    let last = record(&Sample {
        t: s.t(),
        model: &s.model,
        data: s.data(),
        step: Default::default(),
    });
    (recs, format!("{stats:?}"), last)
}

#[test]
fn threaded_run_equals_the_serial_run_bit_for_bit() {
    for linear in [ConstraintSolver::Auto, ConstraintSolver::Schur] {
        threaded_equals_serial(linear);
    }
}

fn threaded_equals_serial(linear: ConstraintSolver) {
    let v = vehicle();
    let (a, stats_a, last_a) = full_run_with(&v, true, linear);
    let (b, stats_b, last_b) = full_run_with(&v, false, linear);
    assert_eq!(a.len(), 801, "the paper run's samples");
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(x == y, "sample {k} differs");
    }
    assert_eq!(stats_a, stats_b);
    assert_eq!(last_a, last_b, "data() after the run");
    assert_eq!(&last_a[4..], &a[800][4..], "data() shows the last sample");
}

/// Stops at sample `stop_at`, then runs on to `t_mid` (off the sample grid) and to the end.
/// Returns every sample and the statistics right after the stop (without wall time).
fn stopped_and_resumed(
    v: &Vehicle,
    threaded: bool,
    stop_at: usize,
    t_mid: f64,
) -> (Vec<Record>, String) {
    let mut s = solver(v, threaded);
    let opts = RunOptions::from_vehicle(v);
    let mut recs = vec![];
    let (summary, err) = run(v, &mut s, &opts, |smp, _| {
        recs.push(record(smp));
        if recs.len() == stop_at {
            Control::Stop
        } else {
            Control::Continue
        }
    });
    assert!(err.is_none(), "{err:?}");
    assert!(summary.interrupted);
    assert_eq!(recs.len(), stop_at);
    assert_eq!(
        s.t().to_bits(),
        recs[stop_at - 1][0],
        "the solver is at the stop"
    );
    let mut stats = s.stats();
    stats.wall_time = Default::default();
    for t_end in [t_mid, opts.t_end] {
        let r = s
            .run(t_end, |smp| {
                recs.push(record(smp));
                Control::Continue
            })
            .unwrap();
        assert!(!r.stopped);
    }
    (recs, format!("{stats:?}"))
}

#[test]
fn a_stopped_run_resumes_where_it_stopped() {
    let v = vehicle();
    let (whole, _, _) = full_run(&v, false);
    // 300: mid-run on flat ground; 610: on the bump, between events. Then on to an end
    // time between two samples, 0.0033 s past one, and to the end.
    for stop_at in [300, 610] {
        let t_mid = f64::from_bits(whole[stop_at + 20][0]) + 0.0033;
        let (serial, stats_serial) = stopped_and_resumed(&v, false, stop_at, t_mid);
        let (threaded, stats_threaded) = stopped_and_resumed(&v, true, stop_at, t_mid);
        assert_eq!(stats_threaded, stats_serial, "statistics at the stop");
        // The serial run is the reference: the uninterrupted run's samples, with the one
        // off-grid sample at t_mid in between.
        assert_eq!(serial.len(), whole.len() + 1);
        let off_grid = stop_at + 21;
        assert_eq!(serial[off_grid][0], t_mid.to_bits());
        for (k, x) in serial.iter().enumerate() {
            let w = if k < off_grid {
                k
            } else {
                k.max(1) - usize::from(k > off_grid)
            };
            if k != off_grid {
                assert!(
                    x == &whole[w],
                    "serial sample {k} differs (stopped at {stop_at})"
                );
            }
        }
        assert_eq!(threaded.len(), serial.len());
        for (k, (x, y)) in threaded.iter().zip(&serial).enumerate() {
            assert!(x == y, "threaded sample {k} differs (stopped at {stop_at})");
        }
    }
}

#[test]
fn a_step_failure_comes_after_every_sample_before_it() {
    let mut v = vehicle();
    // The step limit is reached on the way to the bump.
    v.model.settings.integrator.max_steps = 150;
    let mut out = vec![];
    for threaded in [true, false] {
        let mut s = solver(&v, threaded);
        let mut recs = vec![];
        let (_, err) = run(&v, &mut s, &RunOptions::from_vehicle(&v), |smp, _| {
            recs.push(record(smp));
            Control::Continue
        });
        let err = err.expect("the step limit stops the run");
        assert!(err.to_string().contains("step limit 150"), "{err}");
        let t_err = err.time;
        assert!(
            recs.last().is_some_and(|r| f64::from_bits(r[0]) <= t_err),
            "every sample emitted lies before the failure"
        );
        out.push((recs, err.to_string()));
    }
    assert!(out[0].0.len() > 10, "samples before the failure");
    assert!(out[0].0 == out[1].0, "the same samples before the failure");
    assert_eq!(out[0].1, out[1].1, "the same failure");
}

/// A callback that panics ends the run with that panic (the step thread notices that the
/// samples are no longer taken, returns, and is joined), instead of a step thread blocked
/// forever on a full queue.
#[test]
fn a_panicking_callback_does_not_hang_the_step_thread() {
    let v = vehicle();
    let mut s = solver(&v, true);
    let mut seen = 0;
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(&v, &mut s, &RunOptions::from_vehicle(&v), |_, _| {
            seen += 1;
            if seen == 100 {
                panic!("the callback's own failure");
            }
            Control::Continue
        })
    }));
    let e = r.expect_err("the panic comes back");
    assert_eq!(
        e.downcast_ref::<&str>(),
        Some(&"the callback's own failure")
    );
    assert_eq!(seen, 100);
}
