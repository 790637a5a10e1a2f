//! The paper's bump runs (DATA.md "The test run"): the right-front wheel meets the bump at
//! 3.00 s, 5 % modal damping lowers the A-B deflection amplitude after the bump, the state
//! at 4 s converges with the tolerance, and the Adams method agrees with DOP853.

mod common;
use flexvd_mbd::settings::Method;
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::run::{RunOptions, RunSummary, run};
use flexvd_vehicle::vehicle::{ChassisModel, VehicleDescription};

struct Run {
    summary: RunSummary,
    t: Vec<f64>,
    ab: Vec<f64>,
    q_end: Vec<f64>,
}

fn paper_run(desc: &VehicleDescription, modes: &flexvd_files::ModesFile) -> Run {
    let v = common::build(desc, modes, ChassisModel::Flexible { modes: None });
    let mut solver =
        Solver::new(common::build(desc, modes, ChassisModel::Flexible { modes: None }).model);
    let (mut t, mut ab) = (vec![], vec![]);
    let mut q_end = vec![];
    let (summary, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        t.push(sig.t);
        ab.push(sig.ab_deflection);
        q_end = s.data.q.as_slice().to_vec();
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    Run {
        summary,
        t,
        ab,
        q_end,
    }
}

/// RMS of the A-B deflection's vibration over `t0 <= t <= t1`: the signal minus its
/// centred moving average over one period of the lowest mode (which removes the
/// quasi-static part that follows the suspension loads and that damping cannot change).
fn vibration_rms(r: &Run, t0: f64, t1: f64, period: f64) -> f64 {
    let dt = r.t[1] - r.t[0];
    let half = (0.5 * period / dt).round() as usize;
    let mut sum = 0.0;
    let mut n = 0;
    for i in half..r.t.len().saturating_sub(half) {
        if r.t[i] < t0 || r.t[i] > t1 {
            continue;
        }
        let avg = r.ab[i - half..=i + half].iter().sum::<f64>() / (2 * half + 1) as f64;
        sum += (r.ab[i] - avg).powi(2);
        n += 1;
    }
    (sum / n.max(1) as f64).sqrt()
}

/// Peak-to-peak A-B deflection over `t0 <= t <= t1`.
fn amplitude(r: &Run, t0: f64, t1: f64) -> f64 {
    let w: Vec<f64> =
        r.t.iter()
            .zip(&r.ab)
            .filter(|(t, _)| **t >= t0 && **t <= t1)
            .map(|(_, a)| *a)
            .collect();
    w.iter().cloned().fold(f64::MIN, f64::max) - w.iter().cloned().fold(f64::MAX, f64::min)
}

#[test]
fn paper_case_bump_time_damping_tolerance_and_integrators() {
    let modes = common::modes(4);
    let damped = paper_run(&common::paper(true), &modes);
    let undamped = paper_run(&common::paper(false), &modes);
    let dt = 1.0 / 200.0;
    // Right front (index 1) meets the bump at 3.00 s within one output sample; the others
    // never do within 4 s (the bump lies under the right-front track only).
    let tb = damped.summary.bump_time[1].expect("right front met the bump");
    assert!((tb - 3.0).abs() <= dt, "bump at {tb}");
    for k in [0, 2, 3] {
        assert_eq!(damped.summary.bump_time[k], None, "wheel {k}");
    }
    // Before the bump both runs sit at the same static deflection (the damping does not
    // change the equilibrium): amplitude ~ the integration error.
    assert!(amplitude(&damped, 1.0, 2.9) < 1e-6);
    // After the bump: the damped amplitude is clearly below the undamped one (the last
    // half second, once the wheel has left the bump, isolates the free chassis vibration).
    let period = 1.0 / modes.frequencies_hz[0];
    let (pd, pu) = (amplitude(&damped, 3.5, 4.0), amplitude(&undamped, 3.5, 4.0));
    let (ad, au) = (
        vibration_rms(&damped, 3.5, 3.85, period),
        vibration_rms(&undamped, 3.5, 3.85, period),
    );
    eprintln!(
        "A-B after the bump (3.5-4 s): peak-to-peak damped {pd:.3e} m, undamped {pu:.3e} m; vibration RMS damped {ad:.3e} m, undamped {au:.3e} m"
    );
    assert!(pu > 1e-4, "the bump excites the chassis: {pu}");
    assert!(pd < pu, "damped {pd} vs undamped {pu}");
    // Measured: the vibration RMS drops by ~12 % (6.6e-4 vs 7.5e-4 m). Much of the A-B
    // motion after the bump is forced by the suspension (wheel hop near the chassis
    // frequencies, body pitch and roll) rather than free decay, which 5 % modal damping
    // reduces only near resonance; the bound asserts a reduction of at least 5 %, well
    // outside the integration error (< 1e-6 m, see the integrator comparison below).
    assert!(ad < 0.95 * au, "damped {ad} vs undamped {au}");

    // Tolerance convergence: rtol 1e-6 vs 1e-8 at t = 4 s.
    let mut loose = common::paper(true);
    loose.integrator.rtol = 1e-6;
    loose.integrator.atol = 1e-8;
    let mut tight = common::paper(true);
    tight.integrator.rtol = 1e-8;
    tight.integrator.atol = 1e-10;
    let (rl, rt) = (paper_run(&loose, &modes), paper_run(&tight, &modes));
    let dmax = rl
        .q_end
        .iter()
        .zip(&rt.q_end)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("max |q(4 s; rtol 1e-6) - q(4 s; rtol 1e-8)| = {dmax:.3e}");
    // Measured 3.8e-8: the global error of the rtol 1e-6 run, well below its tolerance
    // times the coordinates' size (O(1-8 m)); the bound 1e-6 keeps a 25x margin.
    assert!(dmax < 1e-6, "{dmax}");

    // The reference integrator (DOP853, not our code) at tight tolerance.
    let mut reference = tight.clone();
    reference.integrator.method = Method::Dop853;
    reference.integrator.rtol = 1e-9;
    reference.integrator.atol = 1e-11;
    reference.integrator.drift = flexvd_mbd::settings::DriftControl::None;
    let rr = paper_run(&reference, &modes);
    let dref = rr
        .q_end
        .iter()
        .zip(&rt.q_end)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dab = rr
        .ab
        .iter()
        .zip(&rt.ab)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("Adams(1e-8) vs DOP853(1e-9): max |dq(4 s)| = {dref:.3e}, max |d(A-B)| = {dab:.3e}");
    // Measured 3e-10 and 1.4e-9: both near their 1e-8 / 1e-9 tolerances; the bounds keep
    // a ~30x margin and are 1e5 below the A-B signal.
    assert!(dref < 1e-8, "{dref}");
    assert!(dab < 5e-8, "{dab}");
}
