//! The vdyn binary end to end in a temporary folder: the missing-modes message, a short
//! run whose MCAP log reads back with the crate's reader (and the Python `mcap` package
//! when installed), and a run killed midway whose file is still readable.

use std::path::Path;
use std::process::Command;

fn vdyn(dir: &Path, args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_vdyn"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("vdyn runs");
    eprintln!(
        "vdyn {args:?} in {}: {}\nstdout: {}\nstderr: {}",
        dir.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn write_modes(dir: &Path) {
    let p = flexvd_fem::prepare(&flexvd_fem::Chassis::dune_buggy(), &Default::default()).unwrap();
    std::fs::create_dir_all(dir.join("out")).unwrap();
    p.file.write(&dir.join("out/dune-buggy.modes")).unwrap();
}

#[test]
fn missing_modes_file_names_the_fe_prep_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = vdyn(dir.path(), &["--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("out/dune-buggy.modes") && err.contains("cargo run --release -p fe-prep"));
}

#[test]
fn a_run_logs_every_channel_and_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    let out = vdyn(dir.path(), &["--t-end", "0.5", "-o", "log.mcap"]);
    assert!(out.status.success());
    let log = flexvd_vehicle::log::read_log(&dir.path().join("log.mcap")).unwrap();
    assert!(!log.truncated);
    // 0.5 s at 200 samples/s: 101 samples (both ends) on every data channel.
    for topic in ["/state", "/chassis", "/forces", "/energy", "/diagnostics"] {
        assert_eq!(log.messages[topic].len(), 101, "{topic}");
    }
    assert_eq!(log.messages["/run_status"][0]["status"], "completed");
    assert_eq!(
        log.messages["/chassis"][0]["p"].as_array().unwrap().len(),
        4
    );
    for m in ["vehicle", "modes", "versions", "settings", "model"] {
        assert!(log.metadata.contains_key(m), "{m}");
    }
    assert!(log.metadata["vehicle"]["toml"].contains("half_sine_bump"));
    // The independent Python reader, where installed (.ci installs it).
    let py = Command::new("python3")
        .arg("-c")
        .arg("import sys; from mcap.reader import make_reader; r = make_reader(open(sys.argv[1], 'rb')); print(sum(1 for _ in r.iter_messages(topics=['/chassis'])))")
        .arg(dir.path().join("log.mcap"))
        .output();
    if let Ok(o) = py {
        if o.status.success() {
            assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "101");
        } else {
            eprintln!(
                "python mcap not available: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
    }
}

/// `--log-encoding protobuf` (the default) and `json` log the same values: the crate's
/// reader gives equal messages for every channel (both exact: protobuf carries the bits,
/// and the JSON's shortest round-trip text parses back to them), and the independent
/// Python readers (`mcap` with `mcap-protobuf-support`, building the types from the
/// descriptors in the file) agree bit for bit with the JSON log (`protobuf_log.py`).
/// The protobuf file is the smaller: measured 0.77 of the JSON one's size on the paper
/// run; asserted below 0.9 (doubles as 8 bytes instead of ~19 characters, less to
/// compress).
#[test]
fn both_log_encodings_carry_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    for (enc, name) in [("protobuf", "pb.mcap"), ("json", "js.mcap")] {
        let out = vdyn(
            dir.path(),
            &["--quiet", "--t-end", "1", "--log-encoding", enc, "-o", name],
        );
        assert!(out.status.success());
    }
    let (pb_path, js_path) = (dir.path().join("pb.mcap"), dir.path().join("js.mcap"));
    let pb = flexvd_vehicle::log::read_log(&pb_path).unwrap();
    let js = flexvd_vehicle::log::read_log(&js_path).unwrap();
    assert_eq!(pb.messages.len(), 9);
    assert_eq!(pb.messages, js.messages);
    let size = |p: &Path| std::fs::metadata(p).unwrap().len() as f64;
    let ratio = size(&pb_path) / size(&js_path);
    eprintln!("protobuf / JSON file size: {ratio:.3}");
    assert!(ratio < 0.9, "{ratio}");
    // An unknown encoding is refused (by clap), naming the choices.
    let out = vdyn(dir.path(), &["--quiet", "--log-encoding", "cbor"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("protobuf"));

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/protobuf_log.py");
    let probe = Command::new("python3")
        .args(["-c", "import mcap, mcap_protobuf"])
        .output();
    if !probe.as_ref().is_ok_and(|o| o.status.success()) {
        let required = std::env::var("FLEXVD_REQUIRE_PY_READERS").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "python3 with mcap and mcap-protobuf-support is required: {probe:?}"
        );
        eprintln!("skipped the Python check: mcap-protobuf-support not installed ({probe:?})");
        return;
    }
    let out = Command::new("python3")
        .arg(&script)
        .arg(&pb_path)
        .arg(&js_path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    // 1 s at 200 Hz: 201 samples of 7 channels, the road profile and the status.
    assert!(
        text.contains("1409 messages on 9 channels, 0 differences"),
        "{text}"
    );
}

/// `--max-order` caps the Adams order of every step and is recorded in the log's
/// settings; the default run climbs above it (so the cap did something).
#[test]
fn max_order_caps_the_steps_and_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    for (args, name) in [(vec![], "free"), (vec!["--max-order", "3"], "capped")] {
        let out_name = format!("{name}.mcap");
        let mut a = vec!["--quiet", "--t-end", "1", "-o", &out_name];
        a.extend(args);
        assert!(vdyn(dir.path(), &a).status.success());
    }
    let read = |n: &str| flexvd_vehicle::log::read_log(&dir.path().join(n)).unwrap();
    let top = |l: &flexvd_files::log::LogContents| -> u64 {
        l.messages["/diagnostics"]
            .iter()
            .map(|m| m["order"].as_u64().unwrap())
            .max()
            .unwrap()
    };
    let (free, capped) = (read("free.mcap"), read("capped.mcap"));
    assert_eq!(capped.metadata["settings"]["max_order"], "3");
    assert_eq!(free.metadata["settings"]["max_order"], "12");
    assert_eq!(top(&capped), 3);
    assert!(
        top(&free) > 3,
        "the default run's orders stay at {}",
        top(&free)
    );
}

/// `--schur` (the Schur complement of all joint equations instead of the tree
/// elimination) is recorded in the log's settings, and its run agrees with the default's
/// to within the integrator's error (the solves differ by round-off, and with it, now
/// and then, a step size): over the 4 s paper run, the A-B deflection within 3e-10 m (a
/// third of the run's A-B error against DOP853, 9e-10 m; measured 1.0e-10 m), the joint
/// multipliers within 1.6e-3 N: they carry the tire forces, whose stiffest (5.4e6 N/m)
/// turns position differences of that 3e-10 m into 1.6e-3 N (measured 2.9e-4 N of
/// 1.7e3 N).
#[test]
fn the_schur_solve_is_recorded_and_agrees_with_the_tree() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    for (args, name) in [(vec![], "tree"), (vec!["--schur"], "schur")] {
        let out_name = format!("{name}.mcap");
        let mut a = vec!["--quiet", "-o", &out_name];
        a.extend(args);
        assert!(vdyn(dir.path(), &a).status.success());
    }
    let read = |n: &str| flexvd_vehicle::log::read_log(&dir.path().join(n)).unwrap();
    let (t, s) = (read("tree.mcap"), read("schur.mcap"));
    assert_eq!(t.metadata["settings"]["constraint_solve"], "\"tree\"");
    assert_eq!(s.metadata["settings"]["constraint_solve"], "\"schur\"");
    let ab = |l: &flexvd_files::log::LogContents| -> Vec<f64> {
        l.messages["/chassis"]
            .iter()
            .map(|m| m["ab_deflection"].as_f64().unwrap())
            .collect()
    };
    let (ab_t, ab_s) = (ab(&t), ab(&s));
    assert_eq!(ab_t.len(), 801);
    let d = ab_t
        .iter()
        .zip(&ab_s)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("A-B, tree vs Schur: {d:e} m");
    assert!(d < 3e-10, "{d:e}");
    let lambda = |l: &flexvd_files::log::LogContents| -> Vec<f64> {
        l.messages["/state"]
            .iter()
            .flat_map(|m| {
                m["lambda"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
            })
            .collect()
    };
    let (l_t, l_s) = (lambda(&t), lambda(&s));
    let range = l_s.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        range > 1e3,
        "the joints carry the vehicle's weight: {range}"
    );
    let dl = l_t
        .iter()
        .zip(&l_s)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("multipliers, tree vs Schur: {dl:e} of {range:e}");
    assert!(dl < 5.4e6 * 3e-10, "{dl:e} N of {range:e} N");
}

#[test]
fn a_killed_run_leaves_a_readable_log() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    // A long run with a high sample rate, killed (SIGKILL) once a few chunks are flushed.
    let mut child = Command::new(env!("CARGO_BIN_EXE_vdyn"))
        .current_dir(dir.path())
        .args([
            "--t-end",
            "400",
            "--sample-rate",
            "1000",
            "-q",
            "-o",
            "killed.mcap",
        ])
        .spawn()
        .unwrap();
    // The run writes killed.mcap.partial until it completes.
    let path = dir.path().join("killed.mcap.partial");
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0) < 400_000 {
        assert!(t0.elapsed().as_secs() < 60, "log did not grow");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let log = flexvd_vehicle::log::read_log(&path).unwrap();
    assert!(log.truncated);
    let n = log.messages["/chassis"].len();
    assert!(n >= 100, "{n} samples survived");
    // Samples are in order and complete up to the cut.
    let t: Vec<f64> = log.messages["/chassis"]
        .iter()
        .map(|m| m["t"].as_f64().unwrap())
        .collect();
    assert!(t.windows(2).all(|w| w[1] > w[0]));
    assert!(log.metadata.contains_key("modes"));
    assert!(!dir.path().join("killed.mcap").exists());
}

