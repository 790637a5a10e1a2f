//! `fe-prep --attachment-modes` and `vpost --stress` end to end, as the real executables
//! (issue 11): the enriched basis, the hot-spot and fatigue outputs, and the mode-acceleration
//! recovery of a 4-mode run against the mode-displacement recovery of the same vehicle run
//! with all 52 modes (4 free-free + 48 attachment), at rest and over a bump.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn exe(name: &str) -> PathBuf {
    // fe-prep and vdyn are built beside vpost by `cargo test --workspace`.
    let p = PathBuf::from(env!("CARGO_BIN_EXE_vpost"))
        .parent()
        .unwrap()
        .join(name);
    assert!(
        p.exists(),
        "{} missing: run cargo test --workspace",
        p.display()
    );
    p
}

fn run(dir: &Path, name: &str, args: &[&str]) -> Output {
    let out = Command::new(exe(name))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("executable starts");
    println!(
        "$ {name} {}\nstatus {}\n--- stdout\n{}\n--- stderr\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn ok(dir: &Path, name: &str, args: &[&str]) -> String {
    let out = run(dir, name, args);
    assert!(out.status.success(), "{name} {args:?} failed");
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

/// The enriched modes file and the runs: the paper vehicle with its bump 1.1 m ahead (hit at
/// 0.5 s), 1.2 s, with 4 and with 52 modes; and 0.02 s at rest with each.
fn fixture() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let fe = ok(
            &dir,
            "fe-prep",
            &["--attachment-modes", "loads", "--out", "att.modes"],
        );
        assert!(fe.contains("4 free-free + 48 attachment modes"), "{fe}");
        assert!(
            fe.contains("(checked)"),
            "the Sturm count is reported: {fe}"
        );
        let root =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-vehicle.toml");
        let text = std::fs::read_to_string(root).unwrap();
        assert!(text.contains("start = -6.7128"));
        std::fs::write(
            dir.join("near-bump.toml"),
            text.replace("start = -6.7128", "start = -1.1253"),
        )
        .unwrap();
        for (modes, t_end, out) in [
            ("4", "1.2", "bump4.mcap"),
            ("52", "1.2", "bump52.mcap"),
            ("4", "0.02", "rest4.mcap"),
            ("52", "0.02", "rest52.mcap"),
        ] {
            ok(
                &dir,
                "vdyn",
                &[
                    "-q",
                    "--vehicle",
                    "near-bump.toml",
                    "--modes-file",
                    "att.modes",
                    "--modes",
                    modes,
                    "--t-end",
                    t_end,
                    "-o",
                    out,
                ],
            );
        }
        // The paper's own run (bump 6.7 m ahead, 4 s) with the paper's four modes.
        ok(
            &dir,
            "vdyn",
            &[
                "-q",
                "--modes-file",
                "att.modes",
                "--modes",
                "4",
                "-o",
                "paper4.mcap",
            ],
        );
        dir
    })
}

/// `vpost --stress` on `log` by `method` into `out`: the per-element maxima [MPa] by element
/// id, and the hot-spot table.
fn stresses(log: &str, method: &str, out: &str) -> (BTreeMap<u32, f64>, String) {
    let dir = fixture();
    ok(
        dir,
        "vpost",
        &[
            "-q",
            "--stress",
            "--stress-method",
            method,
            "--modes-file",
            "att.modes",
            "--log",
            log,
            "-o",
            out,
        ],
    );
    let maxima = maxima_csv(&dir.join(out).join("stress-maxima.csv"));
    assert_eq!(maxima.len(), 91);
    let table = std::fs::read_to_string(dir.join(out).join("stress-hot-spots.md")).unwrap();
    (maxima, table)
}

fn peak(m: &BTreeMap<u32, f64>) -> f64 {
    m.values().copied().fold(0.0, f64::max)
}

/// Relative differences of `b` against `a` over the elements above `floor` MPa in `a`
/// (the ones that matter for strength and life), sorted.
fn rel_diffs(a: &BTreeMap<u32, f64>, b: &BTreeMap<u32, f64>, floor: f64) -> Vec<f64> {
    let mut d: Vec<f64> = a
        .iter()
        .filter(|(_, x)| **x > floor)
        .map(|(e, x)| (b[e] - x).abs() / x)
        .collect();
    d.sort_by(f64::total_cmp);
    d
}

#[test]
fn mode_acceleration_with_four_modes_recovers_the_stresses_of_the_enriched_run() {
    let (m52, t52) = stresses("bump52.mcap", "displacement", "s52");
    assert!(t52.contains("52 modes, mode displacement"), "{t52}");
    let (ma, ta) = stresses("bump4.mcap", "auto", "s4-auto");
    assert!(
        ta.contains("52 modes, mode acceleration"),
        "auto picks mode acceleration: {ta}"
    );
    let (m4, t4) = stresses("bump4.mcap", "displacement", "s4-disp");
    assert!(t4.contains("4 modes, mode displacement"), "{t4}");
    let d = rel_diffs(&m52, &ma, 50.0);
    let d4 = rel_diffs(&m52, &m4, 50.0);
    let (median, worst) = (d[d.len() / 2], d[d.len() - 1]);
    println!(
        "peak: 52 modes {:.2} MPa, 4 + mode acceleration {:.2}, 4 modes {:.2}; element maxima (> 50 MPa, {} elements): \
         median {median:.4}, worst {worst:.4}; 4 modes alone worst {:.4}",
        peak(&m52),
        peak(&ma),
        peak(&m4),
        d.len(),
        d4[d4.len() - 1]
    );
    // The run's peak, within 5 %: mode acceleration takes the left-out modes as
    // quasi-static, but on this chassis the first of them is the frame's vertical bending at
    // 11.39 Hz, just above the fourth kept mode, and the bump excites it dynamically
    // (measured: +3.2 %, 146.5 vs 141.9 MPa; on the thin-tube chassis, whose stresses were
    // dominated by local attachment deformation, 0.13 %).
    assert!((peak(&ma) - peak(&m52)).abs() < 0.05 * peak(&m52));
    // Element by element (the 36 above 50 MPa): median 4.1 %, worst 20.6 % measured, bounded
    // at 6 % and 30 %: the elements whose maximum comes with that mode's dynamic response.
    assert!(median < 0.06, "median {median}");
    assert!(worst < 0.3, "worst {worst}");
    // Without the correction four free-free modes miss elements badly (measured: worst 88 %,
    // peak -8 %): the correction is what makes the element maxima usable.
    assert!(d4[d4.len() - 1] > 0.5);
    assert!(
        d4[d4.len() / 2] > 2.0 * median,
        "4-mode median {}",
        d4[d4.len() / 2]
    );
}

