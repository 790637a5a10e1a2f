//! The conservative vehicle (no dampers, 0 % modal damping, flat road) keeps its total
//! energy (kinetic + gravity + springs + tires + strain), and with the modes removed the
//! flexible chassis reproduces a part-1 rigid chassis.

mod common;
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::ChassisModel;

#[test]
fn conservative_vehicle_keeps_its_energy_over_4_s() {
    let modes = common::modes(4);
    let mut d = common::paper(false);
    d.road.features.clear();
    for w in &mut d.wheels {
        w.spring.damping = 0.0;
    }
    // Right springs 20 % stiffer: the drop then rolls and twists the chassis as well, so its
    // antisymmetric modes move too (the embedded chassis's four lowest modes are all
    // antisymmetric: under a symmetric drop it would not deform). Still conservative.
    for w in d.wheels.iter_mut().filter(|w| w.centre[2] < -0.756) {
        w.spring.stiffness *= 1.2;
    }
    d.integrator.rtol = 1e-9;
    d.integrator.atol = 1e-11;
    let v = common::build(&d, &modes, ChassisModel::Flexible { modes: None });
    let mut solver =
        Solver::new(common::build(&d, &modes, ChassisModel::Flexible { modes: None }).model);
    let mut e = vec![];
    let mut strain_max: f64 = 0.0;
    // Start from Table 2 (tires unloaded, off equilibrium) so that everything moves: the
    // vehicle drops onto its tires and oscillates on springs and tires, the chassis deforms.
    let (s, err) = run(
        &v,
        &mut solver,
        &RunOptions {
            t_end: 4.0,
            equilibrium: false,
        },
        |_, sig| {
            e.push(sig.energy.total);
            strain_max = strain_max.max(sig.energy.strain);
            Control::Continue
        },
    );
    assert!(err.is_none(), "{err:?}");
    let e0 = e[0];
    let drift = e.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max);
    eprintln!(
        "energy drift {drift:.3e} J of {e0:.3} J; max strain energy {strain_max:.3e} J; residual {:.2e} m; steps {}",
        s.max_position_residual, s.stats.steps
    );
    // Measured 1.7e-6 J with hundreds of J exchanged between the terms at rtol 1e-9
    // (6600 steps; 1.8e-6 J on the thin-tube chassis); the bound 1e-4 J (1.5e-8 relative)
    // keeps a ~50x margin.
    assert!(strain_max > 1e-3, "the chassis deforms");
    assert!(drift < 1e-4, "energy drift {drift} J");
    assert!(s.max_position_residual < 1e-10);
}

#[test]
fn without_modes_the_flexible_chassis_matches_a_rigid_one() {
    let modes = common::modes(4);
    let d = common::paper(true);
    let runs: Vec<Vec<[f64; 3]>> = [
        ChassisModel::Flexible { modes: Some(0) },
        ChassisModel::Rigid,
    ]
    .into_iter()
    .map(|kind| {
        let v = common::build(&d, &modes, kind);
        let mut solver = Solver::new(common::build(&d, &modes, kind).model);
        let mut com = vec![];
        let opts = RunOptions {
            t_end: 3.6,
            equilibrium: true,
        };
        let (_, err) = run(&v, &mut solver, &opts, |_, sig| {
            com.push(sig.chassis_com);
            Control::Continue
        });
        assert!(err.is_none(), "{err:?}");
        com
    })
    .collect();
    let dmax = runs[0]
        .iter()
        .zip(&runs[1])
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    eprintln!("flexible(0 modes) vs rigid chassis: max |d com| = {dmax:.3e} m over the bump");
    // Same equations through different code (invariants vs a rigid body's inertia): the
    // difference is integration error at rtol 1e-7 (measured 1.3e-9 m over the bump).
    assert!(dmax < 1e-7, "{dmax}");
}
