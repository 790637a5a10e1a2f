//! The calibrated dune-buggy fixture meets every target of issue 2 as fe-prep computes it.

use flexvd_fem::{Chassis, Method, PrepSettings, prepare};

const PAPER_HZ: [f64; 4] = [4.57, 6.03, 7.36, 11.19];

#[test]
fn fixture_meets_the_paper_targets() {
    let ch = Chassis::dune_buggy();
    assert_eq!(ch.mesh.nodes.len(), 51);
    assert_eq!(ch.mesh.elements.len(), 91);
    assert_eq!(ch.mesh.dof(), 306);
    let p = prepare(&ch, &PrepSettings::default()).unwrap();
    let mp = &p.file.mass_properties;
    // Targets and tolerances are the issue's.
    assert!((mp.mass / 989.0 - 1.0).abs() < 0.005, "mass {}", mp.mass);
    let c = mp.center_of_mass;
    let want = [1.4529, 0.3687, -0.756];
    for k in 0..3 {
        assert!((c[k] - want[k]).abs() < 0.005, "CoM {c:?}");
    }
    let i = mp.inertia_cm;
    for (k, w) in [375.0, 1405.0, 1115.0].iter().enumerate() {
        assert!((i[k][k] / w - 1.0).abs() < 0.03, "I[{k}] = {}", i[k][k]);
    }
    for (r, c) in [(0, 1), (0, 2), (1, 2)] {
        assert!(
            i[r][c].abs() < 0.02 * 375.0,
            "product I[{r}{c}] = {}",
            i[r][c]
        );
    }
    for (f, w) in p.file.frequencies_hz.iter().zip(PAPER_HZ) {
        assert!((f / w - 1.0).abs() < 0.03, "frequency {f} vs {w}");
    }
    for name in [
        "pivot_front_left",
        "pivot_front_right",
        "pivot_rear_left",
        "pivot_rear_right",
        "spring_front_left",
        "spring_front_right",
        "spring_rear_left",
        "spring_rear_right",
        "point_a",
        "point_b",
    ] {
        assert_eq!(
            ch.mesh.node_set(name).map(|s| s.nodes.len()),
            Some(1),
            "node set {name}"
        );
    }
    // Geometry inside the paper's envelope (3.7 x 1.45 x 1.93 m).
    let ext = |k: usize| {
        let v: Vec<f64> = ch.mesh.nodes.iter().map(|n| n.position[k]).collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        ext(0) <= 3.7 + 1e-9 && ext(1) <= 1.45 && ext(2) <= 1.93,
        "envelope {} {} {}",
        ext(0),
        ext(1),
        ext(2)
    );
}

