//! The dune-buggy chassis design and its calibration.
//!
//! Owns: the design-parameter file (`fixtures/design/dune-buggy-design.toml`: a mirrored
//! half model, tube families, equipment items, targets), its expansion into a chassis input
//! file, and the calibration that tunes tube diameters and equipment masses until fe-prep's
//! own computation meets the Table 1 / Sec. 9 targets. The physics is flexvd-fem's; this
//! crate only searches parameters. See docs/chassis-design.md.

use anyhow::{Context, Result, bail};
use flexvd_fem::{Chassis, Method, PrepSettings, prepare};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

pub mod stress;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// The fixture's `description` (default: the paper-calibrated chassis's).
    #[serde(default)]
    pub description: Option<String>,
    pub frame: Frame,
    pub node: Vec<DNode>,
    pub element: Vec<DElement>,
    pub material: DMaterial,
    pub family: Vec<Family>,
    pub equipment: Vec<Equipment>,
    pub targets: Targets,
    pub node_sets: BTreeMap<String, Vec<String>>,
    /// The at-rest stress objective (issue 15); absent: frequencies and mass only.
    #[serde(default)]
    pub stress: Option<StressTarget>,
    /// The vehicle of `stress.vehicle`, loaded by [`Design::from_file`].
    #[serde(skip)]
    pub vehicle: Option<flexvd_vehicle::vehicle::VehicleDescription>,
}

/// `[stress]`: the chassis at rest on the vehicle's suspension (stress.rs).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StressTarget {
    /// Vehicle description whose static corner loads load the chassis, relative to the
    /// design file.
    pub vehicle: String,
    /// Peak von Mises stress allowed at rest [MPa].
    pub rest_limit_mpa: f64,
    /// Weight of the one-sided residual ln(soft max / limit) against the frequencies'
    /// ln(f / f*) residuals (weight 1 each).
    #[serde(default = "one")]
    pub weight: f64,
    /// Power of the soft maximum (stress::soft_max; default 16).
    #[serde(default = "soft_power")]
    pub soft_max_power: i32,
}

