//! Shared builders for the tests: straight beams as chassis input text.
#![allow(dead_code)]

use flexvd_fem::Chassis;
use std::fmt::Write as _;
use std::path::Path;

/// A slender prismatic beam along X with `n` elements. The "general" section has a tiny
/// radius of gyration (r = sqrt(I/A) = 3.2e-4 m on a 1 m beam) so rotary inertia shifts
/// the bending frequencies by < 1e-6 and the Euler-Bernoulli closed forms apply to 1e-4.
pub const E: f64 = 2.0e11;
pub const RHO: f64 = 7830.0;
pub const AREA: f64 = 1.0e-2;
pub const I: f64 = 1.0e-9;
pub const L: f64 = 1.0;

pub fn beam_toml(n: usize, extra: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "name = \"beam\"");
    let _ = writeln!(s, "nodes = [");
    for i in 0..=n {
        let _ = writeln!(
            s,
            "  {{ id = {}, xyz = [{}, 0.0, 0.0] }},",
            i + 1,
            L * i as f64 / n as f64
        );
    }
    let _ = writeln!(s, "]\nelements = [");
    for i in 0..n {
        let _ = writeln!(
            s,
            "  {{ id = {}, nodes = [{}, {}], section = \"s\" }},",
            i + 1,
            i + 1,
            i + 2
        );
    }
    let _ = writeln!(s, "]");
    s.push_str(extra);
    let _ = writeln!(
        s,
        "[material]\nyoungs_modulus = {E:e}\npoisson_ratio = 0.3\ndensity = {RHO}"
    );
    // Torsion constant large so torsion modes stay far above the bending ones.
    let _ = writeln!(
        s,
        "[[sections]]\nname = \"s\"\nshape = \"general\"\narea = {AREA:e}\niy = {I:e}\niz = {I:e}\ntorsion = 1e-5"
    );
    s
}

pub fn beam(n: usize) -> Chassis {
    Chassis::from_toml_str(&beam_toml(n, ""), Path::new("beam.toml")).unwrap()
}

/// omega_n = (beta_n L)^2 sqrt(E I / (rho A L^4)).
pub fn euler_bernoulli(beta_l: f64) -> f64 {
    beta_l * beta_l * (E * I / (RHO * AREA * L.powi(4))).sqrt()
}

/// Roots of cos(bL) cosh(bL) = 1 (free-free) and = -1 (cantilever).
pub const FREE_FREE: [f64; 3] = [
    4.730_040_744_862_704,
    7.853_204_624_095_838,
    10.995_607_838_001_67,
];
pub const CANTILEVER: [f64; 3] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
];
