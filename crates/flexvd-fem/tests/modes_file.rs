//! The modes file: round trip and each kind of damage with its own error (issue 2, item 6).

use flexvd_fem::{Chassis, PrepSettings, prepare};
use flexvd_files::{ModesFile, ModesFileError};
use std::path::Path;

fn sample() -> ModesFile {
    prepare(&Chassis::dune_buggy(), &PrepSettings::default())
        .unwrap()
        .file
}

#[test]
fn round_trip_is_exact() {
    let f = sample();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.modes");
    f.write(&p).unwrap();
    let g = ModesFile::read(&p).unwrap();
    assert_eq!(f, g);
    g.check_input_hash(&p, &Chassis::dune_buggy().canonical_hash())
        .unwrap();
}

#[test]
fn each_damage_has_its_own_error() {
    let bytes = sample().to_bytes().unwrap();
    let p = Path::new("x.modes");
    let err = |b: &[u8]| ModesFile::from_bytes(p, b).unwrap_err();

    assert!(matches!(
        err(&bytes[..bytes.len() - 100]),
        ModesFileError::Truncated { .. }
    ));
    assert!(matches!(
        err(&bytes[..30]),
        ModesFileError::Truncated { .. }
    ));
    assert!(matches!(err(b""), ModesFileError::BadMagic { .. }));
    assert!(matches!(
        err(b"PNG\x89 not a modes file at all, really"),
        ModesFileError::BadMagic { .. }
    ));

    let mut v = bytes.clone();
    v[8..12].copy_from_slice(&99u32.to_le_bytes());
    let e = err(&v);
    assert!(
        matches!(e, ModesFileError::UnsupportedVersion { found: 99, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("re-run fe-prep"));

    let mut v = bytes.clone();
    let mid = v.len() / 2;
    v[mid] ^= 0x10;
    assert!(matches!(err(&v), ModesFileError::Corrupted { .. }));

    // A hostile length prefix: claims 3 GiB; must be refused without allocating it.
    let mut v = bytes.clone();
    v[12..20].copy_from_slice(&(3u64 << 30).to_le_bytes());
    assert!(matches!(err(&v), ModesFileError::Truncated { .. }));
    let mut v = bytes.clone();
    v[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(matches!(err(&v), ModesFileError::TooLarge { .. }));

    // Trailing garbage after the payload.
    let mut v = bytes.clone();
    v.extend_from_slice(b"junk");
    assert!(matches!(err(&v), ModesFileError::Inconsistent { .. }));
}

#[test]
fn a_valid_checksum_over_inconsistent_content_is_caught() {
    let mut f = sample();
    f.modal_matrix.rows -= 6;
    let bytes = f.to_bytes().unwrap();
    let e = ModesFile::from_bytes(Path::new("x"), &bytes).unwrap_err();
    assert!(matches!(e, ModesFileError::Inconsistent { .. }), "{e}");
}

#[test]
fn stale_input_is_detected_and_formatting_is_not() {
    let f = sample();
    let text = flexvd_fem::chassis::DUNE_BUGGY_TOML;
    // Comments and whitespace do not change the canonical hash...
    let reformatted = format!(
        "# a comment\n\n{}",
        text.replace("\nname = ", "\nname    = ")
    );
    let same = Chassis::from_toml_str(&reformatted, Path::new("r.toml")).unwrap();
    f.check_input_hash(Path::new("x"), &same.canonical_hash())
        .unwrap();
    // ...but any number does.
    let edited = text.replacen("density = 7830.0", "density = 7831.0", 1);
    assert_ne!(edited, text);
    let other = Chassis::from_toml_str(&edited, Path::new("e.toml")).unwrap();
    let e = f
        .check_input_hash(Path::new("x"), &other.canonical_hash())
        .unwrap_err();
    assert!(matches!(e, ModesFileError::StaleInput { .. }));
}
