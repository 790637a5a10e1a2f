//! Exact discontinuities (issue 10 part 2): road kinks, tire lift-off and touch-down and
//! bump-stop entry and exit are located on the Adams interpolant and the integrator
//! restarts there. A road with 100 kinks gives 100 restarts; a run into the stops and off
//! the ground counts its events by kind; both agree with DOP853 at tight tolerance. The
//! DOP853 path locates the same events with the same event functions (100 and 18).

mod common;
use flexvd_mbd::settings::Method;
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::road::{FeatureDescription, ProfileTable};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::signals::Signals;
use flexvd_vehicle::vehicle::{self, ChassisModel, VehicleDescription};

/// Located DOP853 (rtol 1e-10, no step limit) vs the step-limited reference [m]. Measured
/// 2.9e-10 (kinks) and 1.57e-8 (stops and lift-off); DOP853 stepping over the same events
/// without locating them is 2.2e-10 and 1.53e-8 off: at this tolerance the difference is
/// the method's own error over its long steps (903 and 389 steps against the reference's
/// 13394 and 8074), not the event handling. 3x margins.
const ERR_DOP853_KINKS: f64 = 1e-9;
const ERR_DOP853_STOPS: f64 = 5e-8;

/// Chassis centre of mass and wheel centres at every sample, and the solver statistics.
struct Trace {
    t: Vec<f64>,
    points: Vec<Vec<[f64; 3]>>,
    signals: Vec<Signals>,
    stats: flexvd_mbd::integrator::Stats,
}

