//! The calibration's stress objective (issue 15): the chassis at rest on its suspension.
//!
//! The load case is the vehicle's own (flexvd_vehicle::vehicle::statics::chassis_rest_loads:
//! spring forces at the towers, arm reactions with their moments at the pivots, summing to
//! the chassis weight), applied to the free chassis with inertia relief, which puts gravity
//! back as the rigid-body acceleration that balances them. The response is the full finite
//! element static solution (flexvd_fem::attachment::inertia_relief_solve), not a modal one,
//! and the stresses are flexvd-stress's fibre model, element by element: the same figures
//! the stress recovery reproduces with attachment modes (crates/flexvd-vehicle/tests/
//! stress_static.rs).

use anyhow::{Result, anyhow};
use flexvd_fem::Prepared;
use flexvd_fem::assembly::rigid_modes;
use flexvd_fem::attachment::inertia_relief_solve;
use flexvd_fem::stress_modes::element_max_von_mises;
use flexvd_vehicle::vehicle::VehicleDescription;
use flexvd_vehicle::vehicle::statics::chassis_rest_loads;
use nalgebra::Vector3;

/// Largest von Mises stress of every element at rest [Pa], in mesh element order.
pub fn rest_von_mises(prep: &Prepared, vehicle: &VehicleDescription) -> Result<Vec<f64>> {
    let mesh = &prep.chassis.mesh;
    let com = Vector3::from(prep.file.body_origin);
    let loads = chassis_rest_loads(vehicle, mesh, com, prep.file.invariants.mass)
        .map_err(|e| anyhow!("{e}"))?;
    let f = faer::Mat::from_fn(mesh.dof(), 1, |i, _| loads[i]);
    let rigid = rigid_modes(mesh, com);
    let u = inertia_relief_solve(&prep.k, &prep.m.to_sparse(), &rigid, &f)
        .map_err(|e| anyhow!("at-rest static solution: {e}"))?;
    element_max_von_mises(mesh, |i| u[(i, 0)]).map_err(|e| anyhow!("at-rest stresses: {e}"))
}

/// The default power of [`soft_max`].
pub const SOFT_MAX_POWER: i32 = 16;

/// A smooth upper estimate of the largest entry: the p-norm (p = 16 overestimates the
/// maximum of n values by at most n^(1/16), 1.33 for the 91 elements, and much less when
/// one element dominates; a higher p is closer to the maximum and less smooth). Smooth, so
/// that the Levenberg-Marquardt Jacobian by forward differences sees which elements to
/// relieve, not only the current worst one.
pub fn soft_max(v: &[f64], p: i32) -> f64 {
    let m = v.iter().copied().fold(0.0, f64::max);
    if m == 0.0 {
        return 0.0;
    }
    m * v
        .iter()
        .map(|x| (x / m).powi(p))
        .sum::<f64>()
        .powf(1.0 / p as f64)
}

/// The at-rest stress table of a design point: the `top` most stressed elements (with
/// their design names and families) and the peak of each family.
pub fn stress_report(design: &crate::Design, p: &crate::Params, top: usize) -> Result<String> {
    use std::fmt::Write as _;
    let vehicle = design
        .vehicle
        .as_ref()
        .ok_or_else(|| anyhow!("the design has no [stress] section naming a vehicle"))?;
    let ch = design.chassis(p)?;
    let prep = flexvd_fem::prepare(
        &ch,
        &flexvd_fem::PrepSettings {
            modes: 4,
            method: flexvd_fem::Method::Dense,
            ..Default::default()
        },
    )?;
    let vm = rest_von_mises(&prep, vehicle)?;
    let names = design.full_elements();
    let mut order: Vec<usize> = (0..vm.len()).collect();
    order.sort_by(|&a, &b| vm[b].total_cmp(&vm[a]));
    let mut out = String::new();
    writeln!(
        out,
        "at-rest von Mises (full static solution, inertia relief):"
    )?;
    for &e in order.iter().take(top) {
        let (a, b, fam) = &names[e];
        writeln!(
            out,
            "  element {:3} {a:>5}-{b:<5} {fam:<14} {:7.1} MPa",
            e + 1,
            vm[e] * 1e-6
        )?;
    }
    for (fi, f) in design.family.iter().enumerate() {
        let peak = (0..vm.len())
            .filter(|&e| prep.chassis.mesh.elements[e].section == fi)
            .map(|e| vm[e])
            .fold(0.0, f64::max);
        writeln!(out, "  family {:<14} peak {:7.1} MPa", f.name, peak * 1e-6)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::soft_max;

    #[test]
    fn soft_max_bounds_the_maximum_from_above_by_at_most_n_to_the_sixteenth() {
        // Closed form: for n equal values the p-norm is n^(1/p) times the value.
        let v = vec![3.0; 91];
        let s = soft_max(&v, 16);
        assert!((s / 3.0 - 91f64.powf(1.0 / 16.0)).abs() < 1e-12, "{s}");
        // One dominant value: the others add almost nothing ((1/2)^16 each).
        let mut w = vec![1.0; 91];
        w[7] = 2.0;
        let s = soft_max(&w, 16);
        assert!(s >= 2.0 && s < 2.0 * (1.0 + 90.0 * 0.5f64.powi(16)).powf(1.0 / 16.0) + 1e-12);
        assert_eq!(soft_max(&[0.0, 0.0], 16), 0.0);
        // A higher power is closer to the maximum (and never below it).
        let s32 = soft_max(&v, 32);
        assert!((3.0..soft_max(&v, 16)).contains(&s32));
    }
}
