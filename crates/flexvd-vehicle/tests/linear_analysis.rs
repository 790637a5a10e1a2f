//! Whole-vehicle linear analysis of the dune buggy: the named mode table, and the FRF from
//! road height to chassis-node vertical motion against the nonlinear run over a small
//! sine road (issue 10, part 6).

mod common;
use flexvd_mbd::linearization::C64;
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::linear::analyze;
use flexvd_vehicle::road::{FeatureDescription, ProfileTable};
use flexvd_vehicle::vehicle::ChassisModel;
use std::f64::consts::PI;

/// FRF vs nonlinear run tolerance (relative phasor error), reason at its use.
const TOL_FRF: f64 = 1e-3;

#[test]
fn dune_buggy_modes_are_named_and_complete() {
    let modes = common::modes(4);
    let v = common::build(
        &common::paper(true),
        &modes,
        ChassisModel::Flexible { modes: None },
    );
    let a = analyze(&v).unwrap();
    let lin = &a.linearization;
    // 9 bodies... : chassis 7 + 4 modes, 4 wheels x 7; 4 revolutes x 5 equations, 5
    // normalizations: 39 - 25 = 14 independent coordinates.
    assert_eq!(lin.n_dof(), 14);
    eprintln!(
        "equilibrium: {} iterations, residual {:.2e}; least-squares residual {:.2e} N, K asymmetry {:.2e}",
        a.equilibrium.iterations,
        a.equilibrium.force_residual,
        lin.equilibrium_residual,
        lin.stiffness_asymmetry
    );
    for m in &a.modes {
        let shares: Vec<String> = m
            .shares
            .iter()
            .take(3)
            .map(|(l, f)| format!("{l} {:.0} %", f * 100.0))
            .collect();
        eprintln!(
            "{:8.3} Hz  zeta {:6.3}  {:24} {}",
            m.mode.natural_frequency,
            m.mode.damping_ratio,
            m.name,
            shares.join(", ")
        );
    }
    let names: Vec<&str> = a.vibration_modes().map(|m| m.name.as_str()).collect();
    // Three neutral motions (fore-aft, lateral, heading), eleven vibration modes.
    assert_eq!(a.modes.len() - names.len(), 3, "{names:?}");
    assert_eq!(names.len(), 11, "{names:?}");
    let neutral: Vec<&str> = a.modes[..3].iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        neutral,
        ["neutral: fore-aft", "neutral: lateral", "neutral: yaw"]
    );
    // The pure neutral motions: fore-aft and lateral are whole-vehicle translations (no
    // stiffness couples them to anything), so their energy is all translation.
    for m in &a.modes[..2] {
        let other: f64 = m.shares.iter().filter(|s| s.0 == "yaw").map(|s| s.1).sum();
        assert!(other < 0.02, "{}: {:?}", m.name, m.shares);
    }
    // The symmetric axles hop as pairs (in and out of phase), each pair named by both
    // corners; every corner's hop is found.
    for w in ["front_left", "front_right", "rear_left", "rear_right"] {
        assert!(
            names
                .iter()
                .any(|n| n.starts_with("wheel hop") && n.contains(w)),
            "no wheel hop for {w}: {names:?}"
        );
    }
    let hops = names.iter().filter(|n| n.starts_with("wheel hop")).count();
    assert_eq!(hops, 4, "{names:?}");
    for motion in ["bounce", "pitch", "roll"] {
        assert!(names.contains(&motion), "no {motion} mode: {names:?}");
    }
    assert!(
        lin.equilibrium_residual < 1e-6,
        "{}",
        lin.equilibrium_residual
    );
}

/// Least-squares phasor `a + j b` of `y = a sin(w t) + b cos(w t) + c`.
fn phasor(t: &[f64], y: &[f64], w: f64) -> C64 {
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut aty = nalgebra::Vector3::<f64>::zeros();
    for (ti, yi) in t.iter().zip(y) {
        let r = nalgebra::Vector3::new((w * ti).sin(), (w * ti).cos(), 1.0);
        ata += r * r.transpose();
        aty += r * *yi;
    }
    let x = ata.lu().solve(&aty).unwrap();
    C64::new(x[0], x[1])
}

/// The iso-c fixture: 10 m/s, seat points B (floor centre) and A (right-front tower).
fn iso_c() -> flexvd_vehicle::vehicle::VehicleDescription {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/dune-buggy-iso-c.toml");
    flexvd_vehicle::vehicle::load_file(&path).unwrap()
}