fn soft_power() -> i32 {
    stress::SOFT_MAX_POWER
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    pub centreline_z: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DNode {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub d: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DElement {
    pub a: String,
    pub b: String,
    pub family: String,
    pub mirror: bool,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DMaterial {
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    pub density: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Family {
    pub name: String,
    pub what: String,
    /// Circular tube: outer diameter. Box tube: the geometric mean sqrt(height * width).
    pub outer_diameter: f64,
    pub wall_ratio: f64,
    pub tune: bool,
    /// Present for a rectangular tube: height / width (local y / local z extent). With
    /// `tune_aspect` the calibration moves it, which sets vertical against lateral bending.
    #[serde(default)]
    pub aspect: Option<f64>,
    #[serde(default)]
    pub tune_aspect: bool,
    /// Bounds on the aspect (both or neither), as for the diameter.
    #[serde(default)]
    pub min_aspect: Option<f64>,
    #[serde(default)]
    pub max_aspect: Option<f64>,
    /// Bounds on the outer diameter [m] (issue 15: the sizes builders use). With both
    /// given the calibration moves D inside them (a logistic map of an unbounded unknown),
    /// without them on ln D.
    #[serde(default)]
    pub min_diameter: Option<f64>,
    #[serde(default)]
    pub max_diameter: Option<f64>,
    /// Tune the wall thickness on its own, inside [min_wall, max_wall] [m] (the nominal
    /// wall is `wall_ratio` x the nominal D); without it the wall stays `wall_ratio` x D.
    #[serde(default)]
    pub tune_wall: bool,
    #[serde(default)]
    pub min_wall: Option<f64>,
    #[serde(default)]
    pub max_wall: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Equipment {
    pub name: String,
    pub what: String,
    pub nodes: Vec<String>,
    pub mass: f64,
    pub min: f64,
    pub max: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    pub mass: f64,
    pub center_of_mass: [f64; 3],
    pub inertia: [f64; 3],
    pub frequencies_hz: Vec<f64>,
    /// Largest accepted relative frequency error of the calibrated design (default 0.03,
    /// the paper-matching bar). A design that trades frequency accuracy for stress states
    /// its own, with the reason beside it.
    #[serde(default = "three_percent")]
    pub frequency_tolerance: f64,
    /// Iteration cap of the search (default [`MAX_ITERATIONS`]).
    #[serde(default = "max_iterations")]
    pub max_iterations: usize,
}

fn max_iterations() -> usize {
    MAX_ITERATIONS
}

fn three_percent() -> f64 {
    0.03
}

/// The free parameters of one design point.
#[derive(Debug, Clone)]
pub struct Params {
    /// Outer diameter of each family [m] (in `Design::family` order).
    pub diameters: Vec<f64>,
    /// Aspect ratio of each family (1 for circular tubes).
    pub aspects: Vec<f64>,
    /// Wall thickness of each family [m].
    pub walls: Vec<f64>,
    /// Mass of each equipment item [kg] (in `Design::equipment` order).
    pub masses: Vec<f64>,
}

/// A node of the expanded (full) model.
#[derive(Debug, Clone)]
pub struct FullNode {
    pub name: String,
    pub xyz: [f64; 3],
}

impl Design {
    pub fn from_file(path: &Path) -> Result<Design> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut d: Design =
            toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        d.validate()
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if let Some(st) = &d.stress {
            let vp = path.parent().unwrap_or(Path::new(".")).join(&st.vehicle);
            let vt = std::fs::read_to_string(&vp).with_context(|| {
                format!(
                    "{}: stress.vehicle: reading {}",
                    path.display(),
                    vp.display()
                )
            })?;
            let v = flexvd_vehicle::vehicle::parse(&vt, &vp.display().to_string())
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            d.vehicle = Some(v);
        }
        Ok(d)
    }

    /// Checks the search settings and bounds (the keys of issue 15), naming the key, the
    /// value and what is expected.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let t = &self.targets;
        if !(t.frequency_tolerance > 0.0 && t.frequency_tolerance < 1.0) {
            return Err(format!(
                "targets.frequency_tolerance = {}: expected a fraction in (0, 1)",
                t.frequency_tolerance
            ));
        }
        if !(1..=10_000).contains(&t.max_iterations) {
            return Err(format!(
                "targets.max_iterations = {}: expected 1 ..= 10000",
                t.max_iterations
            ));
        }
        if let Some(st) = &self.stress {
            if !(st.rest_limit_mpa.is_finite() && st.rest_limit_mpa > 0.0) {
                return Err(format!(
                    "stress.rest_limit_mpa = {}: expected a finite value > 0",
                    st.rest_limit_mpa
                ));
            }
            if !(st.weight.is_finite() && st.weight > 0.0) {
                return Err(format!(
                    "stress.weight = {}: expected a finite value > 0",
                    st.weight
                ));
            }
            if !(1..=64).contains(&st.soft_max_power) {
                return Err(format!(
                    "stress.soft_max_power = {}: expected 1 ..= 64",
                    st.soft_max_power
                ));
            }
        }
        for f in &self.family {
            for (what, lo, hi, v) in [
                ("diameter", f.min_diameter, f.max_diameter, f.outer_diameter),
                (
                    "wall",
                    f.min_wall,
                    f.max_wall,
                    f.outer_diameter * f.wall_ratio,
                ),
                (
                    "aspect",
                    f.min_aspect,
                    f.max_aspect,
                    f.aspect.unwrap_or(1.0),
                ),
            ] {
                match (lo, hi) {
                    (None, None) => {}
                    (Some(a), Some(b)) if a.is_finite() && b.is_finite() && 0.0 < a && a < b => {
                        if !(a..=b).contains(&v) {
                            return Err(format!(
                                "family '{}': the nominal {what} {v} lies outside min_{what} {a} .. max_{what} {b}",
                                f.name
                            ));
                        }
                    }
                    _ => {
                        return Err(format!(
                            "family '{}': min_{what} = {lo:?}, max_{what} = {hi:?}: expected both or neither, finite, 0 < min < max",
                            f.name
                        ));
                    }
                }
            }
            if f.tune_wall && (f.min_wall.is_none() || f.max_wall.is_none()) {
                return Err(format!(
                    "family '{}': tune_wall = true needs min_wall and max_wall",
                    f.name
                ));
            }
        }
        Ok(())
    }

    pub fn nominal(&self) -> Params {
        Params {
            diameters: self.family.iter().map(|f| f.outer_diameter).collect(),
            aspects: self
                .family
                .iter()
                .map(|f| f.aspect.unwrap_or(1.0))
                .collect(),
            walls: self
                .family
                .iter()
                .map(|f| f.outer_diameter * f.wall_ratio)
                .collect(),
            masses: self.equipment.iter().map(|e| e.mass).collect(),
        }
    }

    /// The full node list: mirrored pairs expanded, in file order (ids are 1-based positions).
    pub fn full_nodes(&self) -> Vec<FullNode> {
        let zc = self.frame.centreline_z;
        let mut out = Vec::new();
        for n in &self.node {
            if n.d == 0.0 {
                out.push(FullNode {
                    name: n.name.clone(),
                    xyz: [n.x, n.y, zc],
                });
            } else {
                out.push(FullNode {
                    name: format!("{}L", n.name),
                    xyz: [n.x, n.y, zc + n.d],
                });
                out.push(FullNode {
                    name: format!("{}R", n.name),
                    xyz: [n.x, n.y, zc - n.d],
                });
            }
        }
        out
    }

    /// Full element list as (node name a, node name b, family).
    pub fn full_elements(&self) -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        for e in &self.element {
            if e.mirror {
                for s in ["L", "R"] {
                    out.push((
                        format!("{}{s}", e.a),
                        format!("{}{s}", e.b),
                        e.family.clone(),
                    ));
                }
            } else {
                out.push((e.a.clone(), e.b.clone(), e.family.clone()));
            }
        }
        out
    }

    /// The chassis input file for a design point (the fixture's text).
    pub fn chassis_toml(&self, p: &Params, header: &str) -> Result<String> {
        let nodes = self.full_nodes();
        let id: BTreeMap<&str, usize> = nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.name.as_str(), i + 1))
            .collect();
        let lookup = |name: &str| {
            id.get(name)
                .copied()
                .with_context(|| format!("design refers to unknown node '{name}'"))
        };
        let mut s = String::new();
        s.push_str(header);
        writeln!(s, "name = \"dune-buggy\"")?;
        let description = self.description.as_deref().unwrap_or(
            "Tubular steel chassis of the Agrawal & Shabana (1986) dune buggy: 51 nodes, 91 beam elements, calibrated to Table 1 and Sec. 9",
        );
        writeln!(s, "description = \"{description}\"")?;
        writeln!(
            s,
            "\n# Top-level arrays first: in TOML, keys after a [table] header belong to that table.\n# Node positions [m] in the chassis input frame (X back, Y up, Z left; see docs/chassis-format.md)."
        )?;
        writeln!(s, "nodes = [")?;
        for (i, n) in nodes.iter().enumerate() {
            writeln!(
                s,
                "  {{ id = {}, xyz = [{:.4}, {:.4}, {:.4}] }},  # {}",
                i + 1,
                n.xyz[0],
                n.xyz[1],
                n.xyz[2],
                n.name
            )?;
        }
        writeln!(s, "]")?;
        writeln!(
            s,
            "\n# Beam elements; orientation follows the default rule (local y from global Y, or X for near-vertical members)."
        )?;
        writeln!(s, "elements = [")?;
        for (i, (a, b, fam)) in self.full_elements().iter().enumerate() {
            writeln!(
                s,
                "  {{ id = {}, nodes = [{}, {}], section = \"{}\" }},  # {a}-{b}",
                i + 1,
                lookup(a)?,
                lookup(b)?,
                fam
            )?;
        }
        writeln!(s, "]")?;
        writeln!(
            s,
            "\n# Mounted equipment as lumped masses; an item's mass is shared equally by its nodes."
        )?;
        writeln!(s, "point_masses = [")?;
        for (e, m) in self.equipment.iter().zip(&p.masses) {
            let share = m / e.nodes.len() as f64;
            for n in &e.nodes {
                writeln!(
                    s,
                    "  {{ name = \"{}@{}\", node = {}, mass = {:.9} }},",
                    e.name,
                    n,
                    lookup(n)?,
                    share
                )?;
            }
        }
        writeln!(s, "]")?;
        writeln!(s, "\n[material]")?;
        writeln!(s, "youngs_modulus = {:e}", self.material.youngs_modulus)?;
        writeln!(s, "poisson_ratio = {}", self.material.poisson_ratio)?;
        writeln!(s, "density = {:.1}", self.material.density)?;
        for (((f, d), a), t) in self
            .family
            .iter()
            .zip(&p.diameters)
            .zip(&p.aspects)
            .zip(&p.walls)
        {
            writeln!(s, "\n# {}", f.what)?;
            if f.aspect.is_some() {
                writeln!(
                    s,
                    "[[sections]]\nname = \"{}\"\nshape = \"box\"\nheight = {:.9}\nwidth = {:.9}\nwall = {:.9}",
                    f.name,
                    d * a.sqrt(),
                    d / a.sqrt(),
                    t
                )?;
            } else {
                writeln!(
                    s,
                    "[[sections]]\nname = \"{}\"\nshape = \"tube\"\nouter_diameter = {:.9}\nwall = {:.9}",
                    f.name, d, t
                )?;
            }
        }
        writeln!(s, "\n[node_sets]")?;
        for (k, v) in &self.node_sets {
            let ids: Result<Vec<String>> =
                v.iter().map(|n| lookup(n).map(|i| i.to_string())).collect();
            writeln!(s, "{k} = [{}]", ids?.join(", "))?;
        }
        Ok(s)
    }

    pub fn chassis(&self, p: &Params) -> Result<Chassis> {
        let text = self.chassis_toml(p, "")?;
        Chassis::from_toml_str(&text, Path::new("<design>")).map_err(|e| anyhow::anyhow!("{e}"))
    }

    /// Solves the equipment masses for given tube diameters so that mass, centre of mass
    /// and the three moments of inertia (and the X-Y product) hit the targets exactly.
    /// These are linear in the masses: mass, two first moments (the lateral one and the
    /// X-Z, Y-Z products vanish by symmetry) and the second-moment tensor about the target
    /// centre (Sigma = tr(I)/2 - I). Among the solutions the one closest (relative) to the
    /// nominal masses is taken, within each item's bounds (active-set iteration).
    pub fn solve_masses(
        &self,
        diameters: &[f64],
        aspects: &[f64],
        walls: &[f64],
    ) -> Result<Vec<f64>> {
        let mut d2 = self.clone();
        d2.equipment.clear();
        let frame = flexvd_fem::massprops::mass_properties(
            &d2.chassis(&Params {
                diameters: diameters.to_vec(),
                aspects: aspects.to_vec(),
                walls: walls.to_vec(),
                masses: vec![],
            })?
            .mesh,
        );
        let c = Vector3::from(self.targets.center_of_mass);
        let t = self.targets.inertia;
        let it = Matrix3::from_diagonal(&Vector3::new(t[0], t[1], t[2]));
        let sig_t = it.trace() / 2.0 * Matrix3::identity() - it;
        let ifr = Matrix3::from_fn(|r, k| frame.inertia_cm[r][k]);
        let dcf = Vector3::from(frame.center_of_mass) - c;
        let sig_f =
            ifr.trace() / 2.0 * Matrix3::identity() - ifr + frame.mass * dcf * dcf.transpose();
        let rows = 7;
        let rhs = DVector::from_vec(vec![
            self.targets.mass - frame.mass,
            -frame.mass * dcf.x,
            -frame.mass * dcf.y,
            sig_t[(0, 0)] - sig_f[(0, 0)],
            sig_t[(1, 1)] - sig_f[(1, 1)],
            sig_t[(2, 2)] - sig_f[(2, 2)],
            sig_t[(0, 1)] - sig_f[(0, 1)],
        ]);
        let nodes = self.full_nodes();
        let pos = |name: &str| {
            nodes
                .iter()
                .find(|n| n.name == name)
                .map(|n| Vector3::from(n.xyz) - c)
        };
        let ne = self.equipment.len();
        let mut a = DMatrix::zeros(rows, ne);
        for (j, e) in self.equipment.iter().enumerate() {
            for n in &e.nodes {
                let r = pos(n)
                    .with_context(|| format!("equipment '{}' on unknown node '{n}'", e.name))?
                    / e.nodes.len() as f64;
                let r1 = r * e.nodes.len() as f64;
                let w = 1.0 / e.nodes.len() as f64;
                let v = [
                    w,
                    r.x,
                    r.y,
                    w * r1.x * r1.x,
                    w * r1.y * r1.y,
                    w * r1.z * r1.z,
                    w * r1.x * r1.y,
                ];
                for (i, vi) in v.iter().enumerate() {
                    a[(i, j)] += vi;
                }
            }
        }
        // Weighted minimum-distance solution: min sum ((m - nom)/nom)^2, A m = rhs, bounds.
        let nom: Vec<f64> = self.equipment.iter().map(|e| e.mass).collect();
        let mut fixed: Vec<Option<f64>> = vec![None; ne];
        for _ in 0..4 * ne {
            let free: Vec<usize> = (0..ne).filter(|&j| fixed[j].is_none()).collect();
            let mut r = rhs.clone();
            for j in 0..ne {
                if let Some(v) = fixed[j] {
                    r -= a.column(j) * v;
                }
            }
            let nf = free.len();
            // KKT: [W A_f^T; A_f 0] [m; l] = [W nom; r], W = diag(1/nom^2).
            let mut kkt = DMatrix::zeros(nf + rows, nf + rows);
            let mut b = DVector::zeros(nf + rows);
            for (k, &j) in free.iter().enumerate() {
                kkt[(k, k)] = 1.0 / (nom[j] * nom[j]);
                b[k] = 1.0 / nom[j];
                for i in 0..rows {
                    kkt[(k, nf + i)] = a[(i, j)];
                    kkt[(nf + i, k)] = a[(i, j)];
                }
            }
            for i in 0..rows {
                b[nf + i] = r[i];
            }
            let sol = kkt
                .clone()
                .svd(true, true)
                .solve(&b, 1e-12)
                .map_err(|e| anyhow::anyhow!(e))?;
            let mut m: Vec<f64> = (0..ne).map(|j| fixed[j].unwrap_or(0.0)).collect();
            for (k, &j) in free.iter().enumerate() {
                m[j] = sol[k];
            }

            // Clamp the worst bound violation only, then re-solve (one constraint at a time
            // keeps the active set from over-constraining the 7 equations).
            let mut worst: Option<(usize, f64, f64)> = None;
            for &j in &free {
                let e = &self.equipment[j];
                let (viol, bound) = if m[j] < e.min {
                    ((e.min - m[j]) / nom[j], e.min)
                } else if m[j] > e.max {
                    ((m[j] - e.max) / nom[j], e.max)
                } else {
                    (0.0, 0.0)
                };
                if viol > 0.0 && worst.is_none_or(|w| viol > w.1) {
                    worst = Some((j, viol, bound));
                }
            }
            let changed = worst.is_some();
            if let Some((j, _, b)) = worst {
                fixed[j] = Some(b);
            }
            if !changed {
                let res = &a * DVector::from_vec(m.clone()) - &rhs;
                if res.amax() > 1e-6 * rhs.amax() {
                    bail!(
                        "equipment masses cannot meet the mass targets within their bounds (residual {:e}); widen the bounds or move items",
                        res.amax()
                    );
                }
                return Ok(m);
            }
        }
        bail!("equipment mass solve did not settle")
    }

    /// The lowest `n` elastic frequencies (Hz) of the design point.
    pub fn frequencies_n(&self, p: &Params, n: usize) -> Result<Vec<f64>> {
        Ok(self.evaluate(p, n, false)?.0)
    }

    /// The lowest `n` elastic frequencies (Hz) and, with `stresses` and a `[stress]`
    /// section, every element's largest von Mises stress at rest [Pa] (stress.rs).
    pub fn evaluate(
        &self,
        p: &Params,
        n: usize,
        stresses: bool,
    ) -> Result<(Vec<f64>, Option<Vec<f64>>)> {
        let ch = self.chassis(p)?;
        let prep = prepare(
            &ch,
            &PrepSettings {
                modes: n,
                method: Method::Dense,
                ..Default::default()
            },
        )?;
        let vm = match (&self.vehicle, stresses) {
            (Some(v), true) => Some(stress::rest_von_mises(&prep, v)?),
            _ => None,
        };
        Ok((prep.file.frequencies_hz, vm))
    }
}

