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