#[test]
fn frf_matches_the_nonlinear_run_over_a_small_sine_road() {
    // The nonlinear vehicle run (vdyn's `run`, its seat-point accelerations, events
    // located) over a 0.5 mm sine road under the left track at 10 m/s, against the seat
    // FRFs of the linear analysis at the same equilibrium.
    let modes = common::modes(4);
    let base = iso_c();
    let v = common::build(&base, &modes, ChassisModel::Flexible { modes: None });
    let a = analyze(&v).unwrap();
    let speed = -base.velocity[0];
    assert_eq!(speed, 10.0);
    let amp = 5e-4;
    let left: Vec<usize> = (0..v.wheels.len())
        .filter(|&i| v.description.wheels[i].centre[2] > -0.5)
        .collect();
    assert_eq!(left.len(), 2);
    // Points per wavelength of the road table.
    let per_wave = 40.0;
    for f in [1.5, 4.0, 9.0] {
        let w = 2.0 * PI * f;
        let k = w / speed;
        // Sine road under the left track, starting 0.5 m ahead of the front axle (the
        // vehicle travels toward -X), long enough for the run.
        let x0 = -0.0078 - 0.5;
        let t_end = 7.0;
        let length = speed * t_end + 4.0;
        let n = (length * k / (2.0 * PI) * per_wave).ceil() as usize;
        let dx = length / n as f64;
        let xs: Vec<f64> = (0..=n)
            .map(|i| x0 - length * (n - i) as f64 / n as f64)
            .collect();
        let hs: Vec<f64> = xs.iter().map(|x| amp * (k * (x0 - x)).sin()).collect();
        // The table is linear between its points: its fundamental is the sine's times
        // sinc^2(k dx / 2) exactly (samples convolved with the hat function), 0.2 % below
        // it at 40 points per wavelength; the prediction carries the same factor.
        let sinc = (0.5 * k * dx).sin() / (0.5 * k * dx);
        let table_gain = sinc * sinc;
        let mut desc = base.clone();
        desc.run.t_end = t_end;
        desc.road.features = vec![FeatureDescription::Table(ProfileTable {
            x: xs,
            h: hs,
            z_min: -0.2,
            z_max: 0.5,
        })];
        let vr = common::build(&desc, &modes, ChassisModel::Flexible { modes: None });
        let mut solver =
            Solver::new(common::build(&desc, &modes, ChassisModel::Flexible { modes: None }).model);
        let opts = flexvd_vehicle::run::RunOptions::from_vehicle(&vr);
        let mut ts = vec![];
        let mut acc: Vec<Vec<f64>> = vec![vec![]; vr.chassis_points.len()];
        let (_, err) = flexvd_vehicle::run::run(&vr, &mut solver, &opts, |_, sig| {
            // Steady state: after 4 s (the slowest decay, bounce at 0.89 Hz with zeta
            // 0.47, is exp(-2.6 * 4) = 3e-5 of its start; the least damped mode, chassis
            // mode 4 at 11 Hz with zeta 0.057, exp(-3.9 * 4) = 2e-7).
            if sig.t >= 4.0 {
                ts.push(sig.t);
                for (k, p) in sig.chassis_points.iter().enumerate() {
                    acc[k].push(p.acceleration[1]);
                }
            }
            Control::Continue
        });
        assert!(err.is_none(), "{err:?}");
        for (seat, y) in acc.iter().enumerate() {
            let measured = phasor(&ts, y, w);
            // Linear prediction: each left wheel sees A sin(w t + k (x0 - x_i0)).
            let mut predicted = C64::new(0.0, 0.0);
            for &i in &left {
                let xi = v.description.wheels[i].centre[0];
                let phase = k * (x0 - xi);
                let h = a.seat_acceleration_frf(i, seat, f).unwrap();
                predicted += h * C64::from_polar(amp * table_gain, phase);
            }
            let err = (measured - predicted).norm() / predicted.norm();
            eprintln!(
                "{f} Hz seat {}: nonlinear {:.5e} m/s^2 at {:.2} deg, FRF {:.5e} m/s^2 at {:.2} deg, error {:.3} %",
                v.chassis_points[seat].name,
                measured.norm(),
                measured.arg().to_degrees(),
                predicted.norm(),
                predicted.arg().to_degrees(),
                err * 100.0
            );
            // Measured 0.004-0.044 % (9 Hz the largest); 0.1 % passes them with a 2x
            // margin and fails without the table factor (0.2 %). The
            // remaining differences are the nonlinear run's, not the FRF's: the quadratic
            // tire and the arm kinematics at road amplitude / static tire deflection
            // (0.5 mm / 30 mm = 1.7e-2) perturb the fundamental at second order in it
            // (~3e-4), residual transients are < 3e-5, integrator tolerance 1e-7. Halving
            // the amplitude takes the 9 Hz differences to 0.013 % (B) and 0.004 % (A),
            // measured: they are the nonlinear run's, not the FRF's.
            assert!(err < TOL_FRF, "{f} Hz seat {seat}: {err}");
        }
    }
}

