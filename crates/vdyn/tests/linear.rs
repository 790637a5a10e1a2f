//! `vdyn --linear` end to end (docs/linear-analysis.md): the mode table with named
//! motions, the seat FRF tables and the FRF-based ride estimate over the iso-c fixture's
//! class C road, and the Adams formulas' step limits by order, each equal to the
//! library's numbers; a vehicle without seat points says
//! so; and the run's summary prints the estimate beside the time-domain `a_w`.

use std::path::Path;
use std::process::Command;

fn vdyn(dir: &Path, args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_vdyn"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("vdyn runs");
    eprintln!(
        "vdyn {args:?}: {}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn setup() -> (tempfile::TempDir, flexvd_files::ModesFile) {
    let dir = tempfile::tempdir().unwrap();
    let p = flexvd_fem::prepare(&flexvd_fem::Chassis::dune_buggy(), &Default::default()).unwrap();
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    p.file
        .write(&dir.path().join("out/dune-buggy.modes"))
        .unwrap();
    (dir, p.file)
}

fn iso_c() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-iso-c.toml")
}

#[test]
fn linear_prints_modes_seat_frfs_and_the_ride_estimate() {
    use flexvd_vehicle::linear::analyze;
    use flexvd_vehicle::linear_ride::{POINTS_PER_DECADE, RoadSpectrum, ride_estimate};
    let (dir, modes) = setup();
    let fixture = iso_c();
    let out = vdyn(
        dir.path(),
        &["--vehicle", fixture.to_str().unwrap(), "--linear"],
    );
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    for word in [
        "14 independent coordinates",
        "neutral: fore-aft",
        "neutral: lateral",
        "neutral: yaw",
        " bounce ",
        " pitch ",
        " roll ",
        "wheel hop front_",
        "wheel hop rear_",
        "chassis mode 1",
        "seat 'point_b'",
        "seat 'point_a'",
        "FRF-based ride estimate",
    ] {
        assert!(stdout.contains(word), "no '{word}' in\n{stdout}");
    }
    // No run: no log written.
    assert!(!dir.path().join("out/dune-buggy-iso-c.mcap").exists());
    // The printed figures are the library's.
    let desc = flexvd_vehicle::vehicle::load_file(&fixture).unwrap();
    let v = flexvd_vehicle::vehicle::build(
        &desc,
        &modes,
        flexvd_vehicle::vehicle::ChassisModel::Flexible { modes: None },
    )
    .unwrap();
    let a = analyze(&v).unwrap();
    let bounce = a.modes.iter().find(|m| m.name == "bounce").unwrap();
    let line = format!(
        "{:9.3}  {:7.3}  bounce",
        bounce.mode.natural_frequency, bounce.mode.damping_ratio
    );
    assert!(stdout.contains(&line), "no '{line}'");
    let h = a.seat_acceleration_frf(0, 1, 8.0).unwrap();
    let cell = format!("{:.3}/{:.0}", h.norm(), h.arg().to_degrees());
    assert!(stdout.contains(&cell), "no FRF cell '{cell}'");
    // The step limits by order: the library's, and at order 3 (where the quiet road's
    // steps sit) set by the fastest mode, the rear wheel hop.
    let modes: Vec<(f64, f64)> = a
        .modes
        .iter()
        .map(|m| (m.mode.natural_frequency, m.mode.damping_ratio))
        .collect();
    let lim = flexvd_mbd::integrator::stability::step_limits(&modes).unwrap();
    let row: String = lim
        .iter()
        .map(|(h, _)| format!(" {:>6.2}", h * 1e3))
        .collect();
    assert!(
        stdout.contains(&format!("{:>9}{row}", "h [ms]")),
        "no step-limit row '{row}'"
    );
    let fastest = (0..a.modes.len())
        .max_by(|&i, &j| {
            let f = |k: usize| a.modes[k].mode.natural_frequency;
            f(i).total_cmp(&f(j))
        })
        .unwrap();
    assert_eq!(lim[2].1, fastest);
    assert!(a.modes[fastest].name.starts_with("wheel hop rear_"));
    assert!(stdout.contains(&format!(
        "the {:.3} Hz mode ({}",
        a.modes[fastest].mode.natural_frequency, a.modes[fastest].name
    )));
    let road = RoadSpectrum::of_vehicle(&v).unwrap();
    for e in ride_estimate(&a, &v, &road, desc.velocity[0], POINTS_PER_DECADE).unwrap() {
        let line = format!("{:<12} a_w z {:.3} m/s^2 (Wk)", e.seat, e.a_w);
        assert!(stdout.contains(&line), "no '{line}'");
    }
}

#[test]
fn linear_without_seat_points_says_so() {
    let (dir, _) = setup();
    // The embedded paper vehicle has no seat points and a bump road.
    let out = vdyn(dir.path(), &["--linear"]);
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(" bounce "), "{stdout}");
    assert!(stdout.contains("no seat points"), "{stdout}");
}

#[test]
fn the_run_summary_prints_the_estimate_beside_the_time_domain_figure() {
    let (dir, _) = setup();
    let fixture = iso_c();
    let out = vdyn(
        dir.path(),
        &[
            "--vehicle",
            fixture.to_str().unwrap(),
            "--t-end",
            "2",
            "-o",
            "r.mcap",
            "--summary-json",
            "r.json",
        ],
    );
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("point_b      linear FRF estimate from the road PSD: a_w z"),
        "{stderr}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let r = &s["results"];
    let lin = r["ride.point_b.aw_z_linear"].as_f64().unwrap();
    let run = r["ride.point_b.aw_z"].as_f64().unwrap();
    // Same figure, two methods; over 1.1 s of window only loosely equal (the 20 s
    // comparison is flexvd-vehicle's linear_analysis test): a factor 2 catches a unit or
    // weighting slip.
    assert!(lin > 0.5 * run && lin < 2.0 * run, "{lin} vs {run}");
}