#[test]
fn dense_and_sparse_agree_on_a_refined_chassis() {
    // refine 3: 233 nodes, 1398 DOF, small enough for dense.
    let ch = Chassis::dune_buggy();
    let d = prepare(
        &ch,
        &PrepSettings {
            modes: 8,
            refine: 3,
            method: Method::Dense,
            ..Default::default()
        },
    )
    .unwrap();
    let s = prepare(
        &ch,
        &PrepSettings {
            modes: 8,
            refine: 3,
            method: Method::Sparse,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(d.file.mesh.dof(), 1398);
    for (a, b) in d.file.frequencies_hz.iter().zip(&s.file.frequencies_hz) {
        assert!((a / b - 1.0).abs() < 1e-9, "dense {a} sparse {b}");
    }
    for r in d
        .file
        .diagnostics
        .eigen_residuals
        .iter()
        .chain(&s.file.diagnostics.eigen_residuals)
    {
        // Attainable: round-off in K x on this mesh is ~100 eps ||K|| / lambda ~ 1e-8 for the
        // 8th mode (the stiff short pivot brackets set ||K||); 1e-7 leaves a decade.
        assert!(*r < 1e-7, "residual {r:e}");
    }
    // Same mode shapes up to sign convention (largest entry positive in both): compare
    // |b_d . M b_s| = 1 for well-separated modes.
    let md = d.m.to_dense();
    let overlap = d.eigen.vectors.transpose() * &md * &s.eigen.vectors;
    for a in 0..8 {
        assert!(
            (overlap[(a, a)].abs() - 1.0).abs() < 1e-6,
            "mode {a} overlap {}",
            overlap[(a, a)]
        );
    }
}

#[test]
fn low_frequencies_converge_as_the_mesh_is_refined() {
    let ch = Chassis::dune_buggy();
    let f: Vec<Vec<f64>> = [1, 2, 4]
        .iter()
        .map(|&k| {
            prepare(
                &ch,
                &PrepSettings {
                    modes: 4,
                    refine: k,
                    ..Default::default()
                },
            )
            .unwrap()
            .file
            .frequencies_hz
        })
        .collect();
    for m in 0..4 {
        let d1 = (f[1][m] - f[0][m]).abs();
        let d2 = (f[2][m] - f[1][m]).abs();
        // Consistent-mass Hermite elements converge from above, at ~h^4: successive
        // changes must shrink by well over 2x (and frequencies fall).
        assert!(
            d2 < d1 / 4.0 + 1e-9,
            "mode {m}: {:?}",
            f.iter().map(|v| v[m]).collect::<Vec<_>>()
        );
        assert!(f[2][m] <= f[0][m] + 1e-9);
    }
}

#[test]
fn sparse_path_matches_dense_for_4_and_50_modes_on_the_paper_chassis() {
    // Regression: the chassis has three modes within 4 % near 11 Hz; an early version of
    // the block Lanczos stalled on that cluster with 4 modes and on 20+ modes.
    let ch = Chassis::dune_buggy();
    for modes in [4, 50] {
        let d = prepare(
            &ch,
            &PrepSettings {
                modes,
                method: Method::Dense,
                ..Default::default()
            },
        )
        .unwrap();
        let s = prepare(
            &ch,
            &PrepSettings {
                modes,
                method: Method::Sparse,
                ..Default::default()
            },
        )
        .unwrap();
        for (a, b) in d.file.frequencies_hz.iter().zip(&s.file.frequencies_hz) {
            // Both paths accept backward errors near 1e-14: eigenvalues agree to ~1e-10.
            assert!(
                (a / b - 1.0).abs() < 1e-8,
                "{modes} modes: dense {a} sparse {b}"
            );
        }
        for e in d
            .file
            .diagnostics
            .eigen_backward_errors
            .iter()
            .chain(&s.file.diagnostics.eigen_backward_errors)
        {
            // Normwise backward error of an accurate solver: a few hundred eps at most.
            assert!(*e < 1e-12, "{modes} modes: backward error {e:e}");
        }
    }
}

/// The numbers README and docs report for the fixture, pinned to the precision they are
/// reported with (the test above checks the paper's targets, with the looser
/// tolerances): a changed element, section or mass item moves them.
#[test]
fn fixture_numbers_are_pinned_to_their_reported_precision() {
    let p = prepare(&Chassis::dune_buggy(), &PrepSettings::default()).unwrap();
    // Reported as 4.535 / 6.048 / 7.558 / 11.172 Hz: within half a unit of the last digit.
    for (f, w) in p
        .file
        .frequencies_hz
        .iter()
        .zip([4.535, 6.048, 7.558, 11.172])
    {
        assert!((f - w).abs() < 5e-4, "frequency {f} Hz, reported {w}");
    }
    let mp = &p.file.mass_properties;
    // Mass, centre of mass and inertia are calibrated to the paper's values (chassis-design
    // meets them to ~1e-11 relative); 1e-6 relative is round-off room for summation order,
    // far below what any change of the fixture's 4+ significant input digits moves.
    assert!((mp.mass - 989.0).abs() < 989.0 * 1e-6, "mass {}", mp.mass);
    for (k, w) in [1.4529, 0.3687, -0.756].into_iter().enumerate() {
        assert!(
            (mp.center_of_mass[k] - w).abs() < 1e-6,
            "CoM {:?}",
            mp.center_of_mass
        );
    }
    let i = mp.inertia_cm;
    for (k, w) in [375.0, 1405.0, 1115.0].into_iter().enumerate() {
        assert!((i[k][k] - w).abs() < w * 1e-6, "I[{k}{k}] = {}", i[k][k]);
    }
    for (r, c) in [(0, 1), (0, 2), (1, 2)] {
        assert!(
            i[r][c].abs() < 1375.0 * 1e-6,
            "product I[{r}{c}] = {}",
            i[r][c]
        );
    }
}
