//! Compiles a [`VehicleDescription`] and its chassis modes file into a
//! `flexvd_mbd::Model`: the chassis body (flexible, or rigid for comparisons), one rigid
//! arm+wheel body per wheel (mass at the wheel centre, docs/paper-data.md Table 1-2), a revolute joint
//! at each chassis pivot node, a spring-damper between a chassis node and the arm, a tire at
//! the wheel centre, and gravity. Markers on the chassis sit on FE nodes, so joints and
//! springs there see the nodal deformation (paper eqns 15-19).

use super::VehicleDescription;
use super::statics::{self, spring_compression};
use crate::chassis_points::ChassisPoint;
use crate::flexible::FlexibleBody;
use crate::road::Road;
use crate::tire::Tire;
use flexvd_files::ModesFile;
use flexvd_mbd::body::rigid::RigidBody;
use flexvd_mbd::description::ModelError;
use flexvd_mbd::equilibrium::{Dof, HeldDof};
use flexvd_mbd::force::characteristic::PiecewiseLinear;
use flexvd_mbd::force::gravity::Gravity;
use flexvd_mbd::force::spring_damper::SpringDamper;
use flexvd_mbd::joint::JointKind;
use flexvd_mbd::marker::Marker;
use flexvd_mbd::settings::Settings;
use flexvd_mbd::{Model, ModelBuilder};
use nalgebra::{Matrix3, Vector3, Vector4};
use std::sync::Arc;

/// A description that does not fit its modes file (an unknown node set, too many modes, a
/// degenerate spring): the description field and what is wrong. [`BuildError::locate`]
/// adds the file, line and column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct BuildError {
    pub field: String,
    pub message: String,
}

impl BuildError {
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
    /// The located error for the description `text` read from `file`.
    pub fn locate(self, file: &str, text: &str) -> ModelError {
        ModelError::at_path(file, text, &self.field, self.message)
    }
}

/// How the chassis is modelled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChassisModel {
    /// FFRF body with the description's number of modes (or this many, if given).
    Flexible { modes: Option<usize> },
    /// A part-1 rigid body with the chassis' mass and inertia (from the invariants).
    Rigid,
}

/// Indices of one wheel's parts in the model.
#[derive(Debug, Clone)]
pub struct WheelParts {
    pub name: String,
    pub body: usize,
    pub centre_marker: usize,
    pub spring: usize,
    pub tire: usize,
    pub spring_chassis_marker: usize,
    pub spring_arm_marker: usize,
    pub pivot_marker: usize,
    /// The revolute joint at the pivot, and the chassis mesh nodes of the pivot and the
    /// spring tower (where the chassis loads of `crate::chassis_loads` act).
    pub pivot_joint: usize,
    pub pivot_node: usize,
    pub spring_node: usize,
    /// Spring length at the design position, the chosen free length and preload (N,
    /// tension positive), as compiled.
    pub design_length: f64,
    pub free_length: f64,
    pub preload: f64,
    /// Copies of the compiled elements, for evaluating their signals.
    pub spring_element: SpringDamper,
    pub tire_element: Tire,
}

/// The compiled vehicle: the model and where its parts are.
#[derive(Debug)]
pub struct Vehicle {
    pub model: Model,
    pub chassis: usize,
    pub n_modes: usize,
    pub wheels: Vec<WheelParts>,
    /// Markers on the deflection nodes A and B, and the node indices.
    pub deflection_markers: [usize; 2],
    pub deflection_nodes: [usize; 2],
    pub road: Arc<Road>,
    pub description: VehicleDescription,
    /// The modes file's chassis input hash.
    pub modes_input_hash: String,
    pub chassis_mass: f64,
    /// Estimated static tire deflection of each wheel, `sqrt(F / k)` with the corner load
    /// `F` [m]: the equilibrium's starting guess (at zero deflection a quadratic tire has
    /// zero stiffness and Newton's first step would be unbounded).
    pub static_tire_deflection: Vec<f64>,
    /// A copy of the flexible chassis body (None for a rigid chassis).
    pub flexible: Option<FlexibleBody>,
    /// The description's `seat_points`, compiled.
    pub chassis_points: Vec<ChassisPoint>,
}

impl Vehicle {
    /// Moves the model out, to hand it to the [`flexvd_mbd::Solver`] without building it
    /// twice, leaving an empty model (no bodies) in its place until it is given back
    /// (`vehicle.model = solver.into_model()`): meanwhile only the vehicle's own parts
    /// (wheels, points, road, description) are to be read from `self`. The sample-time
    /// code (`run`, `signals`, `chassis_loads`, the log's samples) reads the model from the
    /// sample; the log's metadata (`McapLog::create`) and the linear analysis read
    /// `self.model`, so they come before or after.
    pub fn take_model(&mut self) -> Model {
        let empty = ModelBuilder::new(&self.model.name).build();
        std::mem::replace(&mut self.model, empty)
    }
}

