//! Validation of a [`ModelDescription`] and its compilation into a [`Model`] through
//! [`ModelBuilder`]. Errors are `(field path, message)`; the caller adds the location.

use super::{JointKindDescription, ModelDescription, Orientation};
use crate::body::rigid::RigidBody;
use crate::force::characteristic::PiecewiseLinear;
use crate::force::gravity::Gravity;
use crate::force::spring_damper::SpringDamper;
use crate::joint::JointKind;
use crate::marker::Marker;
use crate::model::{Model, ModelBuilder};
use crate::rotation::{from_axis_angle, rotation_matrix};
use crate::settings::Settings;
use nalgebra::{Matrix3, Vector3, Vector4};
use std::collections::HashMap;

type R<T> = Result<T, (String, String)>;

fn err<T>(path: impl Into<String>, msg: impl Into<String>) -> R<T> {
    Err((path.into(), msg.into()))
}

fn finite(path: &str, v: &[f64]) -> R<()> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            let p = if v.len() > 1 {
                format!("{path}[{i}]")
            } else {
                path.to_string()
            };
            return err(p, format!("value {x} is not a finite number"));
        }
    }
    Ok(())
}

fn unique<'a>(kind: &str, list: impl Iterator<Item = &'a str>, field: &str) -> R<()> {
    let mut seen = HashMap::new();
    for (i, n) in list.enumerate() {
        if let Some(j) = seen.insert(n, i) {
            return err(
                format!("{field}[{i}].name"),
                format!("duplicate {kind} name '{n}' (already used by {field}[{j}])"),
            );
        }
    }
    Ok(())
}

fn orientation(path: &str, o: &Option<Orientation>) -> R<Vector4<f64>> {
    let Some(o) = o else {
        return Ok(Vector4::new(1.0, 0.0, 0.0, 0.0));
    };
    match (o.euler_parameters, o.axis, o.angle_deg, o.angle_rad) {
        (Some(th), None, None, None) => {
            finite(&format!("{path}.euler_parameters"), &th)?;
            let v = Vector4::from_column_slice(&th);
            let n = v.norm();
            if n < 1e-12 {
                return err(
                    format!("{path}.euler_parameters"),
                    format!(
                        "{th:?} has zero length and cannot be normalized (expected a unit quaternion [th0, th1, th2, th3])"
                    ),
                );
            }
            if (n - 1.0).abs() > 1e-6 {
                return err(
                    format!("{path}.euler_parameters"),
                    format!(
                        "{th:?} has length {n:.9}; Euler parameters must have unit length (within 1e-6)"
                    ),
                );
            }
            Ok(v / n)
        }
        (None, Some(axis), deg, rad) => {
            finite(&format!("{path}.axis"), &axis)?;
            let angle = match (deg, rad) {
                (Some(d), None) => {
                    finite(&format!("{path}.angle_deg"), &[d])?;
                    d.to_radians()
                }
                (None, Some(r)) => {
                    finite(&format!("{path}.angle_rad"), &[r])?;
                    r
                }
                _ => {
                    return err(
                        path,
                        "an axis needs exactly one angle with its unit: angle_deg or angle_rad",
                    );
                }
            };
            let a = Vector3::from_column_slice(&axis);
            if a.norm() < 1e-12 {
                return err(
                    format!("{path}.axis"),
                    format!("rotation axis {axis:?} has zero length"),
                );
            }
            Ok(from_axis_angle(&a, angle))
        }
        _ => err(
            path,
            "give either euler_parameters, or axis with angle_deg or angle_rad",
        ),
    }
}

/// Marker frame with z along `axis` (x, y completing a right-handed frame).
fn frame(z: Vector3<f64>) -> Matrix3<f64> {
    let z = z.normalize();
    let t = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (t - z * z.dot(&t)).normalize();
    Matrix3::from_columns(&[x, z.cross(&x), z])
}

