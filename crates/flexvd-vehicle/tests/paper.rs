//! The paper's bump runs (docs/paper-data.md "The test run"): the right-front wheel meets the bump at
//! 3.00 s, 5 % modal damping lowers the chassis vibration after the bump (every mode, and the
//! A-B deflection by what the suspension damping leaves to it), the state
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
    /// Modal coordinates of the chassis and their rates, per sample.
    p: Vec<Vec<f64>>,
    pd: Vec<Vec<f64>>,
    q_end: Vec<f64>,
}

fn paper_run(desc: &VehicleDescription, modes: &flexvd_files::ModesFile) -> Run {
    let v = common::build(desc, modes, ChassisModel::Flexible { modes: None });
    let mut solver =
        Solver::new(common::build(desc, modes, ChassisModel::Flexible { modes: None }).model);
    let (mut t, mut ab, mut p, mut pd) = (vec![], vec![], vec![], vec![]);
    let mut q_end = vec![];
    let o = v.model.bodies[v.chassis].offset;
    let (summary, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        t.push(sig.t);
        ab.push(sig.ab_deflection);
        p.push(s.data.q.as_slice()[o + 7..o + 7 + v.n_modes].to_vec());
        pd.push(s.data.qdot.as_slice()[o + 7..o + 7 + v.n_modes].to_vec());
        q_end = s.data.q.as_slice().to_vec();
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    Run {
        summary,
        t,
        ab,
        p,
        pd,
        q_end,
    }
}

/// RMS over `t0 <= t <= t1` of the vibration of a sampled signal `x(t)`: the signal minus
/// its centred moving average over one `period` (which removes the quasi-static part
/// that follows the suspension loads and that material damping cannot change).
fn vibration_rms(t: &[f64], x: &[f64], t0: f64, t1: f64, period: f64) -> f64 {
    let d = detrend(t, x, period);
    let w: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] >= t0 && t[i] <= t1 && d[i].is_finite())
        .map(|i| d[i])
        .collect();
    assert!(w.len() > 10, "window {t0}-{t1} s holds {} samples", w.len());
    (w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt()
}

/// `x` minus its centred moving average over one `period` (NaN where the average lacks data).
fn detrend(t: &[f64], x: &[f64], period: f64) -> Vec<f64> {
    let half = (0.5 * period / (t[1] - t[0])).round() as usize;
    (0..x.len())
        .map(|i| {
            if i < half || i + half >= x.len() {
                f64::NAN
            } else {
                x[i] - x[i - half..=i + half].iter().sum::<f64>() / (2 * half + 1) as f64
            }
        })
        .collect()
}

