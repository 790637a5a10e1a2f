//! The committed fixture is what the committed design calibrates to (issue 2: "the
//! calibration must be reproducible").

use chassis_design::{Design, calibrate, compare_fixture};
use std::path::Path;

/// Calibrates `design` and checks the result against `fixture` (both relative to the
/// repository root).
fn reproduces(design: &str, fixture: &str) -> chassis_design::Calibrated {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let design = Design::from_file(&root.join(design)).unwrap();
    let cal = calibrate(&design, &mut |_| {}).unwrap();
    let text = std::fs::read_to_string(root.join(fixture)).unwrap();
    // 1e-8: the fixture prints 9 decimals and the (sequential) search is deterministic.
    compare_fixture(&design, &cal.params, &text, 1e-8).unwrap();
    // And the calibration met its own frequency bar (3 %, the issue's).
    for (f, t) in cal.frequencies.iter().zip(&design.targets.frequencies_hz) {
        assert!((f / t - 1.0).abs() < 0.03, "{f} vs {t}");
    }
    cal
}

/// The embedded chassis (issue 15's credible redesign): reproduced, four frequencies within 3 %, and at most
/// 50 MPa at rest by the full static solution (47.4 MPa when calibrated).
#[test]
fn embedded_fixture_is_reproduced_by_the_calibration_and_meets_the_stress_limit() {
    let cal = reproduces(
        "fixtures/design/dune-buggy-design.toml",
        "fixtures/dune-buggy-chassis.toml",
    );
    let peak = cal.rest_peak.expect("the design has a [stress] section");
    assert!(peak <= 50e6, "peak at rest {:.1} MPa", peak * 1e-6);
    // Tube sizes inside the bounds the design states (the logistic map keeps them there).
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let design = Design::from_file(&root.join("fixtures/design/dune-buggy-design.toml")).unwrap();
    for (i, f) in design.family.iter().enumerate() {
        let (d, t) = (cal.params.diameters[i], cal.params.walls[i]);
        assert!(
            f.min_diameter.is_some_and(|lo| d >= lo) && f.max_diameter.is_some_and(|hi| d <= hi),
            "{} D = {d}",
            f.name
        );
        assert!(
            f.min_wall.is_some_and(|lo| t >= lo) && f.max_wall.is_some_and(|hi| t <= hi),
            "{} t = {t}",
            f.name
        );
    }
}

/// The thin-tube reconstruction, kept for comparison, is still what its design gives.
#[test]
fn thin_tube_fixture_is_reproduced_by_the_calibration() {
    reproduces(
        "fixtures/design/dune-buggy-design-thin.toml",
        "fixtures/dune-buggy-chassis-thin.toml",
    );
}

#[test]
fn mass_solve_meets_the_mass_targets_exactly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for name in ["dune-buggy-design.toml", "dune-buggy-design-thin.toml"] {
        mass_solve_meets_the_targets(&root.join("fixtures/design").join(name));
    }
}

fn mass_solve_meets_the_targets(path: &Path) {
    let design = Design::from_file(path).unwrap();
    let nom = design.nominal();
    let masses = design
        .solve_masses(&nom.diameters, &nom.aspects, &nom.walls)
        .unwrap();
    let p = chassis_design::Params {
        diameters: nom.diameters,
        aspects: nom.aspects,
        walls: nom.walls,
        masses,
    };
    let mp = flexvd_fem::massprops::mass_properties(&design.chassis(&p).unwrap().mesh);
    // The seven mass equations are solved to round-off; the chassis text prints masses with
    // 9 decimals (34 lumps: < 1e-7 kg in all), so 1e-6 relative bounds what is left.
    assert!((mp.mass - 989.0).abs() < 1e-6 * 989.0, "{}", mp.mass);
    for (c, w) in mp.center_of_mass.iter().zip([1.4529, 0.3687, -0.756]) {
        assert!((c - w).abs() < 1e-6, "{c}");
    }
    for (k, w) in [375.0, 1405.0, 1115.0].iter().enumerate() {
        assert!(
            (mp.inertia_cm[k][k] - w).abs() < 1e-6 * w,
            "{}",
            mp.inertia_cm[k][k]
        );
    }
    assert!(mp.inertia_cm[0][1].abs() < 1e-5);
}

/// The stress objective works and costs frequency accuracy on the thin-tube topology
/// (issue 15, docs/chassis-design.md "Stress objective"): asking for at most 150 MPa at rest, the
/// search brings the at-rest peak (full static FE solution) from 293 MPa to below the
/// limit, and the frequency error it has to accept for that grows past the 3 % bar.
#[test]
fn a_stress_limit_lowers_the_rest_peak_at_a_price_in_frequency() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut design =
        Design::from_file(&root.join("fixtures/design/dune-buggy-design-thin.toml")).unwrap();
    let vehicle = root.join("fixtures/dune-buggy-vehicle.toml");
    design.vehicle = Some(
        flexvd_vehicle::vehicle::parse(&std::fs::read_to_string(&vehicle).unwrap(), "vehicle")
            .unwrap(),
    );
    design.stress = Some(chassis_design::StressTarget {
        vehicle: vehicle.display().to_string(),
        rest_limit_mpa: 150.0,
        weight: 1.0,
        soft_max_power: 16,
    });
    let cal = calibrate(&design, &mut |_| {}).unwrap();
    let peak = cal.rest_peak.unwrap();
    // The soft maximum the search drives to the limit overestimates the peak, so the peak
    // ends below the limit (138.5 MPa when this was written).
    assert!(peak < 150e6 && peak > 100e6, "peak {peak}");
    let worst = cal
        .frequencies
        .iter()
        .zip(&design.targets.frequencies_hz)
        .map(|(a, b)| (a / b - 1.0).abs())
        .fold(0.0, f64::max);
    // Today's topology cannot hold both: the frequencies miss by more than the 3 % the
    // stress-free calibration meets (8.8 % when written).
    assert!(worst > 0.03 && worst < 0.2, "worst frequency error {worst}");
    // And the peak is the full static solution's: re-evaluated independently here.
    let (_, vm) = design.evaluate(&cal.params, 4, true).unwrap();
    let again = vm.unwrap().into_iter().fold(0.0, f64::max);
    assert_eq!(again, peak);
}