/// Check `d` and compile it into a [`Model`]: the settings and names first, then the
/// bodies, markers, joints and springs in turn (each check names the field it rejects).
pub fn compile(d: &ModelDescription) -> R<Model> {
    check_settings(d)?;
    check_names(d)?;
    let mut b = ModelBuilder::new(&d.name);
    let poses = add_bodies(d, &mut b)?;
    let markers = add_markers(d, &mut b, &poses)?;
    add_joints(d, &mut b, &markers)?;
    let springs = check_springs(d, &markers)?;
    check_equilibrium_hold(d, &poses)?;
    // Free lengths default to the initial marker distance: evaluate the initial geometry.
    let settings = Settings {
        integrator: d.integrator.clone(),
        output: d.output.clone(),
        run: d.run.clone(),
        equilibrium_hold: d.equilibrium_hold.clone(),
    };
    b.settings(settings);
    if let Some(g) = d.gravity {
        finite("gravity", &g)?;
        b.add_force(Box::new(Gravity {
            name: "gravity".into(),
            g: Vector3::from_column_slice(&g),
        }));
    }
    let probe = b_markers_snapshot(d, &poses)?;
    for (i, mi, mj) in springs {
        let sp = &d.springs[i];
        let free_length = sp
            .free_length
            .unwrap_or_else(|| (probe[mj] - probe[mi]).norm());
        b.add_force(Box::new(SpringDamper {
            name: sp.name.clone(),
            marker_i: mi,
            marker_j: mj,
            free_length,
            preload: sp.preload,
            characteristic: PiecewiseLinear {
                stiffness: sp.stiffness,
                jounce: sp.jounce.unwrap_or(f64::INFINITY),
                rebound: sp.rebound.unwrap_or(f64::INFINITY),
                jounce_factor: sp.jounce_factor,
                rebound_factor: sp.rebound_factor,
            },
            damping: sp.damping,
        }));
    }
    Ok(b.build())
}

/// Each body's index, initial position and rotation matrix, by name.
type Poses = HashMap<String, (usize, Vector3<f64>, Matrix3<f64>)>;
/// Each marker's index and whether it has an axis, by name.
type Markers = HashMap<String, (usize, bool)>;

/// The integrator's tolerances and order, the output rate and the end time.
fn check_settings(d: &ModelDescription) -> R<()> {
    let s = &d.integrator;
    if !(s.rtol > 0.0 && s.rtol < 1.0) {
        return err(
            "integrator.rtol",
            format!("value {} must lie in (0, 1)", s.rtol),
        );
    }
    if !(s.atol > 0.0 && s.atol.is_finite()) {
        return err(
            "integrator.atol",
            format!("value {} must be positive", s.atol),
        );
    }
    if !(1..=12).contains(&s.max_order) {
        return err(
            "integrator.max_order",
            format!("value {} must be 1..=12", s.max_order),
        );
    }
    if !(d.output.sample_rate > 0.0 && d.output.sample_rate.is_finite()) {
        return err(
            "output.sample_rate",
            format!(
                "value {} must be a positive rate in 1/s",
                d.output.sample_rate
            ),
        );
    }
    if !(d.run.t_end > 0.0 && d.run.t_end.is_finite()) {
        return err(
            "run.t_end",
            format!("value {} must be a positive time in s", d.run.t_end),
        );
    }
    Ok(())
}

/// Names unique per kind; `ground` reserved.
fn check_names(d: &ModelDescription) -> R<()> {
    unique("body", d.bodies.iter().map(|b| b.name.as_str()), "bodies")?;
    unique(
        "marker",
        d.markers.iter().map(|b| b.name.as_str()),
        "markers",
    )?;
    unique("joint", d.joints.iter().map(|b| b.name.as_str()), "joints")?;
    unique(
        "spring",
        d.springs.iter().map(|b| b.name.as_str()),
        "springs",
    )?;
    if let Some((i, _)) = d
        .bodies
        .iter()
        .enumerate()
        .find(|(_, b)| b.name == "ground")
    {
        return err(
            format!("bodies[{i}].name"),
            "'ground' is reserved for the fixed inertial body",
        );
    }

    Ok(())
}

