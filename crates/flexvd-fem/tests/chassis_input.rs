//! Malformed or physically invalid chassis files: each gives a located, specific message.

mod common;
use flexvd_fem::Chassis;
use std::path::Path;

fn err(text: &str) -> String {
    Chassis::from_toml_str(text, Path::new("bad.toml"))
        .unwrap_err()
        .to_string()
}

fn good() -> String {
    common::beam_toml(3, "")
}

#[track_caller]
fn expect(text: &str, line: Option<usize>, words: &[&str]) {
    let e = err(text);
    assert!(e.starts_with("bad.toml"), "no file name: {e}");
    if let Some(l) = line {
        assert!(
            e.starts_with(&format!("bad.toml:{l}:")),
            "expected line {l}: {e}"
        );
    }
    for w in words {
        assert!(e.contains(w), "expected '{w}' in: {e}");
    }
}

#[test]
fn the_good_file_parses() {
    Chassis::from_toml_str(&good(), Path::new("ok.toml")).unwrap();
}

#[test]
fn each_bad_input_is_named_and_located() {
    let g = good();
    // Lines of the beam file: 1 name, 2 "nodes = [", 3..6 nodes 1-4, 7 "]", 8 "elements", 9..11 elements.
    expect("", None, &["empty file"]);
    expect("   \n\n", None, &["empty file"]);
    expect(
        &g.replace("id = 2, xyz", "id = 1, xyz"),
        Some(4),
        &["duplicate node id 1"],
    );
    expect(
        &g.replace("nodes = [2, 3]", "nodes = [2, 9]"),
        Some(10),
        &["element 2", "nodes[1] = 9", "not a node id"],
    );
    expect(
        &g.replace(
            "xyz = [0.6666666666666666, 0.0, 0.0]",
            "xyz = [0.3333333333333333, 0.0, 0.0]",
        ),
        Some(10),
        &["element 2", "length"],
    );
    expect(
        &g.replace("area = 1e-2", "area = -1e-2"),
        None,
        &["section 's'", "area = -0.01", "> 0"],
    );
    expect(
        &g.replace("density = 7830", "density = 0.0"),
        None,
        &["material.density = 0"],
    );
    expect(
        &g.replace(
            "nodes = [1, 2], section = \"s\"",
            "nodes = [1, 2], section = \"s\", orientation = [1.0, 0.0, 0.0]",
        ),
        Some(9),
        &["element 1", "parallel"],
    );
    expect(
        &g.replace("xyz = [1, 0.0, 0.0]", "xyz = [nan, 0.0, 0.0]"),
        Some(6),
        &["node 4", "NaN"],
    );
    expect(
        &g.replace("xyz = [1, 0.0, 0.0]", "xyz = [inf, 0.0, 0.0]"),
        Some(6),
        &["node 4", "inf"],
    );
    expect(
        &g.replace("poisson_ratio", "poisson_ration"),
        None,
        &["unknown field `poisson_ration`"],
    );
    expect(
        &g.replace("section = \"s\" }", "section = \"tube\" }"),
        Some(9),
        &["section 'tube' is not defined"],
    );
    expect(
        &g.replace(
            "name = \"beam\"",
            "name = \"beam\"\npoint_masses = [ { name = \"m\", node = 2, mass = -1.0 } ]",
        ),
        Some(2),
        &["point mass 'm'", "mass = -1"],
    );
    expect(
        &g.replace("  { id = 3, nodes = [3, 4], section = \"s\" },\n", ""),
        None,
        &["disconnected", "ids 4"],
    );
    expect(
        &g.replace("[material]", "[material]\nyoungs_modulus = 1.0"),
        None,
        &["duplicate key"],
    );
}

#[test]
fn rotary_inertia_must_be_physical() {
    let g = good().replace("name = \"beam\"", "name = \"beam\"\npoint_masses = [ { name = \"j\", node = 2, mass = 1.0, inertia = [1.0, 0.1, 0.1] } ]");
    expect(&g, Some(2), &["triangle inequality"]);
}

/// Absurd finite values (issue 9): each class is refused at parse time with the file, the
/// line, the field, the value and the accepted range (flexvd_fem::ranges), instead of
/// reaching the eigen solver.
#[test]
fn absurd_finite_values_are_refused_with_their_range() {
    let buggy = flexvd_fem::chassis::DUNE_BUGGY_TOML;
    let beam = good();
    let cases: [(String, &str, &str); 11] = [
        (
            buggy.replacen("youngs_modulus = 2e11", "youngs_modulus = 1e300", 1),
            "material.youngs_modulus = 1e300",
            "1e5 ..= 1e13 Pa",
        ),
        (
            buggy.replacen("density = 7830.0", "density = 1e-300", 1),
            "material.density = 1e-300",
            "1e0 ..= 1e5 kg/m^3",
        ),
        (
            buggy.replacen("xyz = [-0.5000, 0.3000", "xyz = [1e200, 0.3000", 1),
            "node 1: xyz[0] = 1e200",
            "-1e3 ..= 1e3 m",
        ),
        (
            buggy.replacen("outer_diameter = 0.025786946", "outer_diameter = 1e200", 1),
            "outer_diameter = 1e200",
            "1e-5 ..= 1e1 m",
        ),
        (
            buggy.replacen("wall = 0.002913621", "wall = 1e-300", 1),
            "wall = 1e-300",
            "1e-5 ..= 1e1 m",
        ),
        (
            buggy.replacen("height = 0.058248730", "height = 1e200", 1),
            "height = 1e200",
            "1e-5 ..= 1e1 m",
        ),
        (
            beam.replacen("area = 1e-2", "area = 1e300", 1),
            "area = 1e300",
            "1e-12 ..= 1e2 m^2",
        ),
        (
            beam.replacen("torsion = 1e-5", "torsion = 1e-300", 1),
            "torsion = 1e-300",
            "1e-24 ..= 1e4 m^4",
        ),
        (
            buggy.replacen("mass = 37.809986705", "mass = 1e300", 1),
            "point mass 'engine_transaxle@L6L': mass = 1e300",
            "1e-6 ..= 1e6 kg",
        ),
        (
            buggy.replacen(
                "mass = 37.809986705 }",
                "mass = 35.0, inertia = [1e300, 1e300, 1e300] }",
                1,
            ),
            "point mass 'engine_transaxle@L6L': inertia[0] = 1e300",
            "0e0 ..= 1e6 kg m^2",
        ),
        (
            beam.replacen(
                "nodes = [1, 2], section = \"s\"",
                "nodes = [1, 2], section = \"s\", orientation = [0.0, 1e200, 0.0]",
                1,
            ),
            "element 1: orientation[1] = 1e200",
            "-1e6 ..= 1e6",
        ),
    ];
    for (text, field, range) in &cases {
        assert_ne!(text.as_str(), buggy, "the edit for {field} did not apply");
        assert_ne!(text, &beam, "the edit for {field} did not apply");
        expect(text, None, &[field, "outside the accepted range", range]);
    }
}