fn marker(name: &str, body: Option<usize>, point: Vector3<f64>, z: Vector3<f64>) -> Marker {
    let z = z.normalize();
    let t = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (t - z * z.dot(&t)).normalize();
    Marker {
        name: name.into(),
        body,
        point,
        axes: Matrix3::from_columns(&[x, z.cross(&x), z]),
        node: None,
    }
}

/// Compiles the vehicle. Errors name the description field.
pub fn build(
    desc: &VehicleDescription,
    modes: &ModesFile,
    chassis_model: ChassisModel,
) -> Result<Vehicle, BuildError> {
    let mesh = &modes.mesh;
    let node_of = |set: &str, field: &str| -> Result<usize, BuildError> {
        mesh.node_set(set)
            .and_then(|s| s.nodes.first().copied())
            .ok_or_else(|| {
                BuildError::new(field, format!(
                    "node set '{set}' not found (or empty) in the modes file's mesh (it has: {})",
                    mesh.node_sets
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    };
    let origin = Vector3::from(modes.body_origin);
    let velocity = Vector3::from(desc.velocity);
    let mut settings = Settings {
        integrator: desc.integrator.clone(),
        output: desc.output.clone(),
        run: desc.run.clone(),
        equilibrium_hold: vec![],
    };
    // Neutral DOFs at rest on level ground: horizontal position and heading (about Y, up).
    for dof in [Dof::X, Dof::Z, Dof::RotY] {
        settings.equilibrium_hold.push(HeldDof {
            body: "chassis".into(),
            dof,
        });
    }
    let mut b = ModelBuilder::new(&desc.name);
    b.settings(settings);

    let th0 = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let mut flexible = None;
    let (chassis, n_modes, node_marker): (usize, usize, bool) = match chassis_model {
        ChassisModel::Flexible { modes: nm } => {
            let nm = nm.unwrap_or(desc.chassis.modes);
            let body = FlexibleBody::from_modes_file(modes, Some(nm), desc.chassis.damping)
                .map_err(|e| BuildError::new("chassis.modes", e))?;
            let mut q = vec![0.0; 7 + nm];
            let mut qd = vec![0.0; 7 + nm];
            q[..3].copy_from_slice(origin.as_slice());
            q[3] = 1.0;
            qd[..3].copy_from_slice(velocity.as_slice());
            flexible = Some(body.clone());
            (b.add_body("chassis", Box::new(body), &q, &qd), nm, true)
        }
        ChassisModel::Rigid => {
            let inv = &modes.invariants;
            let x00 = Matrix3::from_fn(|i, j| inv.x00[i][j]);
            let s0 = Vector3::from(inv.s0);
            // Inertia about the centre of mass: shift X00 to the centroid (s0 ~ 0).
            let xc = x00 - s0 * s0.transpose() / inv.mass;
            let inertia = Matrix3::identity() * xc.trace() - xc;
            let body = RigidBody {
                mass: inv.mass,
                inertia,
            };
            let c = origin + s0 / inv.mass;
            (
                b.add_rigid_body("chassis", body, c, th0, velocity, Vector3::zeros()),
                0,
                false,
            )
        }
    };
    // Body-frame point of a chassis node (the rigid chassis frame sits at the same origin
    // up to s0/m, which is round-off).
    let chassis_marker = |name: &str, node: usize, z: Vector3<f64>| {
        let x = Vector3::from(mesh.nodes[node].position) - origin;
        let mut m = marker(name, Some(chassis), x, z);
        if node_marker {
            m.node = Some(node);
        }
        m
    };

    let mut features = vec![];
    for (i, f) in desc.road.features.iter().enumerate() {
        features.push(f.build().ok_or_else(|| {
            BuildError::new(
                format!("road.features[{i}].file"),
                "the measured profile was not read (vehicle::load_file or RoadDescription::load_files reads it)",
            )
        })?);
    }
    let road = Arc::new(Road {
        ground_height: desc.road.ground_height,
        features,
    });

    let g = Vector3::from(desc.gravity);
    let centres: Vec<Vector3<f64>> = desc
        .wheels
        .iter()
        .map(|w| Vector3::from(w.centre))
        .collect();
    let shares = statics::vehicle_shares(desc, modes.invariants.mass, origin);

    let mut wheels = vec![];
    let mut static_tire_deflection = vec![];
    for (i, w) in desc.wheels.iter().enumerate() {
        static_tire_deflection.push(((shares[i] + w.mass * g.norm()) / w.tire.stiffness).sqrt());
        let field = |f: &str| format!("wheels[{i}].{f}");
        let centre = centres[i];
        let axis = Vector3::from(w.axis).normalize();
        let body = b.add_rigid_body(
            &format!("arm_{}", w.name),
            RigidBody {
                mass: w.mass,
                inertia: Matrix3::from_diagonal(&Vector3::from(w.inertia)),
            },
            centre,
            th0,
            velocity,
            Vector3::zeros(),
        );
        let pivot_node = node_of(&w.pivot, &field("pivot"))?;
        let pivot = Vector3::from(mesh.nodes[pivot_node].position);
        let pivot_marker = b.add_marker(chassis_marker(
            &format!("pivot_{}", w.name),
            pivot_node,
            axis,
        ));
        let arm_pivot = b.add_marker(marker(
            &format!("arm_pivot_{}", w.name),
            Some(body),
            pivot - centre,
            axis,
        ));
        let pivot_joint = b.add_joint(
            &format!("revolute_{}", w.name),
            JointKind::Revolute,
            pivot_marker,
            arm_pivot,
        );
        let spring_node = node_of(&w.spring.chassis_node, &field("spring.chassis_node"))?;
        let top = Vector3::from(mesh.nodes[spring_node].position);
        let bottom = Vector3::from(w.spring.arm_point);
        let design_length = (top - bottom).norm();
        if design_length < 1e-6 {
            return Err(BuildError::new(
                field("spring.arm_point"),
                format!(
                    "{bottom:?} coincides with the chassis mount (node '{}')",
                    w.spring.chassis_node
                ),
            ));
        }
        let spring_chassis_marker = b.add_marker(chassis_marker(
            &format!("spring_top_{}", w.name),
            spring_node,
            axis,
        ));
        let spring_arm_marker = b.add_marker(marker(
            &format!("spring_bottom_{}", w.name),
            Some(body),
            bottom - centre,
            axis,
        ));
        let (free_length, preload) = match w.spring.free_length {
            Some(l) => (l, 0.0),
            None => {
                let c = spring_compression(shares[i], centre, pivot, axis, bottom, top);
                // Equivalent to a free length of design + C / k; kept as a preload so that
                // the stops sit at +-travel about the design position (docs/paper-data.md).
                (design_length, -c)
            }
        };
        let spring_element = SpringDamper {
            name: format!("spring_{}", w.name),
            marker_i: spring_chassis_marker,
            marker_j: spring_arm_marker,
            free_length,
            preload,
            characteristic: PiecewiseLinear {
                stiffness: w.spring.stiffness,
                jounce: w.spring.jounce,
                rebound: w.spring.rebound,
                jounce_factor: w.spring.stop_factor,
                rebound_factor: w.spring.stop_factor,
            },
            damping: w.spring.damping,
        };
        let spring = b.add_force(Box::new(spring_element.clone()));
        let centre_marker = b.add_marker(marker(
            &format!("wheel_centre_{}", w.name),
            Some(body),
            Vector3::zeros(),
            axis,
        ));
        let tire_element = Tire {
            name: format!("tire_{}", w.name),
            marker: centre_marker,
            radius: w.tire.radius,
            stiffness: w.tire.stiffness,
            damping: w.tire.damping,
            kinks: road.kinks(centre.z).into(),
            road: road.clone(),
        };
        let tire = b.add_force(Box::new(tire_element.clone()));
        wheels.push(WheelParts {
            name: w.name.clone(),
            body,
            centre_marker,
            spring,
            tire,
            spring_chassis_marker,
            spring_arm_marker,
            pivot_marker,
            pivot_joint,
            pivot_node,
            spring_node,
            design_length,
            free_length,
            preload,
            spring_element,
            tire_element,
        });
    }
    let na = node_of(&desc.deflection_points[0], "deflection_points[0]")?;
    let nb = node_of(&desc.deflection_points[1], "deflection_points[1]")?;
    let ma = b.add_marker(chassis_marker("point_a", na, Vector3::z()));
    let mb = b.add_marker(chassis_marker("point_b", nb, Vector3::z()));
    let mut chassis_points = vec![];
    for (i, name) in desc.seat_points.iter().enumerate() {
        let node = node_of(name, &format!("seat_points[{i}]"))?;
        chassis_points.push(ChassisPoint {
            name: name.clone(),
            node,
            position: Vector3::from(mesh.nodes[node].position) - origin,
            modes: match &flexible {
                Some(fb) => (0..fb.n_modes())
                    .map(|a| Vector3::from_fn(|k, _| fb.node_mode(node, a, k)))
                    .collect(),
                None => vec![],
            },
        });
    }
    b.add_force(Box::new(Gravity {
        name: "gravity".into(),
        g,
    }));
    Ok(Vehicle {
        model: b.build(),
        chassis,
        n_modes,
        wheels,
        deflection_markers: [ma, mb],
        deflection_nodes: [na, nb],
        road,
        description: desc.clone(),
        modes_input_hash: modes.input_hash.clone(),
        chassis_mass: modes.invariants.mass,
        static_tire_deflection,
        flexible,
        chassis_points,
    })
}