/// The rigid bodies (mass, inertia, initial pose and velocities checked).
fn add_bodies(d: &ModelDescription, b: &mut ModelBuilder) -> R<Poses> {
    let mut poses = HashMap::new();
    for (i, body) in d.bodies.iter().enumerate() {
        let p = format!("bodies[{i}]");
        finite(&format!("{p}.mass"), &[body.mass])?;
        if body.mass <= 0.0 {
            return err(
                format!("{p}.mass"),
                format!("value {:?} kg must be positive", body.mass),
            );
        }
        let inertia = Matrix3::from_fn(|r, c| body.inertia[r][c]);
        finite(&format!("{p}.inertia"), inertia.as_slice())?;
        if (inertia - inertia.transpose()).amax() > 1e-9 * inertia.amax() {
            return err(
                format!("{p}.inertia"),
                format!("{:?} is not symmetric", body.inertia),
            );
        }
        let eig = inertia.symmetric_eigenvalues();
        if eig.min() <= 0.0 {
            return err(
                format!("{p}.inertia"),
                format!(
                    "{:?} is not positive definite (eigenvalues {:?}); expected a symmetric positive definite tensor in kg m^2",
                    body.inertia,
                    eig.as_slice()
                ),
            );
        }
        for (field, v) in [
            ("position", &body.position),
            ("velocity", &body.velocity),
            ("angular_velocity", &body.angular_velocity),
        ] {
            finite(&format!("{p}.{field}"), v)?;
        }
        let th = orientation(&format!("{p}.orientation"), &body.orientation)?;
        let r = Vector3::from_column_slice(&body.position);
        poses.insert(body.name.clone(), (b.body_count(), r, rotation_matrix(&th)));
        b.add_rigid_body(
            &body.name,
            RigidBody {
                mass: body.mass,
                inertia,
            },
            r,
            th,
            Vector3::from_column_slice(&body.velocity),
            Vector3::from_column_slice(&body.angular_velocity),
        );
    }

    Ok(poses)
}

