//! The static correctness test of issue 11: the dune-buggy chassis under the static joint
//! and spring forces of the vehicle at rest, with inertia relief. Stresses recovered from
//! (a) the paper's 4 free-free modes and (b) free-free plus attachment modes at the joint
//! and spring nodes, against the full finite element static solution of the same free,
//! inertia-relieved problem. (b) must reproduce it; (a) shows the truncation error.

use faer::Mat;
use flexvd_fem::assembly::rigid_modes;
use flexvd_fem::attachment::inertia_relief_solve;
use flexvd_fem::stress_modes::element_max_von_mises;
use flexvd_fem::{Chassis, PrepSettings, Prepared, prepare};
use flexvd_stress::StressRecovery;
use flexvd_vehicle::vehicle::statics::chassis_rest_loads;
use nalgebra::Vector3;
use std::path::Path;

const LOAD_SETS: [&str; 8] = [
    "pivot_front_left",
    "pivot_front_right",
    "pivot_rear_left",
    "pivot_rear_right",
    "spring_front_left",
    "spring_front_right",
    "spring_rear_left",
    "spring_rear_right",
];

/// The vehicle's at-rest loads on the chassis (flexvd_vehicle::vehicle::statics), as a
/// one-column matrix; checked here: they balance (sum = chassis weight upward) and carry
/// no moment along any hinge axis.
fn static_loads(prep: &Prepared) -> Mat<f64> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-vehicle.toml");
    let desc = flexvd_vehicle::vehicle::load_file(&root).unwrap();
    let mesh = &prep.chassis.mesh;
    let origin = Vector3::from(prep.file.body_origin);
    let mass = prep.file.invariants.mass;
    let v = chassis_rest_loads(&desc, mesh, origin, mass).unwrap();
    let weight = mass * Vector3::from(desc.gravity).norm();
    let sum_y: f64 = (0..mesh.nodes.len()).map(|i| v[6 * i + 1]).sum();
    // Exact statics: equal to round-off of a few products of O(1e4) N values.
    assert!(
        (sum_y - weight).abs() < 1e-9 * weight,
        "{sum_y} vs {weight}"
    );
    for w in &desc.wheels {
        let pn = mesh.node_set(&w.pivot).unwrap().nodes[0];
        let m = Vector3::new(v[6 * pn + 3], v[6 * pn + 4], v[6 * pn + 5]);
        let axis = Vector3::from(w.axis).normalize();
        assert!(m.dot(&axis).abs() < 1e-9 * m.norm().max(1.0));
    }
    Mat::from_fn(mesh.dof(), 1, |i, _| v[i])
}

fn element_von_mises(mesh: &flexvd_files::Mesh, u: impl Fn(usize) -> f64 + Copy) -> Vec<f64> {
    element_max_von_mises(mesh, u).unwrap()
}

fn modal_von_mises(prep: &Prepared, modes: usize, f: &Mat<f64>) -> Vec<f64> {
    let b = prep.basis.subcols(0, modes);
    let bf = b.transpose() * f;
    let p: Vec<f64> = (0..modes)
        .map(|a| bf[(a, 0)] / (2.0 * std::f64::consts::PI * prep.file.frequencies_hz[a]).powi(2))
        .collect();
    let rec = StressRecovery::new(&prep.file, modes).unwrap();
    let mut scratch = Vec::new();
    (0..rec.n_elements())
        .map(|e| rec.element_max(e, &p, &mut scratch).0)
        .collect()
}

#[test]
fn static_stresses_converge_to_the_full_solution_only_with_attachment_modes() {
    let ch = Chassis::dune_buggy();
    let prep = prepare(
        &ch,
        &PrepSettings {
            attachment_sets: LOAD_SETS.map(String::from).to_vec(),
            ..Default::default()
        },
    )
    .unwrap();
    let mesh = &prep.chassis.mesh;
    let f = static_loads(&prep);
    let rigid = rigid_modes(mesh, Vector3::from(prep.file.body_origin));
    let u = inertia_relief_solve(&prep.k, &prep.m.to_sparse(), &rigid, &f).unwrap();
    let exact = element_von_mises(mesh, |i| u[(i, 0)]);
    let peak = exact.iter().copied().fold(0.0, f64::max);
    let hot = exact.iter().position(|&v| v == peak).unwrap();
    let err = |vm: &[f64]| {
        vm.iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / peak
    };
    let four = modal_von_mises(&prep, 4, &f);
    let enriched = modal_von_mises(&prep, prep.file.frequencies_hz.len(), &f);
    let (e4, eb) = (err(&four), err(&enriched));
    eprintln!(
        "static stresses: peak {:.2} MPa (element id {}); 4 free-free modes: {:.2} MPa there, max error {:.1} % of peak; free-free + {} attachment: {:.4} MPa, max error {:.2e}",
        peak * 1e-6,
        mesh.elements[hot].id,
        four[hot] * 1e-6,
        100.0 * e4,
        prep.file.frequencies_hz.len() - 4,
        enriched[hot] * 1e-6,
        eb
    );
    // (b): the exact static response lies in the enriched basis: agreement to the round-off
    // of two sparse solves and the modal projection (1e-7 of the peak stress).
    assert!(eb < 1e-7, "enriched basis error {eb:e}");
    // (a): four free-free modes miss the local deformation at the load points: an error of
    // a large part of the peak stress (docs/theory.md sec. 9).
    assert!(e4 > 0.2, "free-free truncation error only {e4}");
    // Sanity: the static stresses of a 989 kg buggy at rest are megapascals, not zero.
    assert!(peak > 1e6 && peak < 300e6, "peak {peak}");
}
