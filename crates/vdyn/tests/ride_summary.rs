//! vdyn's seat ride figures (docs/ride.md): over an ISO 8608 road the printed summary and
//! `--summary-json` carry them per seat point, and they equal flexvd-ride applied to the
//! `/chassis_points` accelerations read back from the log (seat axes x = X, y = Z,
//! z = Y; the window after the lead-in, computed here by hand from the fixture).

use flexvd_ride::seat::seat_ride;
use std::path::Path;
use std::process::Command;

fn vdyn(dir: &Path, args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_vdyn"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("vdyn runs");
    eprintln!(
        "vdyn {args:?} in {}: {}\nstderr: {}",
        dir.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn seat_figures_in_the_summary_equal_flexvd_ride_on_the_logged_signal() {
    let dir = tempfile::tempdir().unwrap();
    let p = flexvd_fem::prepare(&flexvd_fem::Chassis::dune_buggy(), &Default::default()).unwrap();
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    p.file
        .write(&dir.path().join("out/dune-buggy.modes"))
        .unwrap();
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-iso-c.toml");
    let fixture = fixture.to_str().unwrap();
    let out = vdyn(
        dir.path(),
        &[
            "--vehicle",
            fixture,
            "--t-end",
            "3",
            "-o",
            "r.mcap",
            "--summary-json",
            "r.json",
        ],
    );
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("seat ride"), "{stderr}");
    assert!(stderr.contains("point_b") && stderr.contains("absorbed power"));

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).unwrap()).unwrap();
    let r = &s["results"];
    // The window by hand: the road starts at X = -1.0078 toward -X with a 5 m lead-in;
    // the rear wheels (X = 2.514) are last to leave it, at (5 + 2.514 + 1.0078) / 10 s.
    let t0 = (5.0 + 2.514 + 1.0078) / 10.0;
    assert!((r["ride.window_start"].as_f64().unwrap() - t0).abs() < 1e-12);
    assert_eq!(r["ride.window_end"].as_f64().unwrap(), 3.0);
    let fs = 200.0;
    let i0 = (t0 * fs).ceil() as usize;

    let log = flexvd_vehicle::log::read_log(&dir.path().join("r.mcap")).unwrap();
    let msgs = &log.messages["/chassis_points"];
    let n = msgs.len();
    assert_eq!(n, 601);
    for (k, seat) in ["point_b", "point_a"].iter().enumerate() {
        let comp = |c: usize| -> Vec<f64> {
            msgs.iter()
                .map(|m| {
                    assert_eq!(m["points"][k]["name"], *seat);
                    m["points"][k]["acceleration"][c].as_f64().unwrap()
                })
                .collect()
        };
        let (x, y, z) = (comp(0), comp(2), comp(1));
        let f = seat_ride([&x, &y, &z], fs, (i0, n)).unwrap();
        let got = |key: &str| r[format!("ride.{seat}.{key}")].as_f64().unwrap();
        // The same samples through the same code, and the log and the summary carry
        // the written bits (protobuf; serde_json's float_roundtrip for the summary):
        // equal exactly.
        let close =
            |a: f64, b: f64, what: &str| assert!(a == b, "{seat} {what}: summary {a} vs log {b}");
        for (axis, m) in ["x", "y", "z"].iter().zip(&f.axes) {
            close(got(&format!("aw_{axis}")), m.rms, "aw");
            close(got(&format!("mtvv_{axis}")), m.mtvv, "mtvv");
            close(got(&format!("vdv_{axis}")), m.vdv, "vdv");
            close(got(&format!("crest_{axis}")), m.crest_factor, "crest");
        }
        close(got("a_v"), f.a_v, "a_v");
        close(got("a_v_health"), f.a_v_health, "a_v_health");
        close(got("absorbed_power"), f.absorbed_power, "absorbed power");
        // A rough road shakes the seat: vertical dominates, the figures are not zero.
        assert!(
            f.axes[2].rms > 0.05 && f.axes[2].rms > f.axes[1].rms,
            "{f:?}"
        );
        assert!(f.absorbed_power > 0.0);
    }
}