/// The markers on their bodies (or ground), positions and axes in the body frame.
fn add_markers(d: &ModelDescription, b: &mut ModelBuilder, poses: &Poses) -> R<Markers> {
    let mut markers = HashMap::new();
    for (i, m) in d.markers.iter().enumerate() {
        let p = format!("markers[{i}]");
        let pose = if m.body == "ground" {
            None
        } else {
            match poses.get(&m.body) {
                Some(pose) => Some(*pose),
                None => {
                    return err(
                        format!("{p}.body"),
                        format!(
                            "unknown body '{}' (expected 'ground' or one of: {})",
                            m.body,
                            d.bodies
                                .iter()
                                .map(|b| b.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    );
                }
            }
        };
        let (ident, zero) = (Matrix3::identity(), Vector3::zeros());
        let (r, a) = pose.map(|(_, r, a)| (r, a)).unwrap_or((zero, ident));
        let point = match (m.position, m.global_position) {
            (Some(x), None) => {
                finite(&format!("{p}.position"), &x)?;
                Vector3::from_column_slice(&x)
            }
            (None, Some(x)) => {
                finite(&format!("{p}.global_position"), &x)?;
                a.transpose() * (Vector3::from_column_slice(&x) - r)
            }
            _ => {
                return err(
                    &p,
                    "give exactly one of position (body frame) or global_position (inertial, initial configuration)",
                );
            }
        };
        let axis = match (m.axis, m.global_axis) {
            (Some(x), None) => Some(("axis", x, Vector3::from_column_slice(&x))),
            (None, Some(x)) => Some((
                "global_axis",
                x,
                a.transpose() * Vector3::from_column_slice(&x),
            )),
            (None, None) => None,
            _ => return err(&p, "give at most one of axis (body frame) or global_axis"),
        };
        let axes = match axis {
            Some((field, raw, v)) => {
                finite(&format!("{p}.{field}"), &raw)?;
                if v.norm() < 1e-12 {
                    return err(
                        format!("{p}.{field}"),
                        format!("axis {raw:?} has zero length; a joint axis needs a direction"),
                    );
                }
                frame(v)
            }
            None => Matrix3::identity(),
        };
        let idx = b.add_marker(Marker {
            name: m.name.clone(),
            body: pose.map(|p| p.0),
            point,
            axes,
            node: None,
        });
        markers.insert(m.name.clone(), (idx, axis.is_some()));
    }
    Ok(markers)
}

/// A marker by name, or the error at `path` listing the markers there are.
fn find_marker(
    d: &ModelDescription,
    markers: &Markers,
    path: String,
    name: &str,
) -> R<(usize, bool)> {
    markers.get(name).copied().ok_or_else(|| {
        (
            path,
            format!(
                "unknown marker '{name}' (expected one of: {})",
                d.markers
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })
}

/// The joints between two markers on different bodies (revolute joints need axes).
fn add_joints(d: &ModelDescription, b: &mut ModelBuilder, markers: &Markers) -> R<()> {
    for (i, j) in d.joints.iter().enumerate() {
        let p = format!("joints[{i}]");
        let (mi, ai) = find_marker(d, markers, format!("{p}.marker_i"), &j.marker_i)?;
        let (mj, aj) = find_marker(d, markers, format!("{p}.marker_j"), &j.marker_j)?;
        let kind = match j.kind {
            JointKindDescription::Spherical => JointKind::Spherical,
            JointKindDescription::Revolute => JointKind::Revolute,
            JointKindDescription::Fixed => JointKind::Fixed,
        };
        if kind == JointKind::Revolute && !(ai && aj) {
            return err(
                format!("{p}.kind"),
                format!(
                    "revolute joint '{}' needs an axis on both markers ('{}' and '{}')",
                    j.name, j.marker_i, j.marker_j
                ),
            );
        }
        if d.markers[mi].body == d.markers[mj].body {
            return err(
                format!("{p}.marker_j"),
                format!(
                    "joint '{}' connects body '{}' to itself",
                    j.name, d.markers[mi].body
                ),
            );
        }
        b.add_joint(&j.name, kind, mi, mj);
    }
    Ok(())
}

/// The springs' markers and parameters; `(spring, marker_i, marker_j)` for each.
fn check_springs(d: &ModelDescription, markers: &Markers) -> R<Vec<(usize, usize, usize)>> {
    let mut springs = vec![];
    for (i, sp) in d.springs.iter().enumerate() {
        let p = format!("springs[{i}]");
        let (mi, _) = find_marker(d, markers, format!("{p}.marker_i"), &sp.marker_i)?;
        let (mj, _) = find_marker(d, markers, format!("{p}.marker_j"), &sp.marker_j)?;
        for (f, v) in [
            ("stiffness", sp.stiffness),
            ("damping", sp.damping),
            ("preload", sp.preload),
            ("jounce_factor", sp.jounce_factor),
            ("rebound_factor", sp.rebound_factor),
        ] {
            finite(&format!("{p}.{f}"), &[v])?;
        }
        if sp.stiffness <= 0.0 {
            return err(
                format!("{p}.stiffness"),
                format!("value {} N/m must be positive", sp.stiffness),
            );
        }
        if sp.damping < 0.0 {
            return err(
                format!("{p}.damping"),
                format!("value {} N s/m must not be negative", sp.damping),
            );
        }
        for (f, v) in [
            ("jounce", sp.jounce),
            ("rebound", sp.rebound),
            ("free_length", sp.free_length),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return err(
                    format!("{p}.{f}"),
                    format!("value {v} m must be a non-negative length"),
                );
            }
        }
        for (f, v) in [
            ("jounce_factor", sp.jounce_factor),
            ("rebound_factor", sp.rebound_factor),
        ] {
            if v <= 0.0 {
                return err(
                    format!("{p}.{f}"),
                    format!("value {v} must be positive (a multiple of the stiffness)"),
                );
            }
        }
        springs.push((i, mi, mj));
    }
    Ok(springs)
}

/// The bodies the static equilibrium holds exist.
fn check_equilibrium_hold(d: &ModelDescription, poses: &Poses) -> R<()> {
    if d.equilibrium_hold
        .iter()
        .any(|h| !poses.contains_key(&h.body))
    {
        let i = d
            .equilibrium_hold
            .iter()
            .position(|h| !poses.contains_key(&h.body))
            .unwrap();
        return err(
            format!("equilibrium_hold[{i}].body"),
            format!("unknown body '{}'", d.equilibrium_hold[i].body),
        );
    }
    Ok(())
}

/// Initial inertial positions of all markers.
fn b_markers_snapshot(
    d: &ModelDescription,
    poses: &HashMap<String, (usize, Vector3<f64>, Matrix3<f64>)>,
) -> R<Vec<Vector3<f64>>> {
    Ok(d.markers
        .iter()
        .map(
            |m| match (poses.get(&m.body), m.position, m.global_position) {
                (_, None, Some(g)) => Vector3::from_column_slice(&g),
                (Some((_, r, a)), Some(x), _) => r + a * Vector3::from_column_slice(&x),
                (None, Some(x), _) => Vector3::from_column_slice(&x),
                _ => Vector3::zeros(),
            },
        )
        .collect())
}