#[test]
fn seat_frf_equals_the_marker_frf_at_the_same_node() {
    // The iso-c fixture's seat points are the deflection nodes B and A: the seat rows
    // (central differences of the chassis-point position) and the marker rows (the
    // engine's position Jacobian) are independent paths to the same vertical motion.
    let desc = iso_c();
    assert_eq!(desc.seat_points, ["point_b", "point_a"]);
    let modes = common::modes(4);
    let v = common::build(&desc, &modes, ChassisModel::Flexible { modes: None });
    let a = analyze(&v).unwrap();
    let [point_a, point_b] = v.deflection_markers;
    for wheel in 0..4 {
        for f in [0.5, 2.0, 8.0, 20.0] {
            for (seat, marker) in [(0, point_b), (1, point_a)] {
                let s = a.seat_acceleration_frf(wheel, seat, f).unwrap();
                let m = a.vertical_acceleration_frf(wheel, marker, f).unwrap();
                // Central differences with step 1e-6 of an at most quadratic function:
                // rounding only, ~1e-16 / 1e-6 = 1e-10 relative.
                assert!(
                    (s - m).norm() <= 1e-7 * m.norm(),
                    "wheel {wheel} {f} Hz: {s} vs {m}"
                );
            }
        }
    }
    // The batched path of the ride estimate (one factorization per frequency for all
    // wheels) is the per-wheel path bit for bit: the same factor and the same solves.
    for f in [0.5, 2.0, 8.0, 20.0] {
        let all = a.responses_to_road(f).unwrap();
        for (wheel, x) in all.iter().enumerate() {
            assert_eq!(
                x,
                &a.response_to_road(wheel, f).unwrap(),
                "wheel {wheel} {f} Hz"
            );
            for seat in 0..2 {
                assert_eq!(
                    a.seat_acceleration_of(seat, x, f),
                    a.seat_acceleration_frf(wheel, seat, f).unwrap()
                );
            }
        }
    }
}

/// Time-domain a_w of the nonlinear run over the iso-c fixture's class C road (20 s,
/// 10 m/s) against the FRF-based estimate from the road's PSD.
#[test]
fn frf_ride_estimate_matches_the_time_domain_run_over_a_class_c_road() {
    use flexvd_vehicle::linear_ride::{POINTS_PER_DECADE, RoadSpectrum, ride_estimate};
    let desc = iso_c();
    let modes = common::modes(4);
    let v = common::build(&desc, &modes, ChassisModel::Flexible { modes: None });
    let a = analyze(&v).unwrap();
    let road = RoadSpectrum::of_vehicle(&v).unwrap();
    let est = ride_estimate(&a, &v, &road, desc.velocity[0], POINTS_PER_DECADE).unwrap();
    let fine = ride_estimate(&a, &v, &road, desc.velocity[0], 2 * POINTS_PER_DECADE).unwrap();
    for (e, f) in est.iter().zip(&fine) {
        // The grid resolves every resonance: doubling it changes a_w by rounding only.
        assert!((e.a_w - f.a_w).abs() <= 1e-4 * f.a_w, "{e:?} vs {f:?}");
    }

    let mut solver =
        Solver::new(common::build(&desc, &modes, ChassisModel::Flexible { modes: None }).model);
    let opts = flexvd_vehicle::run::RunOptions::from_vehicle(&v);
    let mut t = vec![];
    let mut acc: Vec<Vec<f64>> = vec![vec![]; v.chassis_points.len()];
    let (summary, err) = flexvd_vehicle::run::run(&v, &mut solver, &opts, |_, sig| {
        t.push(sig.t);
        for (k, p) in sig.chassis_points.iter().enumerate() {
            acc[k].push(p.acceleration[1]);
        }
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    let fs = desc.output.sample_rate;
    let wk = flexvd_ride::DigitalWeighting::new(flexvd_ride::WeightingKind::Wk, fs).unwrap();
    // From 2 s: the road's 5 m lead-in is under the rear wheels until 0.85 s, and the
    // start transients (slowest vibration decay 1 / (zeta w) = 0.25 s) are gone.
    let start = t.iter().position(|&ti| ti >= 2.0).unwrap();
    for (k, e) in est.iter().enumerate() {
        let weighted = wk.filter(&acc[k]).unwrap();
        let a_w = flexvd_ride::metrics::rms(&weighted[start..]);
        let rms = flexvd_ride::metrics::rms(&acc[k][start..]);
        let err = (a_w - e.a_w) / e.a_w;
        eprintln!(
            "seat {}: a_w time domain {a_w:.4} m/s^2, FRF {:.4} m/s^2 ({:+.1} %); r.m.s. {rms:.4} vs {:.4} m/s^2; run {:.1} s wall",
            e.seat,
            e.a_w,
            err * 100.0,
            e.rms,
            summary.wall_time.as_secs_f64()
        );
        // Measured +0.1 % (B) and +0.7 % (A, over the right-front tower, the larger
        // wheel-hop content). The road is a sum of cosines with deterministic amplitudes
        // (docs/roads.md), so the 18 s record has no random-amplitude scatter (the
        // 1/sqrt(2 B T) ~ 10 % of a Gaussian record) and its power equals the PSD's up to
        // cross terms between neighbouring cosines; what remains is the nonlinear run's
        // (quadratic tires at class C amplitudes, arm kinematics). 3 % keeps a 4x
        // margin over the worst seat and still fails a missing Wk weighting (the
        // unweighted r.m.s. is 3.5 % (A) and 10 % (B) above a_w).
        assert!(err.abs() < 0.03, "seat {}: {err}", e.seat);
    }
}