/// Decay rate of mode `a`'s vibration over `[t0, t1]`: the least-squares slope of
/// ln E(t), `E = 1/2 (v^2 + w^2 x^2)` with `x`, `v` the detrended `p_a`, `pdot_a` (for a
/// free damped mode E decays as exp(-2 sigma t) with no ripple at leading order, so
/// the slope is -2 sigma and is robust where a few-cycle RMS is not).
fn modal_decay_rate(r: &Run, a: usize, w: f64, t0: f64, t1: f64) -> f64 {
    let period = 2.0 * std::f64::consts::PI / w;
    let x = detrend(&r.t, &r.p.iter().map(|p| p[a]).collect::<Vec<_>>(), period);
    let v = detrend(&r.t, &r.pd.iter().map(|p| p[a]).collect::<Vec<_>>(), period);
    let pts: Vec<(f64, f64)> = (0..r.t.len())
        .filter(|&i| r.t[i] >= t0 && r.t[i] <= t1 && x[i].is_finite())
        .map(|i| (r.t[i], (0.5 * (v[i] * v[i] + w * w * x[i] * x[i])).ln()))
        .collect();
    assert!(pts.len() > 20, "window {t0}-{t1} s: {} samples", pts.len());
    let n = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    -0.5 * sxy / sxx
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
    // After the bump (the right-front wheel leaves it at 3.0 + 1 m / 2.235 m/s = 3.45 s).
    //
    // What the physics supports (the closed-form ring-down of a free chassis in
    // tests/modal_damping.rs proves that C_ff = diag(2 zeta w) enters correctly; here
    // the vehicle adds its own couplings). The A-B deflection is dominated by the low modes
    // (4.5-7.6 Hz); the suspension dampers take some of their energy where the mounts
    // move (much of it on the thin-tube chassis, whose mode 0 moved them; little on the
    // embedded one, whose mode 0 is the frame's torsion). Nor is the response after the
    // bump a free decay: the wheels, body bounce and pitch keep feeding the modes, so the
    // textbook exp(-2 pi zeta 2) = 0.53 over two cycles does not apply to the A-B signal.
    // Checked here: (1) the material's share of mode 0's decay; (2) material damping
    // lowers the vibration of every mode, more for higher modes (its rate zeta w_a grows
    // with the frequency); (3) the A-B vibration drops by the modest amount this implies;
    // (4) without the suspension dampers the same 5 % lowers the A-B vibration far more.
    let period = |a: usize| 1.0 / modes.frequencies_hz[a];
    let w0 = 2.0 * std::f64::consts::PI * modes.frequencies_hz[0];
    let (su, sd) = (
        modal_decay_rate(&undamped, 0, w0, 3.45, 3.89),
        modal_decay_rate(&damped, 0, w0, 3.45, 3.89),
    );
    eprintln!(
        "mode 0 vibration decay rate 3.45-3.89 s: undamped run {su:.3} 1/s, damped {sd:.3} 1/s; zeta w_0 = {:.3} 1/s",
        0.05 * w0
    );
    // (1) The material damping adds about zeta w_0 to mode 0's decay rate, on top of what
    // the suspension dampers take from it. Measured on the embedded chassis: 0.85 1/s
    // undamped, 2.05 1/s damped, so the material adds 1.21 1/s against zeta w_0 = 1.42
    // (mode 0 is the frame's torsion, which moves the suspension mounts little; on the
    // thin-tube chassis the suspension took 7.2 1/s and the material 1.8). Bounds: half to
    // one and a half times zeta w_0 (the bump keeps feeding the mode, see above).
    let added = sd - su;
    assert!(
        added > 0.5 * 0.05 * w0 && added < 1.5 * 0.05 * w0,
        "material share of mode 0's decay {added} 1/s (undamped {su}, damped {sd})"
    );
    // (2) Per-mode vibration RMS, damped / undamped, over 3.5-3.89 s (the end keeps the
    // moving average of mode 0 inside the run). Measured 0.84, 0.72, 0.66, 0.38.
    let mut ratios = vec![];
    for a in 0..4 {
        let x = |r: &Run| r.p.iter().map(|p| p[a]).collect::<Vec<_>>();
        let ratio = vibration_rms(&damped.t, &x(&damped), 3.5, 3.89, period(a))
            / vibration_rms(&undamped.t, &x(&undamped), 3.5, 3.89, period(a));
        eprintln!(
            "mode {a} ({:.2} Hz): vibration RMS damped/undamped {ratio:.3}",
            modes.frequencies_hz[a]
        );
        // < 0.9: clearly below (the integration error is ~1e-5 of the signal).
        assert!(ratio < 0.9, "mode {a}: ratio {ratio}");
        ratios.push(ratio);
    }
    // The material rate zeta w_a grows with the frequency: the highest mode drops most.
    // Not strictly in order: mode 1 (torsion with the cage's sway) is still fed by the
    // wheels after the bump (measured 0.615, 0.743, 0.483, 0.334; on the thin-tube chassis
    // 0.84, 0.72, 0.66, 0.38 were in order).
    assert!(
        ratios[3] < ratios[..3].iter().copied().fold(f64::INFINITY, f64::min),
        "{ratios:?}"
    );
    let (pd, pu) = (amplitude(&damped, 3.5, 4.0), amplitude(&undamped, 3.5, 4.0));
    let (ad, au) = (
        vibration_rms(&damped.t, &damped.ab, 3.5, 3.85, period(0)),
        vibration_rms(&undamped.t, &undamped.ab, 3.5, 3.85, period(0)),
    );
    eprintln!(
        "A-B after the bump (3.5-4 s): peak-to-peak damped {pd:.3e} m, undamped {pu:.3e} m; vibration RMS damped {ad:.3e} m, undamped {au:.3e} m (ratio {:.3})",
        ad / au
    );
    assert!(pu > 1e-4, "the bump excites the chassis: {pu}");
    assert!(pd < pu, "damped {pd} vs undamped {pu}");
    // (3) Measured ratio 0.82 (thin-tube chassis 0.88): the material damping's share of
    // the modes' decay over the ~0.1-0.3 s since the excitation, exp(-zeta w tau) =
    // 0.87-0.65 for mode 0. The bound 0.95 is ~100x outside the integration error
    // (< 1e-6 m, see the integrator comparison below).
    assert!(ad < 0.95 * au, "damped {ad} vs undamped {au}");
    // (4) Without the suspension dampers the material damping is the chassis' only
    // dissipation, and the same 5 % lowers the A-B vibration more (measured ratio 0.66,
    // against 0.82 with them; thin-tube chassis 0.61 and 0.88); 0.75 separates the two.
    let no_dampers = |damped: bool| {
        let mut d = common::paper(damped);
        for w in &mut d.wheels {
            w.spring.damping = 0.0;
        }
        paper_run(&d, &modes)
    };
    let (d0, u0) = (no_dampers(true), no_dampers(false));
    let r0 = vibration_rms(&d0.t, &d0.ab, 3.5, 3.85, period(0))
        / vibration_rms(&u0.t, &u0.ab, 3.5, 3.85, period(0));
    eprintln!("without suspension dampers: A-B vibration RMS ratio damped/undamped {r0:.3}");
    assert!(r0 < 0.75, "{r0}");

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