fn trace(d: &VehicleDescription, modes: &flexvd_files::ModesFile) -> Trace {
    let v = common::build(d, modes, ChassisModel::Flexible { modes: None });
    let mut solver =
        Solver::new(common::build(d, modes, ChassisModel::Flexible { modes: None }).model);
    let mut tr = Trace {
        t: vec![],
        points: vec![],
        signals: vec![],
        stats: Default::default(),
    };
    let opts = RunOptions::from_vehicle(&v);
    let (s, err) = run(&v, &mut solver, &opts, |_, sig| {
        tr.t.push(sig.t);
        let mut p = vec![sig.chassis_com];
        p.extend(sig.tires.iter().map(|t| t.centre));
        tr.points.push(p);
        tr.signals.push(sig.clone());
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    tr.stats = s.stats;
    tr
}

/// Largest distance between the two runs' points at common samples [m].
fn max_difference(a: &Trace, b: &Trace) -> f64 {
    assert_eq!(a.t.len(), b.t.len());
    let mut m: f64 = 0.0;
    for (pa, pb) in a.points.iter().zip(&b.points) {
        for (x, y) in pa.iter().zip(pb) {
            for k in 0..3 {
                m = m.max((x[k] - y[k]).abs());
            }
        }
    }
    m
}

/// The independent reference: DOP853 at rtol 1e-11 with steps of at most 0.2 ms and event
/// handling off (`restart_on_regime_change = false`: none of our event code); without the
/// step limit its error control steps over stop entries and lift-offs with errors of
/// ~4e-9 m (measured); limited, two such runs agree to ~1e-11 m.
fn reference(d: &VehicleDescription) -> VehicleDescription {
    let mut r = d.clone();
    r.integrator.method = Method::Dop853;
    r.integrator.rtol = 1e-11;
    r.integrator.atol = 1e-13;
    r.integrator.h_max = 2e-4;
    r.integrator.restart_on_regime_change = false;
    r
}

/// The paper's damped buggy with 100 kinks under the right-front track (below).
fn hundred_kinks() -> VehicleDescription {
    let mut d = common::paper(true);
    // 100 table points 0.05 m apart under the right-front track, ahead of the wheel: a
    // sampled parabola (10 mm high), so the slope changes at every point, including both
    // ends where the table meets the ground.
    let n = 100;
    let x: Vec<f64> = (0..n).map(|k| -5.45 + 0.05 * k as f64).collect();
    let a = 0.01 / (49.5 * 49.5);
    let h: Vec<f64> = (0..n).map(|k| a * (k * (n - 1 - k)) as f64).collect();
    d.road.features = vec![FeatureDescription::Table(ProfileTable {
        x,
        h,
        z_min: -1.662,
        z_max: -1.362,
    })];
    // The right-front wheel (X = -0.0078, 2.235 m/s toward -X) leaves the last kink
    // (X = -5.45) at 2.44 s.
    d.run.t_end = 2.6;
    d
}

/// DOP853 with the default event settings (located, as the Adams path) and no step limit.
fn dop853_located(d: &VehicleDescription) -> VehicleDescription {
    let mut r = d.clone();
    r.integrator.method = Method::Dop853;
    r.integrator.rtol = 1e-10;
    r.integrator.atol = 1e-12;
    assert!(r.integrator.restart_on_regime_change && r.integrator.locate_events);
    r
}

#[test]
fn dop853_locates_the_100_kinks_and_matches_the_step_limited_reference() {
    let modes = common::modes(4);
    let d = hundred_kinks();
    let located = trace(&dop853_located(&d), &modes);
    let mut plain_d = dop853_located(&d);
    plain_d.integrator.restart_on_regime_change = false;
    let plain = trace(&plain_d, &modes);
    let refr = trace(&reference(&d), &modes);
    let err = max_difference(&located, &refr);
    let err_plain = max_difference(&plain, &refr);
    eprintln!(
        "DOP853 100 kinks: events {}, restarts {}, steps {}; max |located - reference| = {err:.3e} m; \
         without events {err_plain:.3e} m (steps {}); reference steps {}",
        located.stats.events,
        located.stats.restarts,
        located.stats.steps,
        plain.stats.steps,
        refr.stats.steps,
    );
    // One located event and one restart per kink, as the Adams path.
    assert_eq!(located.stats.events, 100);
    assert_eq!(located.stats.restarts, 100);
    assert_eq!(plain.stats.events, 0);
    assert!(
        err < ERR_DOP853_KINKS,
        "located DOP853 vs reference: {err:.3e} m"
    );
    // The unlocated run steps over the kinks under error control alone: as accurate at
    // this tolerance, with more steps (1065 against 903 measured).
    assert!(err_plain < ERR_DOP853_KINKS, "{err_plain:.3e} m");
}

#[test]
fn dop853_locates_stops_and_lift_off_as_the_adams_path() {
    let modes = common::modes(4);
    let text = include_str!("../../../fixtures/dune-buggy-stops-liftoff.toml");
    let d = vehicle::parse(text, "dune-buggy-stops-liftoff.toml").unwrap();
    let adams = trace(&d, &modes);
    let located = trace(&dop853_located(&d), &modes);
    let refr = trace(&reference(&d), &modes);
    let err = max_difference(&located, &refr);
    let mut plain_d = dop853_located(&d);
    plain_d.integrator.restart_on_regime_change = false;
    let plain = trace(&plain_d, &modes);
    let err_plain = max_difference(&plain, &refr);
    eprintln!(
        "DOP853 stops/lift-off: events {} (Adams {}), restarts {}, steps {}; max |located - reference| = {err:.3e} m; \
         without events {err_plain:.3e} m (steps {})",
        located.stats.events,
        adams.stats.events,
        located.stats.restarts,
        located.stats.steps,
        plain.stats.steps
    );
    // Every regime change the Adams path locates restarts the DOP853 path too, and almost
    // all of them are located there as well: on the embedded chassis 14 of 16 (with the
    // Schur solve and with the tree elimination of issue 14; an intermediate version of
    // the latter, the same mathematics in another order of operations, gave 13: which
    // grazing contacts the fallback takes is decided by round-off), the other two taken
    // by the fallback of reference.rs (a restart at the end of the crossing step, whose
    // accuracy the reference comparison below bounds); on the thin-tube chassis all 18 of
    // 18 were located at this tolerance, 16 of 18 at rtol 1e-11.
    assert_eq!(located.stats.restarts, adams.stats.events);
    assert!(
        located.stats.events + 2 >= adams.stats.events
            && located.stats.events <= located.stats.restarts,
        "located {} of {}",
        located.stats.events,
        adams.stats.events
    );
    assert_eq!(plain.stats.events + plain.stats.restarts, 0);
    assert!(
        err < ERR_DOP853_STOPS,
        "located DOP853 vs reference: {err:.3e} m"
    );
}

#[test]
fn a_road_with_100_kinks_gives_100_restarts_and_matches_dop853() {
    let modes = common::modes(4);
    let mut d = hundred_kinks();
    d.integrator.rtol = 1e-9;
    d.integrator.atol = 1e-11;
    let located = trace(&d, &modes);
    let mut unlocated_d = d.clone();
    unlocated_d.integrator.locate_events = false;
    let unlocated = trace(&unlocated_d, &modes);
    let refr = trace(&reference(&d), &modes);
    let err = max_difference(&located, &refr);
    let err_unlocated = max_difference(&unlocated, &refr);
    eprintln!(
        "100 kinks: events {}, restarts {}, steps {}; max |located - DOP853| = {err:.3e} m, \
         restart-at-step-end {err_unlocated:.3e} m (restarts {}, steps {}); DOP853 steps {}",
        located.stats.events,
        located.stats.restarts,
        located.stats.steps,
        unlocated.stats.restarts,
        unlocated.stats.steps,
        refr.stats.steps,
    );
    assert_eq!(located.stats.events, 100);
    assert_eq!(located.stats.restarts, 100);
    // Measured 1.9e-12 m (located) and 1.2e-10 m (restart at the end of the crossing
    // step): 1e-10 m bounds the located run with a 50x margin and fails for the other.
    assert!(err < 1e-10, "located events vs DOP853: {err:.3e} m");
    assert!(err < err_unlocated, "locating the kinks is more accurate");
}

#[test]
fn stops_and_lift_off_are_located_counted_and_match_dop853() {
    let modes = common::modes(4);
    let text = include_str!("../../../fixtures/dune-buggy-stops-liftoff.toml");
    let d = vehicle::parse(text, "dune-buggy-stops-liftoff.toml").unwrap();
    let v = common::build(&d, &modes, ChassisModel::Flexible { modes: None });
    let run_a = trace(&d, &modes);
    // Count the regime changes seen between consecutive samples, by kind.
    let (mut lift_off, mut touch_down, mut stop_in, mut stop_out) = (0, 0, 0, 0);
    for w in run_a.signals.windows(2) {
        for (k, wheel) in v.wheels.iter().enumerate() {
            let c = &wheel.spring_element.characteristic;
            let region = |s: &Signals| c.region(s.springs[k].length - wheel.free_length);
            let contact = |s: &Signals| s.tires[k].penetration > 0.0;
            match (contact(&w[0]), contact(&w[1])) {
                (true, false) => lift_off += 1,
                (false, true) => touch_down += 1,
                _ => {}
            }
            match (region(&w[0]), region(&w[1])) {
                (0, r) if r != 0 => stop_in += 1,
                (r, 0) if r != 0 => stop_out += 1,
                _ => {}
            }
        }
    }
    // The bump's two ends under each front wheel: 4 road kinks.
    let kinks = 4;
    let seen = lift_off + touch_down + stop_in + stop_out + kinks;
    eprintln!(
        "stops/lift-off: lift-offs {lift_off}, touch-downs {touch_down}, stop entries {stop_in}, \
         exits {stop_out}, kinks {kinks}; located events {} (restarts {}, steps {})",
        run_a.stats.events, run_a.stats.restarts, run_a.stats.steps
    );
    assert!(
        lift_off >= 2 && touch_down >= 2,
        "both front wheels leave the ground"
    );
    assert!(
        stop_in >= 2 && stop_out >= 2,
        "the front springs reach their stops"
    );
    // Every regime change is one located event (samples 0.5 ms apart separate them).
    assert_eq!(run_a.stats.events, seen);
    let refr = trace(&reference(&d), &modes);
    let err = max_difference(&run_a, &refr);
    eprintln!(
        "max |Adams - DOP853| = {err:.3e} m (DOP853 steps {})",
        refr.stats.steps
    );
    // Adams at rtol 1e-9 against DOP853 at 1e-11 through 18 events: measured 2e-11 m;
    // 1e-9 m keeps a 50x margin (an event restarted from the crossing step's interpolant,
    // the first version of this code, was 3e-6 m off).
    assert!(err < 1e-9, "Adams with events vs DOP853: {err:.3e} m");
}