/// vdyn on a bad input: exit code 1, the message on stderr, no panic.
fn rejects(dir: &Path, args: &[&str], words: &[&str]) {
    let out = vdyn(dir, args);
    assert_eq!(out.status.code(), Some(1), "exit code");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.starts_with("vdyn: error: "), "{err}");
    for w in words {
        assert!(err.contains(w), "'{err}' should mention '{w}'");
    }
}

#[test]
fn bad_vehicle_files_and_modes_files_fail_with_located_messages() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    let good = flexvd_vehicle::vehicle::DUNE_BUGGY;
    let write = |name: &str, text: String| {
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    let line =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    // Negative mass: the file, line and field.
    let t = good.replacen("mass = 35.0", "mass = -35.0", 1);
    let l = line(&t, "-35.0");
    write("neg.toml", t);
    rejects(
        dir.path(),
        &["-q", "--vehicle", "neg.toml"],
        &[&format!("neg.toml:{l}:"), "wheels[0].mass", "-35", "> 0"],
    );
    // Missing field.
    write(
        "missing.toml",
        good.replace("velocity = [-2.235, 0.0, 0.0]\n", ""),
    );
    rejects(
        dir.path(),
        &["-q", "--vehicle", "missing.toml"],
        &["missing.toml:", "missing field `velocity`"],
    );
    // NaN.
    let t = good.replacen("mass = 25.0", "mass = nan", 1);
    let l = line(&t, "mass = nan");
    write("nan.toml", t);
    rejects(
        dir.path(),
        &["-q", "--vehicle", "nan.toml"],
        &[&format!("nan.toml:{l}:"), "wheels[2].mass", "NaN"],
    );
    // Unknown node set: found only against the modes file, still located in the vehicle file.
    let t = good.replace(
        "pivot = \"pivot_rear_left\"",
        "pivot = \"pivot_rear_middle\"",
    );
    let l = line(&t, "pivot_rear_middle");
    write("node.toml", t);
    rejects(
        dir.path(),
        &["-q", "--vehicle", "node.toml"],
        &[
            &format!("node.toml:{l}:"),
            "wheels[2].pivot",
            "'pivot_rear_middle' not found",
        ],
    );
    // Bad options.
    rejects(dir.path(), &["-q", "--rtol", "2"], &["--rtol 2", "(0, 1)"]);
    rejects(
        dir.path(),
        &["-q", "--method", "dop853", "--max-order", "4"],
        &["--max-order", "Adams", "method is dop853"],
    );
    for k in ["0", "13"] {
        rejects(
            dir.path(),
            &["-q", "--max-order", k],
            &[&format!("--max-order {k}"), "1..=12"],
        );
    }
    // A foreign modes file (another chassis input) and a corrupt one.
    let mut foreign = flexvd_fem::prepare(&flexvd_fem::Chassis::dune_buggy(), &Default::default())
        .unwrap()
        .file;
    foreign.input_hash = "0".repeat(64);
    foreign.write(&dir.path().join("foreign.modes")).unwrap();
    rejects(
        dir.path(),
        &["-q", "--modes-file", "foreign.modes"],
        &[
            "foreign.modes",
            "does not fit",
            "cargo run --release -p fe-prep -- --out foreign.modes",
        ],
    );
    std::fs::write(dir.path().join("junk.modes"), "not modes").unwrap();
    rejects(
        dir.path(),
        &["-q", "--modes-file", "junk.modes"],
        &["junk.modes", "not a flexvd modes file"],
    );
}

#[test]
fn a_user_vehicle_log_is_named_after_the_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    write_modes(dir.path());
    let text = flexvd_vehicle::vehicle::DUNE_BUGGY.replacen(
        "name = \"dune-buggy\"",
        "name = \"my buggy/v2\"",
        1,
    );
    std::fs::write(dir.path().join("my.toml"), text).unwrap();
    for (args, file) in [
        (&["-q", "--vehicle", "my.toml"][..], "out/my-buggy-v2.mcap"),
        (
            &["-q", "--vehicle", "my.toml", "--undamped"][..],
            "out/my-buggy-v2-undamped.mcap",
        ),
    ] {
        let args = [args, &["--t-end", "0.05"]].concat();
        let out = vdyn(dir.path(), &args);
        assert!(out.status.success());
        assert!(
            dir.path().join(file).exists(),
            "{args:?} should write {file}"
        );
    }
    // The paper's logs are left alone.
    assert!(!dir.path().join("out/vdyn-damped.mcap").exists());
    assert!(!dir.path().join("out/vdyn-undamped.mcap").exists());
}
