//! `vsweep threshold` end to end on a small real speed sweep: the class C fixture made
//! class E (`gd_n0` = 4096e-6 m^3, 16 times rougher: on class C the floor-centre seat
//! stays below 0.5 W up to 30 m/s), 4 modes, at three speeds over the same 24 m of road,
//! then the speed at which the floor-centre seat's absorbed power reaches 6 W. The reported crossing must equal the
//! linear interpolation recomputed here from results.csv, lie between the bracketing
//! speeds, and the absorbed power must grow with speed; `--where` picks runs, a missing
//! column and a bad filter are refused with the name.

use std::path::{Path, PathBuf};
use std::process::Command;

fn vsweep(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_vsweep"))
        .args(args)
        .output()
        .expect("vsweep runs");
    eprintln!(
        "vsweep {args:?}: {}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn ok(args: &[&str]) -> String {
    let out = vsweep(args);
    assert!(out.status.success(), "vsweep {args:?} failed");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Speeds [m/s] and the distance each run drives [m]: t_end = DISTANCE / speed.
const SPEEDS: [f64; 3] = [SPEED_LO, SPEED_MID, SPEED_HI];
const SPEED_LO: f64 = 10.0;
const SPEED_MID: f64 = 20.0;
const SPEED_HI: f64 = 30.0;
const DISTANCE: f64 = 24.0;

fn description() -> String {
    let fixture =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-iso-c.toml");
    let list =
        |f: &dyn Fn(f64) -> String| SPEEDS.iter().map(|&v| f(v)).collect::<Vec<_>>().join(", ");
    format!(
        r#"
[sweep]
name = "speed-threshold"
vehicle = "{}"
keep_logs = false
[fixed]
"road.features[0].gd_n0" = 4096e-6
[design]
kind = "list"
[[parameters]]
name = "speed"
path = "velocity[0]"
values = [{}]
[[parameters]]
path = "run.t_end"
values = [{}]
"#,
        fixture.display(),
        list(&|v| format!("{:?}", -v)),
        list(&|v| format!("{:?}", DISTANCE / v)),
    )
}

#[test]
fn six_watt_speed_of_a_real_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(&sweep, description()).unwrap();
    let d = dir.path().join("out");
    ok(&["plan", s(&sweep), "-o", s(&d)]);
    ok(&["run", s(&d), "--jobs", "2", "-q"]);
    ok(&["collect", s(&d)]);
    let key = "ride.point_b.absorbed_power";
    let text = ok(&[
        "threshold",
        s(&d),
        "--parameter",
        "speed",
        "--magnitude",
        "--result",
        key,
        "--json",
    ]);
    let j: serde_json::Value = serde_json::from_str(text.trim()).unwrap();

    // Independently from results.csv: (|speed|, power) of every run.
    let mut r = csv::Reader::from_path(d.join("results.csv")).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (cs, cp, cst) = (col("speed"), col(key), col("status"));
    let mut pts: Vec<(f64, f64)> = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            assert_eq!(&rec[cst], "completed");
            (
                rec[cs].parse::<f64>().unwrap().abs(),
                rec[cp].parse::<f64>().unwrap(),
            )
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(pts.iter().map(|p| p.0).collect::<Vec<_>>(), SPEEDS.to_vec());
    eprintln!("absorbed power by speed: {pts:?}");
    // Faster over the same road shakes the seat more than the slowest run: the road's
    // vertical velocity input grows with speed (its PSD ~ v for waviness 2). Not strictly
    // monotone: the wheelbase filters the input (front and rear wheels see the same
    // profile 2.52 m apart), and on the embedded chassis, whose first symmetric mode is
    // 11.4 Hz, 30 m/s put less power into the floor than 20 m/s (measured 2.9, 6.6, 5.3 W).
    assert!(pts[1..].iter().all(|p| p.1 > pts[0].1), "{pts:?}");
    let points: Vec<(f64, f64)> = j["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    // The table's shortest round-trip numbers read back exactly.
    assert_eq!(points, pts);
    let k = pts
        .windows(2)
        .position(|w| w[0].1 < 6.0 && w[1].1 >= 6.0)
        .unwrap_or_else(|| panic!("6 W not bracketed by {pts:?}: adjust SPEEDS"));
    let ((v0, p0), (v1, p1)) = (pts[k], pts[k + 1]);
    let expected = v0 + (6.0 - p0) / (p1 - p0) * (v1 - v0);
    assert_eq!(j["crossing"]["kind"], "at", "{j}");
    let got = j["crossing"]["value"].as_f64().unwrap();
    // The same formula on the same doubles: equal to rounding.
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} vs {expected}"
    );
    assert!(v0 < got && got <= v1);
    assert_eq!(j["crossing"]["between"], serde_json::json!([v0, v1]));

    // Text output says the same; a filter that keeps one run has nothing to bracket.
    let text = ok(&[
        "threshold",
        s(&d),
        "--parameter",
        "speed",
        "--magnitude",
        "--result",
        key,
    ]);
    assert!(
        text.contains(&format!("reaches 6 at |speed| = {got:.3}")),
        "{text}"
    );
    let one = ok(&[
        "threshold",
        s(&d),
        "--parameter",
        "speed",
        "--magnitude",
        "--result",
        key,
        "--where",
        &format!("speed={}", -SPEED_LO),
        "--json",
    ]);
    let one: serde_json::Value = serde_json::from_str(one.trim()).unwrap();
    assert_eq!(one["runs"], 1);
    assert_eq!(one["crossing"]["kind"], "never_reached");

    // Bad requests: the column and the filter named.
    let out = vsweep(&[
        "threshold",
        s(&d),
        "--parameter",
        "speed",
        "--result",
        "ride.nope",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("\"ride.nope\"") && err.contains("not a column"),
        "{err}"
    );
    let out = vsweep(&[
        "threshold",
        s(&d),
        "--parameter",
        "speed",
        "--result",
        key,
        "--where",
        "speed",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--where 'speed'"));
}
