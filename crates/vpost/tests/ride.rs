//! `vpost --ride` end to end: fe-prep and vdyn over the ISO 8608 class C fixture (3 s),
//! then vpost writes one PNG per seat whose figures equal vdyn's `--summary-json` (the
//! same signal read back from the log, the same window); a log without seat points is
//! refused with a message.

use std::path::{Path, PathBuf};

mod common;
use common::{run, sibling};

#[test]
fn ride_plots_per_seat_with_the_summarys_figures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(run(d, &sibling("fe-prep"), &["-q"]).status.success());
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-iso-c.toml");
    let out = run(
        d,
        &sibling("vdyn"),
        &[
            "-q",
            "--vehicle",
            fixture.to_str().unwrap(),
            "--t-end",
            "3",
            "-o",
            "r.mcap",
            "--summary-json",
            "r.json",
        ],
    );
    assert!(out.status.success());
    let vpost = PathBuf::from(env!("CARGO_BIN_EXE_vpost"));
    let out = run(d, &vpost, &["--log", "r.mcap", "--ride", "-o", "fig"]);
    assert!(out.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("r.json")).unwrap()).unwrap();
    let log = flexvd_post::run_log::RunLog::read(&d.join("r.mcap"), false).unwrap();
    let reports = flexvd_post::ride::seat_reports(&log).unwrap();
    assert_eq!(reports.len(), 2);
    for r in &reports {
        let png = d.join(format!("fig/ride-{}.png", r.record.name));
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (1280, 720));
        // Something is drawn: a good share of non-white pixels (axes, two curves).
        let inked = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(inked > 20_000, "{}: {inked} inked pixels", png.display());
        // The same samples through the same code as vdyn's summary, and both files
        // carry the written bits (the protobuf log; the summary's JSON parsed with
        // serde_json's float_roundtrip): equal figures exactly.
        let check = |k: &str, v: f64| {
            let s = summary["results"][format!("ride.{}.{k}", r.record.name)]
                .as_f64()
                .unwrap();
            assert!(s == v, "{k}: summary {s}, vpost {v}");
        };
        check("aw_z", r.ride.axes[2].rms);
        check("aw_x", r.ride.axes[0].rms);
        check("vdv_z", r.ride.axes[2].vdv);
        check("absorbed_power", r.ride.absorbed_power);
        check("a_v", r.ride.a_v);
        // The plotted weighted series is the weighted signal over the whole run.
        let weighted = &r.figure.panels[0].series[1];
        assert_eq!(weighted.t.len(), log.t.len());
    }

    // The paper vehicle has no seat points: a message, exit 1, no panic.
    assert!(
        run(
            d,
            &sibling("vdyn"),
            &["-q", "--t-end", "0.2", "-o", "p.mcap"]
        )
        .status
        .success()
    );
    let out = run(d, &vpost, &["--log", "p.mcap", "--ride", "-o", "fig2"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no seat_points"));
}
