//! vpost under faults (issue 9): a log with one flipped byte is refused as corrupt (it
//! used to change a tire force and exit 0); an output folder that would overwrite an input
//! is refused; a rigid-chassis (`--modes 0`) run is post-processed without a panic; a
//! modes file from the same chassis but another refinement is refused; crafted protobuf
//! schemas (fuzz/corpus/mcap_log/crash-protobuf-*) are refused with a reason, no panic
//! message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn exe(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_BIN_EXE_vpost"))
        .parent()
        .unwrap()
        .join(name);
    assert!(
        p.exists(),
        "{} not built (cargo test --workspace builds it)",
        p.display()
    );
    p
}

fn run(dir: &Path, name: &str, args: &[&str]) -> Output {
    let out = Command::new(exe(name))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    eprintln!(
        "$ {name} {}\nstatus {}\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// fe-prep (4 modes) and a short vdyn run over the bump, in `dir`.
fn short_run(dir: &Path) {
    assert!(run(dir, "fe-prep", &["-q"]).status.success());
    let o = run(dir, "vdyn", &["-q", "--t-end", "0.3", "-o", "out/run.mcap"]);
    assert!(o.status.success(), "{}", err(&o));
}

#[test]
fn a_log_with_a_flipped_byte_is_refused_as_corrupt() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_run(d);
    let log = d.join("out/run.mcap");
    let mut bytes = std::fs::read(&log).unwrap();
    // A byte in the middle: inside a chunk (the chunks are most of the file).
    let i = bytes.len() / 2;
    bytes[i] ^= 0x01;
    std::fs::write(d.join("out/bad.mcap"), &bytes).unwrap();
    let o = run(
        d,
        "vpost",
        &["--log", "out/bad.mcap", "--csv", "-o", "out/f"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("corrupt at byte"), "{}", err(&o));
    assert!(!err(&o).contains("panicked"));
    // --allow-truncated does not make a corrupt log acceptable.
    let o = run(
        d,
        "vpost",
        &[
            "--log",
            "out/bad.mcap",
            "--csv",
            "--allow-truncated",
            "-o",
            "out/f",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
}

#[test]
fn an_output_folder_that_holds_an_input_it_would_overwrite_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_run(d);
    // A log named like a CSV vpost writes, in the output folder.
    std::fs::create_dir_all(d.join("figs")).unwrap();
    std::fs::copy(d.join("out/run.mcap"), d.join("figs/run.csv")).unwrap();
    let before = std::fs::read(d.join("figs/run.csv")).unwrap();
    let o = run(
        d,
        "vpost",
        &["--log", "figs/run.csv", "--csv", "-o", "figs"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("nothing was written"), "{}", err(&o));
    assert_eq!(std::fs::read(d.join("figs/run.csv")).unwrap(), before);
    // The output folder equal to the modes file.
    let o = run(
        d,
        "vpost",
        &["--log", "out/run.mcap", "-o", "out/dune-buggy.modes"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("is also an input"), "{}", err(&o));
}

#[test]
fn a_rigid_chassis_run_is_post_processed_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run(
        d,
        "fe-prep",
        &["-q", "--modes", "0", "--out", "out/rigid.modes"],
    );
    assert!(o.status.success(), "{}", err(&o));
    let o = run(
        d,
        "vdyn",
        &[
            "-q",
            "--t-end",
            "0.2",
            "--modes-file",
            "out/rigid.modes",
            "--modes",
            "0",
            "-o",
            "out/rigid.mcap",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    let o = run(
        d,
        "vpost",
        &[
            "--log",
            "out/rigid.mcap",
            "--modes-file",
            "out/rigid.modes",
            "-o",
            "out/f",
            "--at",
            "0.1",
            "--csv",
            "--figures",
        ],
    );
    assert!(!err(&o).contains("panicked"), "{}", err(&o));
    assert!(o.status.success(), "{}", err(&o));
}

#[test]
fn a_modes_file_from_another_refinement_of_the_same_chassis_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_run(d);
    let o = run(
        d,
        "fe-prep",
        &["-q", "--refine", "2", "--out", "out/refined.modes"],
    );
    assert!(o.status.success(), "{}", err(&o));
    let o = run(
        d,
        "vpost",
        &[
            "--log",
            "out/run.mcap",
            "--modes-file",
            "out/refined.modes",
            "--at",
            "0.1",
            "-o",
            "out/f",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("do not belong together"), "{}", err(&o));
}

/// Logs whose schema records hold crafted descriptor sets (found in review: a type holding
/// itself, types doubling at every level, a set prost-reflect panics on, a run schema's
/// channel in another encoding): each refused as corrupt with its reason, exit 1, and no
/// panic message even where the protobuf library panicked inside.
#[test]
fn crafted_protobuf_schemas_are_refused_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/mcap_log");
    for (file, reason) in [
        ("crash-protobuf-rec.mcap", "nests message types"),
        ("crash-protobuf-deep5000.mcap", "nests message types"),
        ("crash-protobuf-expo40.mcap", "nests message types"),
        (
            "crash-protobuf-panic.mcap",
            "not a valid protobuf descriptor set",
        ),
        ("crash-protobuf-enc-cbor.mcap", "message encoding \"cbor\""),
    ] {
        let log = corpus.join(file);
        let o = run(
            dir.path(),
            "vpost",
            &["--log", log.to_str().unwrap(), "--csv", "-o", "f"],
        );
        assert_eq!(o.status.code(), Some(1), "{file}: {}", err(&o));
        let e = err(&o);
        assert!(
            e.contains("corrupt at byte") && e.contains(reason),
            "{file}: {e}"
        );
        assert!(!e.contains("panicked"), "{file}: {e}");
    }
}