/// Result of a calibration run.
pub struct Calibrated {
    pub params: Params,
    pub frequencies: Vec<f64>,
    pub iterations: usize,
    /// Largest von Mises stress at rest [Pa] (designs with a `[stress]` section).
    pub rest_peak: Option<f64>,
}

/// Map between a family's size and the calibration's unknown: ln D without bounds, else
/// the logit of D's place between them (so every step stays inside).
fn to_unknown(v: f64, lo: Option<f64>, hi: Option<f64>) -> f64 {
    match (lo, hi) {
        (Some(a), Some(b)) => {
            let s = ((v - a) / (b - a)).clamp(1e-6, 1.0 - 1e-6);
            (s / (1.0 - s)).ln()
        }
        _ => v.ln(),
    }
}
fn from_unknown(x: f64, lo: Option<f64>, hi: Option<f64>) -> f64 {
    match (lo, hi) {
        (Some(a), Some(b)) => a + (b - a) / (1.0 + (-x).exp()),
        _ => x.exp(),
    }
}

/// Levenberg-Marquardt on the log-diameters of the tunable families, residuals
/// ln(f_i / f_target_i), with the equipment masses re-solved at every point so the mass
/// targets hold exactly throughout. A small pull toward the nominal diameters makes the
/// under-determined problem (more families than frequencies) well posed.
/// The first mode past the targets is kept at least this factor above the last target.
pub const SEPARATION: f64 = 1.03;

