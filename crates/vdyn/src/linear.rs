//! `vdyn --linear`: the whole-vehicle linear analysis at static equilibrium, printed on
//! stdout (docs/linear-analysis.md): the modes with natural frequency, damping ratio and
//! dominant motion; the FRFs from the road height under each wheel to the vertical
//! acceleration of each seat point; and, over an ISO 8608 road, the FRF-based ride
//! estimate. No run, no log.

use anyhow::{Result, anyhow};
use flexvd_vehicle::linear::{LinearAnalysis, analyze};
use flexvd_vehicle::linear_ride::{POINTS_PER_DECADE, RoadSpectrum, ride_estimate};
use flexvd_vehicle::vehicle::Vehicle;

/// FRF table frequencies [Hz] (octaves from 1 Hz, and 31.5 Hz: the ISO 2631-1 band).
pub const FRF_FREQUENCIES: [f64; 6] = [1.0, 2.0, 4.0, 8.0, 16.0, 31.5];

pub fn print(vehicle: &Vehicle) -> Result<()> {
    let a = analyze(vehicle).map_err(|e| anyhow!("linear analysis: {e}"))?;
    let lin = &a.linearization;
    println!(
        "linear analysis of '{}' at static equilibrium: {} independent coordinates",
        vehicle.description.name,
        lin.n_dof()
    );
    println!(
        "  equilibrium: {} Newton iterations, force residual {:.2e} N; stiffness asymmetry {:.2e}",
        a.equilibrium.iterations, lin.equilibrium_residual, lin.stiffness_asymmetry
    );
    println!(
        "  {:>9}  {:>7}  {:34}  kinetic-energy shares",
        "f_n [Hz]", "zeta", "motion"
    );
    for m in &a.modes {
        let shares: Vec<String> = m
            .shares
            .iter()
            .take(3)
            .map(|(l, f)| format!("{l} {:.0} %", f * 100.0))
            .collect();
        println!(
            "  {:9.3}  {:7.3}  {:34}  {}",
            m.mode.natural_frequency,
            m.mode.damping_ratio,
            m.name,
            shares.join(", ")
        );
    }
    print_step_limits(&a);
    if vehicle.chassis_points.is_empty() {
        println!(
            "  no seat points (the vehicle file's `seat_points`): no seat FRFs and no ride estimate"
        );
        return Ok(());
    }
    print_frfs(vehicle, &a)?;
    print_ride(vehicle, &a);
    Ok(())
}

/// The explicit Adams formulas' stability bound on the step at each order, set by the
/// modes of the table (docs/linear-analysis.md, docs/vdyn-performance.md "Ninth round").
fn print_step_limits(a: &LinearAnalysis) {
    let modes: Vec<(f64, f64)> = a
        .modes
        .iter()
        .map(|m| (m.mode.natural_frequency, m.mode.damping_ratio))
        .collect();
    let Some(lim) = flexvd_mbd::integrator::stability::step_limits(&modes) else {
        return;
    };
    println!(
        "  step limit of the Adams PECE formulas by order (their stability on these modes, whatever the tolerance: where the state is at rest, the steps hover about these):"
    );
    print!("  {:>9}", "order");
    for k in 1..=12 {
        print!(" {k:>6}");
    }
    println!();
    print!("  {:>9}", "h [ms]");
    for (h, _) in lim {
        print!(" {:>6.2}", h * 1e3);
    }
    println!();
    let mut setters: Vec<usize> = vec![];
    for &(_, m) in &lim {
        if !setters.contains(&m) {
            setters.push(m);
        }
    }
    let named: Vec<String> = setters
        .iter()
        .map(|&m| {
            let orders: Vec<usize> = (1..=12).filter(|&k| lim[k - 1].1 == m).collect();
            let (first, last) = (orders[0], orders[orders.len() - 1]);
            let range = if orders.len() == 1 {
                format!("order {first}")
            } else if last - first + 1 == orders.len() {
                format!("orders {first}-{last}")
            } else {
                let list: Vec<String> = orders.iter().map(|k| k.to_string()).collect();
                format!("orders {}", list.join(", "))
            };
            let md = &a.modes[m];
            format!(
                "{range}: the {:.3} Hz mode ({}, zeta {:.3})",
                md.mode.natural_frequency, md.name, md.mode.damping_ratio
            )
        })
        .collect();
    println!("  {:>9} {}", "set by", named.join("; "));
}

fn print_frfs(vehicle: &Vehicle, a: &LinearAnalysis) -> Result<()> {
    for (seat, p) in vehicle.chassis_points.iter().enumerate() {
        println!(
            "  FRF road height under each wheel -> vertical (Y) acceleration of seat '{}': |H| [(m/s^2)/m] / phase [deg]",
            p.name
        );
        print!("  {:>12}", "wheel");
        for f in FRF_FREQUENCIES {
            print!("  {:>14}", format!("{f} Hz"));
        }
        println!();
        for (i, w) in vehicle.wheels.iter().enumerate() {
            print!("  {:>12}", w.name);
            for f in FRF_FREQUENCIES {
                let h = a
                    .seat_acceleration_frf(i, seat, f)
                    .ok_or_else(|| anyhow!("singular dynamic stiffness at {f} Hz"))?;
                print!(
                    "  {:>14}",
                    format!("{:.3}/{:.0}", h.norm(), h.arg().to_degrees())
                );
            }
            println!();
        }
    }
    Ok(())
}

fn print_ride(vehicle: &Vehicle, a: &LinearAnalysis) {
    let Some(road) = RoadSpectrum::of_vehicle(vehicle) else {
        println!("  no ISO 8608 road in the vehicle file: no FRF-based ride estimate");
        return;
    };
    let vx = vehicle.description.velocity[0];
    match ride_estimate(a, vehicle, &road, vx, POINTS_PER_DECADE) {
        Ok(seats) => {
            println!(
                "  FRF-based ride estimate over the ISO 8608 road (Gd(n0) {:.3e} m^3, w {}, band {} .. {} cycles/m, coherence {}) at {} m/s:",
                road.gd_n0,
                road.waviness,
                road.band[0],
                road.band[1],
                road.coherence,
                vx.abs()
            );
            for s in seats {
                println!(
                    "  {:<12} a_w z {:.3} m/s^2 (Wk), unweighted r.m.s. {:.3} m/s^2",
                    s.seat, s.a_w, s.rms
                );
            }
            println!(
                "  (the time-domain figures: the run's summary, `seat ride ... a_w z`, where this estimate is printed beside them)"
            );
        }
        Err(e) => println!("  no FRF-based ride estimate: {e}"),
    }
}
