//! Static corner loads and the spring preloads that carry them at the design position
//! (docs/paper-data.md: "the spring free lengths so that each spring carries its static corner load
//! at the design position"). The chassis weight is split between the axles by the lever
//! rule on the centre of mass's X and within an axle by its Z; each trailing arm then
//! balances, about its pivot axis, the net upward load at the wheel centre (tire force
//! minus the wheel's weight = the chassis share) against the spring force along the
//! spring line. This is a rigid, small-deflection estimate; the run's static equilibrium
//! then settles the rest (tire deflection, chassis deformation).

use nalgebra::Vector3;

/// Chassis weight share of each wheel [N] (upward force the wheel passes to the chassis).
/// `axle_front[i]` tells the axle of wheel `i`; `centres` are wheel centres.
pub fn chassis_shares(
    chassis_weight: f64,
    chassis_com: Vector3<f64>,
    centres: &[Vector3<f64>],
    axle_front: &[bool],
) -> Vec<f64> {
    let mean_x = |front: bool| {
        let xs: Vec<f64> = centres
            .iter()
            .zip(axle_front)
            .filter(|(_, f)| **f == front)
            .map(|(c, _)| c.x)
            .collect();
        xs.iter().sum::<f64>() / xs.len().max(1) as f64
    };
    let (xf, xr) = (mean_x(true), mean_x(false));
    let front_share = if (xr - xf).abs() > 0.0 {
        (xr - chassis_com.x) / (xr - xf)
    } else {
        0.5
    };
    centres
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let axle_load = chassis_weight
                * if axle_front[i] {
                    front_share
                } else {
                    1.0 - front_share
                };
            // Lever rule across the axle between this wheel and its axle partner(s).
            let others: Vec<&Vector3<f64>> = centres
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i && axle_front[*j] == axle_front[i])
                .map(|(_, c)| c)
                .collect();
            match others.as_slice() {
                [o] if (c.z - o.z).abs() > 0.0 => axle_load * (chassis_com.z - o.z) / (c.z - o.z),
                _ => axle_load / (others.len() + 1) as f64,
            }
        })
        .collect()
}

/// Spring compression [N] that balances the arm about its pivot axis with the net upward
/// load `share` at the wheel centre.
pub fn spring_compression(
    share: f64,
    wheel: Vector3<f64>,
    pivot: Vector3<f64>,
    axis: Vector3<f64>,
    arm_point: Vector3<f64>,
    chassis_point: Vector3<f64>,
) -> f64 {
    let n = (chassis_point - arm_point).normalize();
    let load_moment = (wheel - pivot)
        .cross(&Vector3::new(0.0, share, 0.0))
        .dot(&axis);
    // Compression C pushes the arm along -n.
    let unit_moment = (arm_point - pivot).cross(&(-n)).dot(&axis);
    -load_moment / unit_moment
}

/// [`chassis_shares`] for a vehicle description: each wheel's share of the chassis weight
/// [N] (the description's wheels, axles and gravity).
pub fn vehicle_shares(
    desc: &super::VehicleDescription,
    chassis_mass: f64,
    chassis_com: Vector3<f64>,
) -> Vec<f64> {
    let g = Vector3::from(desc.gravity).norm();
    let centres: Vec<Vector3<f64>> = desc
        .wheels
        .iter()
        .map(|w| Vector3::from(w.centre))
        .collect();
    let front: Vec<bool> = desc.wheels.iter().map(|w| w.axle == "front").collect();
    chassis_shares(chassis_mass * g, chassis_com, &centres, &front)
}

/// Nodal forces and moments (6 per node, the mesh's DOF order) that the trailing arms and
/// springs put on the chassis at rest, by the static split above: per wheel the spring's
/// compression C along its line at the tower node, and at the pivot the arm's reaction
/// (force `share y - C n`; moment about the pivot of the wheel load and the spring force,
/// whose component along the hinge axis vanishes by the choice of C). The loads sum to the
/// chassis weight upward; with inertia relief (gravity as the rigid-body acceleration that
/// balances them) they are the chassis's load case at rest. Used by the stress checks and
/// by the chassis calibration's stress objective.
pub fn chassis_rest_loads(
    desc: &super::VehicleDescription,
    mesh: &flexvd_files::Mesh,
    chassis_com: Vector3<f64>,
    chassis_mass: f64,
) -> Result<Vec<f64>, String> {
    let shares = vehicle_shares(desc, chassis_mass, chassis_com);
    let centres: Vec<Vector3<f64>> = desc
        .wheels
        .iter()
        .map(|w| Vector3::from(w.centre))
        .collect();
    let mut f = vec![0.0; mesh.dof()];
    let node = |set: &str| {
        mesh.node_set(set)
            .and_then(|s| s.nodes.first().copied())
            .ok_or_else(|| format!("the chassis has no node set '{set}' (named by the vehicle)"))
    };
    for (i, w) in desc.wheels.iter().enumerate() {
        let pn = node(&w.pivot)?;
        let sn = node(&w.spring.chassis_node)?;
        let pivot = Vector3::from(mesh.nodes[pn].position);
        let top = Vector3::from(mesh.nodes[sn].position);
        let bottom = Vector3::from(w.spring.arm_point);
        let axis = Vector3::from(w.axis).normalize();
        let c = spring_compression(shares[i], centres[i], pivot, axis, bottom, top);
        let n = (top - bottom).normalize();
        let up = Vector3::new(0.0, shares[i], 0.0);
        let force_pivot = up - c * n;
        let moment_pivot = (centres[i] - pivot).cross(&up) - (bottom - pivot).cross(&(c * n));
        for d in 0..3 {
            f[6 * sn + d] += c * n[d];
            f[6 * pn + d] += force_pivot[d];
            f[6 * pn + 3 + d] += moment_pivot[d];
        }
    }
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_sum_to_the_weight_and_balance_its_moments() {
        let c = [
            Vector3::new(2.5, 0.4, 0.3),
            Vector3::new(2.5, 0.4, -1.8),
            Vector3::new(0.0, 0.35, 0.0),
            Vector3::new(0.0, 0.35, -1.5),
        ];
        let com = Vector3::new(1.4, 0.37, -0.7);
        let s = chassis_shares(1000.0, com, &c, &[false, false, true, true]);
        let sum: f64 = s.iter().sum();
        // Exact algebra: round-off.
        assert!((sum - 1000.0).abs() < 1e-9);
        let mx: f64 = s.iter().zip(&c).map(|(f, p)| f * (p.x - com.x)).sum();
        let mz: f64 = s.iter().zip(&c).map(|(f, p)| f * (p.z - com.z)).sum();
        assert!(mx.abs() < 1e-9 && mz.abs() < 1e-9);
    }

    #[test]
    fn compression_balances_a_vertical_spring_by_the_lever_ratio() {
        // Pivot at 0, spring vertical at x = 0.3, wheel at x = 0.4: C = share * 0.4 / 0.3.
        let c = spring_compression(
            300.0,
            Vector3::new(0.4, 0.0, 0.0),
            Vector3::zeros(),
            Vector3::z(),
            Vector3::new(0.3, 0.0, 0.0),
            Vector3::new(0.3, 0.5, 0.0),
        );
        assert!((c - 400.0).abs() < 1e-9);
    }
}