/// Iteration cap: the search creeps (mode crossings near the 5th mode make the objective
/// non-smooth) long after every target is within 1 %; a fixed cap keeps it short and, with
/// sequential arithmetic, exactly reproducible.
pub const MAX_ITERATIONS: usize = 80;

pub fn calibrate(design: &Design, log: &mut dyn FnMut(&str)) -> Result<Calibrated> {
    // Sequential linear algebra: a parallel reduction's order depends on thread timing, and
    // the search must follow the same path on every run and machine to reproduce the fixture.
    faer::set_global_parallelism(faer::Par::Seq);
    // Parameters: ln D of each tunable family, then ln aspect of each aspect-tunable one.
    let tunable: Vec<usize> = (0..design.family.len())
        .filter(|&i| design.family[i].tune)
        .collect();
    let tunable_aspect: Vec<usize> = (0..design.family.len())
        .filter(|&i| design.family[i].tune_aspect)
        .collect();
    let tunable_wall: Vec<usize> = (0..design.family.len())
        .filter(|&i| design.family[i].tune_wall)
        .collect();
    let fam = &design.family;
    let nominal = design.nominal();
    let x0: Vec<f64> = tunable
        .iter()
        .map(|&i| {
            to_unknown(
                nominal.diameters[i],
                fam[i].min_diameter,
                fam[i].max_diameter,
            )
        })
        .chain(
            tunable_aspect
                .iter()
                .map(|&i| to_unknown(nominal.aspects[i], fam[i].min_aspect, fam[i].max_aspect)),
        )
        .chain(
            tunable_wall
                .iter()
                .map(|&i| to_unknown(nominal.walls[i], fam[i].min_wall, fam[i].max_wall)),
        )
        .collect();
    let target: Vec<f64> = design.targets.frequencies_hz.clone();
    let nf = target.len();
    let reg = 1e-3;
    let params_at = |x: &[f64]| -> Result<Params> {
        let mut d = nominal.diameters.clone();
        let mut asp = nominal.aspects.clone();
        for (k, &i) in tunable.iter().enumerate() {
            d[i] = from_unknown(x[k], fam[i].min_diameter, fam[i].max_diameter);
        }
        for (k, &i) in tunable_aspect.iter().enumerate() {
            asp[i] = from_unknown(x[tunable.len() + k], fam[i].min_aspect, fam[i].max_aspect);
        }
        let mut t: Vec<f64> = fam.iter().zip(&d).map(|(f, d)| d * f.wall_ratio).collect();
        for (k, &i) in tunable_wall.iter().enumerate() {
            let x = x[tunable.len() + tunable_aspect.len() + k];
            t[i] = from_unknown(x, fam[i].min_wall, fam[i].max_wall);
        }
        let m = design.solve_masses(&d, &asp, &t)?;
        Ok(Params {
            diameters: d,
            aspects: asp,
            walls: t,
            masses: m,
        })
    };
    let stress = design.stress.clone().filter(|_| design.vehicle.is_some());
    let ns = usize::from(stress.is_some());
    // Residuals, the design point, its frequencies and its at-rest peak stress.
    type Eval = (DVector<f64>, Params, Vec<f64>, Option<f64>);
    let resid = |x: &[f64]| -> Result<Eval> {
        let p = params_at(x)?;
        let (fa, vm) = design.evaluate(&p, nf + 1, stress.is_some())?;
        let f = fa[..nf].to_vec();
        let mut r = DVector::zeros(nf + 1 + ns + x.len());
        for i in 0..nf {
            r[i] = (f[i] / target[i]).ln();
        }
        // Keep the first unmatched mode clear of the last target (one-sided), so that the
        // search raises a whole cluster of modes instead of stalling on a crossing.
        r[nf] = (fa[nf] / (SEPARATION * target[nf - 1])).ln().min(0.0);
        // The at-rest stress, one-sided: only a soft maximum above the limit costs.
        let mut peak = None;
        if let (Some(st), Some(vm)) = (&stress, &vm) {
            peak = Some(vm.iter().copied().fold(0.0, f64::max));
            let soft = stress::soft_max(vm, st.soft_max_power);
            r[nf + 1] = st.weight * (soft / (st.rest_limit_mpa * 1e6)).ln().max(0.0);
        }
        for k in 0..x.len() {
            r[nf + 1 + ns + k] = reg * (x[k] - x0[k]);
        }
        Ok((r, p, f, peak))
    };
    let mut x = x0.clone();
    let (mut r, mut p, mut f, mut peak) = resid(&x)?;
    let mut mu = 1e-2;
    let mut it = 0;
    while it < design.targets.max_iterations {
        it += 1;
        let worst = (0..nf).map(|i| r[i].abs()).fold(0.0, f64::max);
        log(&format!(
            "iter {it}: frequencies {:?} Hz, worst |ln f/f*| = {worst:.2e}{}",
            f.iter()
                .map(|v| (v * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>(),
            peak.map(|s| format!(", peak at rest {:.1} MPa", s * 1e-6))
                .unwrap_or_default()
        ));
        let stress_met = ns == 0 || r[nf + 1] == 0.0;
        if worst < 2e-3 && stress_met {
            break;
        }
        let h = 1e-4;
        let mut jac = DMatrix::zeros(r.len(), x.len());
        for k in 0..x.len() {
            let mut xp = x.clone();
            xp[k] += h;
            // A point whose equipment masses cannot meet the targets within their
            // bounds has no residual: difference backward instead.
            let col = match resid(&xp) {
                Ok((rp, _, _, _)) => (rp - &r) / h,
                Err(_) => {
                    xp[k] = x[k] - h;
                    (&r - resid(&xp)?.0) / h
                }
            };
            jac.set_column(k, &col);
        }
        let jt = jac.transpose();
        loop {
            let a = &jt * &jac + DMatrix::identity(x.len(), x.len()) * mu;
            let step = a
                .cholesky()
                .context("LM normal equations")?
                .solve(&(-&jt * &r));
            // Bound each step to a factor of 1.5 in diameter.
            let scale = (step.amax() / 0.4).max(1.0);
            let xn: Vec<f64> = x
                .iter()
                .zip(step.iter())
                .map(|(a, s)| a + s / scale)
                .collect();
            match resid(&xn) {
                Ok((rn, pn, fnew, pk)) if rn.norm() < r.norm() => {
                    x = xn;
                    r = rn;
                    p = pn;
                    f = fnew;
                    peak = pk;
                    mu = (mu / 3.0).max(1e-9);
                    break;
                }
                _ => {
                    mu *= 10.0;
                    if mu > 1e6 {
                        log(&format!("calibration stalled at frequencies {f:?}"));
                        return Ok(Calibrated {
                            params: p,
                            frequencies: f,
                            iterations: it,
                            rest_peak: peak,
                        });
                    }
                }
            }
        }
    }
    Ok(Calibrated {
        params: p,
        frequencies: f,
        iterations: it,
        rest_peak: peak,
    })
}

/// The trade-off between the at-rest stress limit and the frequency targets: one
/// calibration per limit (the design's own `[stress]` weight and vehicle), as a markdown
/// table of the limit, the peak reached, the four frequencies and the worst frequency
/// error. Each row is an independent, deterministic search from the design's nominal
/// point: where a limit cannot be met with the frequencies, the search settles on a
/// compromise whose frequency error is the price of that limit.
pub fn tradeoff(design: &Design, limits_mpa: &[f64]) -> Result<String> {
    let base = design
        .stress
        .clone()
        .filter(|_| design.vehicle.is_some())
        .context("a trade-off study needs the design's [stress] section")?;
    if let Some(bad) = limits_mpa.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        bail!("--tradeoff {bad}: expected stress limits [MPa] that are finite and > 0");
    }
    let mut out = String::new();
    writeln!(
        out,
        "| limit at rest [MPa] | peak at rest [MPa] | frequencies [Hz] | worst frequency error | iterations |"
    )?;
    writeln!(out, "|---|---|---|---|---|")?;
    for &lim in limits_mpa {
        let mut d = design.clone();
        d.stress = Some(StressTarget {
            rest_limit_mpa: lim,
            ..base.clone()
        });
        let cal = calibrate(&d, &mut |_| {})?;
        let worst = cal
            .frequencies
            .iter()
            .zip(&design.targets.frequencies_hz)
            .map(|(a, b)| a / b - 1.0)
            .fold(0.0, |m: f64, e| if e.abs() > m.abs() { e } else { m });
        writeln!(
            out,
            "| {lim:.0} | {:.1} | {} | {:+.1} % | {} |",
            cal.rest_peak.unwrap_or(f64::NAN) * 1e-6,
            cal.frequencies
                .iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(" / "),
            100.0 * worst,
            cal.iterations
        )?;
    }
    Ok(out)
}

/// Per-mode character, for the design note and for steering the calibration: share of
/// strain energy in each tube family, share of kinetic energy in each direction, and
/// whether the mode is symmetric (+1) or antisymmetric (-1) about the centre plane.
pub fn mode_report(design: &Design, p: &Params, modes: usize) -> Result<String> {
    use flexvd_fem::assembly::element_matrices;
    let ch = design.chassis(p)?;
    let prep = prepare(
        &ch,
        &PrepSettings {
            modes,
            method: Method::Dense,
            ..Default::default()
        },
    )?;
    let mesh = &prep.chassis.mesh;
    let b = &prep.eigen.vectors;
    let mut out = String::new();
    let fams: Vec<String> = mesh.sections.iter().map(|s| s.name.clone()).collect();
    let zc = design.frame.centreline_z;
    for a in 0..modes {
        let mut fam_e = vec![0.0; fams.len()];
        for e in 0..mesh.elements.len() {
            let (ke, _) = element_matrices(mesh, e);
            let nodes = mesh.elements[e].nodes;
            let be = nalgebra::SVector::<f64, 12>::from_fn(|i, _| b[(6 * nodes[i / 6] + i % 6, a)]);
            fam_e[mesh.elements[e].section] += 0.5 * (be.transpose() * ke * be)[0];
        }
        let tot: f64 = fam_e.iter().sum();
        let mut dir = [0.0; 3];
        let mut sym = 0.0;
        let mut norm = 0.0;
        for (i, n) in mesh.nodes.iter().enumerate() {
            for d in 0..3 {
                dir[d] += b[(6 * i + d, a)].powi(2);
            }
            // Mirror partner: same x, y and mirrored z.
            let zm = 2.0 * zc - n.position[2];
            if let Some(j) = mesh.nodes.iter().position(|m| {
                (m.position[0] - n.position[0]).abs() < 1e-9
                    && (m.position[1] - n.position[1]).abs() < 1e-9
                    && (m.position[2] - zm).abs() < 1e-9
            }) {
                // Symmetric field: ux, uy equal and uz opposite at mirror points.
                sym += b[(6 * i, a)] * b[(6 * j, a)] + b[(6 * i + 1, a)] * b[(6 * j + 1, a)]
                    - b[(6 * i + 2, a)] * b[(6 * j + 2, a)];
                norm +=
                    b[(6 * i, a)].powi(2) + b[(6 * i + 1, a)].powi(2) + b[(6 * i + 2, a)].powi(2);
            }
        }
        let dt: f64 = dir.iter().sum();
        write!(
            out,
            "mode {} {:7.3} Hz  sym {:+.2}  motion x/y/z {:.2}/{:.2}/{:.2}  strain:",
            a + 1,
            prep.file.frequencies_hz[a],
            sym / norm,
            dir[0] / dt,
            dir[1] / dt,
            dir[2] / dt
        )?;
        for (f, e) in fams.iter().zip(&fam_e) {
            write!(out, " {f} {:.0}%", 100.0 * e / tot)?;
        }
        writeln!(out)?;
    }
    Ok(out)
}

/// Checks that a fixture is what the design calibrates to: same topology and node
/// positions, and section properties and point masses within `rel` (the calibration's
/// floating-point path may differ in the last digits between machines, and the fixture
/// prints six decimals).
pub fn compare_fixture(design: &Design, p: &Params, fixture_text: &str, rel: f64) -> Result<()> {
    let want = design.chassis(p)?;
    let have = Chassis::from_toml_str(fixture_text, Path::new("fixture"))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let (a, b) = (&want.mesh, &have.mesh);
    if a.nodes != b.nodes
        || a.elements.len() != b.elements.len()
        || a.point_masses.len() != b.point_masses.len()
    {
        bail!("fixture topology or node positions differ from the design");
    }
    let close = |x: f64, y: f64| (x - y).abs() <= rel * x.abs().max(y.abs());
    for (s, t) in a.sections.iter().zip(&b.sections) {
        if s.name != t.name
            || !close(s.area, t.area)
            || !close(s.iy, t.iy)
            || !close(s.iz, t.iz)
            || !close(s.torsion, t.torsion)
        {
            bail!(
                "section '{}' differs: design {:?} vs fixture {:?}",
                s.name,
                (s.area, s.iy, s.iz),
                (t.area, t.iy, t.iz)
            );
        }
    }
    for (m, n) in a.point_masses.iter().zip(&b.point_masses) {
        if m.name != n.name || m.node != n.node || !close(m.mass, n.mass) {
            bail!(
                "point mass '{}' differs: design {} kg vs fixture {} kg",
                m.name,
                m.mass,
                n.mass
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Design, from_unknown, to_unknown};

    #[test]
    fn bad_search_settings_are_named_with_their_value() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/design/dune-buggy-design.toml");
        let good: Design = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(good.validate(), Ok(()));
        let cases: [(fn(&mut Design), &str); 6] = [
            (
                |d| d.targets.frequency_tolerance = 0.0,
                "targets.frequency_tolerance = 0",
            ),
            (
                |d| d.targets.max_iterations = 0,
                "targets.max_iterations = 0",
            ),
            (
                |d| d.stress.as_mut().unwrap().soft_max_power = 0,
                "stress.soft_max_power = 0",
            ),
            (
                |d| d.stress.as_mut().unwrap().weight = f64::NAN,
                "stress.weight = NaN",
            ),
            (|d| d.family[0].max_diameter = Some(0.001), "min_diameter"),
            (
                |d| d.family[0].outer_diameter = 1.0,
                "the nominal diameter 1 lies outside",
            ),
        ];
        for (edit, needle) in cases {
            let mut d = good.clone();
            edit(&mut d);
            let e = d.validate().unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
    }

    #[test]
    fn bounded_sizes_map_inside_their_bounds_and_round_trip() {
        let (lo, hi) = (Some(0.038), Some(0.050));
        for x in [-40.0, -3.0, 0.0, 2.5, 40.0] {
            let d = from_unknown(x, lo, hi);
            assert!((0.038..=0.050).contains(&d), "{x} -> {d}");
        }
        for d in [0.0381, 0.044, 0.0499] {
            // Round trip to round-off of the logistic map (values well inside the bounds).
            assert!((from_unknown(to_unknown(d, lo, hi), lo, hi) - d).abs() < 1e-15);
        }
        // Unbounded: the logarithm, as the calibration has always used (the committed
        // fixture's search path depends on it bit for bit).
        assert_eq!(to_unknown(0.03, None, None), 0.03f64.ln());
        assert_eq!(from_unknown(0.5, None, None), 0.5f64.exp());
    }
}