#[test]
fn at_rest_mode_acceleration_equals_the_enriched_static_solution() {
    let (m52, _) = stresses("rest52.mcap", "displacement", "r52");
    let (ma, _) = stresses("rest4.mcap", "acceleration", "r4");
    // Every element above a third of the at-rest peak.
    let d = rel_diffs(&m52, &ma, peak(&m52) / 3.0);
    println!(
        "at rest: peak {:.2} vs {:.2} MPa, worst element {:.4}",
        peak(&m52),
        peak(&ma),
        d[d.len() - 1]
    );
    // Statically the correction is the exact static response of the left-out modes to the
    // loads; what differs is the loads: four wheels on flat ground are statically
    // indeterminate, and the 4-mode chassis is stiffer in twist than the 52-mode one, so the
    // equilibria split the weight between the wheels slightly differently. Measured 0.46 %
    // worst element, 0.1 % at the peak (thin-tube chassis: 2.7 % and 0.7 %).
    assert!(d[d.len() - 1] < 0.05);
    assert!((peak(&ma) - peak(&m52)).abs() < 0.015 * peak(&m52));
}

/// Per-element maxima [MPa] from a `stress-maxima.csv` (its header checked).
fn maxima_csv(path: &Path) -> BTreeMap<u32, f64> {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("element_id,section,max_von_mises_mpa,time_s,end,fibre_point")
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect()
}

/// Issue 15: the embedded chassis is structurally credible. At rest (the enriched basis,
/// which reproduces the full static solution) at most 50 MPa; over the paper's bump run
/// (four modes with mode acceleration, as README runs the stresses) at most 150 MPa.
#[test]
fn embedded_chassis_stays_below_its_stress_limits_at_rest_and_over_the_bump() {
    let (rest, _) = stresses("rest52.mcap", "displacement", "limit-rest");
    let (bump, _) = stresses("paper4.mcap", "auto", "limit-bump");
    let (rest, bump) = (peak(&rest), peak(&bump));
    println!("embedded chassis: peak at rest {rest:.2} MPa, over the paper bump {bump:.2} MPa");
    assert!(rest <= 50.0, "at rest {rest:.2} MPa");
    assert!(bump <= 150.0, "over the bump {bump:.2} MPa");
    // Not trivially low either: the calibration drives the at-rest peak to its limit
    // (47.4 MPa by the full static solution), and the bump nearly triples it.
    assert!(rest > 40.0 && bump > 2.0 * rest, "{rest} {bump}");
}

#[test]
fn stress_outputs_frames_and_vtk_cells() {
    let dir = fixture();
    let out = ok(
        dir,
        "vpost",
        &[
            "--stress",
            "--modes-file",
            "att.modes",
            "--log",
            "bump4.mcap",
            "--at",
            "0.7",
            "--view",
            "iso,side",
            "--vtk",
            "--hot-spots",
            "5",
            "-o",
            "frames",
        ],
    );
    assert!(
        out.contains("| rank | element |"),
        "the hot-spot table is printed: {out}"
    );
    for name in [
        "stress-iso-t000.700.png",
        "stress-side-t000.700.png",
        "stress-hot-spots.png",
    ] {
        let img = image::open(dir.join("frames").join(name))
            .unwrap()
            .to_rgb8();
        let drawn = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(
            drawn > (img.width() * img.height() / 50) as usize,
            "{name}: {drawn} pixels drawn"
        );
    }
    let vtu = std::fs::read_to_string(dir.join("frames/stress-00000.vtu")).unwrap();
    assert!(vtu.contains("Name=\"von_mises\""), "stress as cell data");
    assert!(dir.join("frames/stress.pvd").exists());
    let table = std::fs::read_to_string(dir.join("frames/stress-hot-spots.md")).unwrap();
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| rank"))
            .count(),
        5
    );
}

#[test]
fn bad_stress_options_are_refused() {
    let dir = fixture();
    for (args, needle) in [
        (
            vec!["--stress", "--stress-method", "guess"],
            "expected auto, displacement or acceleration",
        ),
        (vec!["--stress", "--sn-slope", "0"], "--sn-"),
    ] {
        let mut a = args.clone();
        a.extend([
            "--modes-file",
            "att.modes",
            "--log",
            "bump4.mcap",
            "-o",
            "bad",
        ]);
        let o = run(dir, "vpost", &a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{err}");
    }
    let o = run(
        dir,
        "fe-prep",
        &["--attachment-modes", "pivot_nowhere", "--out", "x.modes"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("pivot_nowhere") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!dir.join("x.modes").exists());
}
