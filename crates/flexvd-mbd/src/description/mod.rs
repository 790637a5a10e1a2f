//! The human-editable model description (TOML; documented in `MODEL_FORMAT.md`, example
//! in `examples/double_pendulum.toml`): serde structs that mirror the file, and
//! [`load_file`] / [`load_str`], which parse, validate and compile it into a
//! [`crate::Model`]. Every error names the file, line and column, the field path, the bad
//! value and what is expected.

mod compile;
mod error;

pub use compile::compile;
pub use error::ModelError;

use crate::equilibrium::HeldDof;
use crate::settings::{IntegratorSettings, OutputSettings, RunSettings};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDescription {
    pub name: String,
    /// Gravitational acceleration (m/s^2, inertial); omitted = no gravity.
    pub gravity: Option<[f64; 3]>,
    #[serde(default)]
    pub integrator: IntegratorSettings,
    #[serde(default)]
    pub output: OutputSettings,
    #[serde(default)]
    pub run: RunSettings,
    #[serde(default)]
    pub bodies: Vec<BodyDescription>,
    #[serde(default)]
    pub markers: Vec<MarkerDescription>,
    #[serde(default)]
    pub joints: Vec<JointDescription>,
    #[serde(default)]
    pub springs: Vec<SpringDescription>,
    #[serde(default)]
    pub equilibrium_hold: Vec<HeldDof>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDescription {
    pub name: String,
    /// kg, > 0.
    pub mass: f64,
    /// Inertia tensor about the centre of mass in the body frame (kg m^2), symmetric
    /// positive definite, as three rows.
    pub inertia: [[f64; 3]; 3],
    /// Centre of mass (m, inertial).
    pub position: [f64; 3],
    #[serde(default)]
    pub orientation: Option<Orientation>,
    /// m/s, inertial.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// rad/s, inertial frame.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
}

/// Body orientation: Euler parameters, or an axis with an angle that carries its unit.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orientation {
    pub euler_parameters: Option<[f64; 4]>,
    pub axis: Option<[f64; 3]>,
    pub angle_deg: Option<f64>,
    pub angle_rad: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerDescription {
    pub name: String,
    /// A body name or "ground".
    pub body: String,
    /// Position in the body frame (m)...
    pub position: Option<[f64; 3]>,
    /// ...or in the inertial frame at the initial configuration (m).
    pub global_position: Option<[f64; 3]>,
    /// Joint axis (the marker's z) in the body frame...
    pub axis: Option<[f64; 3]>,
    /// ...or in the inertial frame at the initial configuration.
    pub global_axis: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKindDescription {
    Spherical,
    Revolute,
    Fixed,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    pub name: String,
    pub kind: JointKindDescription,
    pub marker_i: String,
    pub marker_j: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDescription {
    pub name: String,
    pub marker_i: String,
    pub marker_j: String,
    /// N/m, > 0.
    pub stiffness: f64,
    /// N s/m, >= 0.
    #[serde(default)]
    pub damping: f64,
    /// m; omitted = the initial marker distance.
    pub free_length: Option<f64>,
    /// Tension at zero deflection (N; negative = compressive preload).
    #[serde(default)]
    pub preload: f64,
    /// Compression travel before the jounce stop (m); omitted = none.
    pub jounce: Option<f64>,
    /// Extension travel before the rebound stop (m); omitted = none.
    pub rebound: Option<f64>,
    /// Slope beyond the stops as a multiple of the stiffness (default 5, the paper's).
    #[serde(default = "five")]
    pub jounce_factor: f64,
    #[serde(default = "five")]
    pub rebound_factor: f64,
}

fn five() -> f64 {
    5.0
}

/// Load and compile a model file.
pub fn load_file(path: &std::path::Path) -> Result<crate::Model, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::io(path, e))?;
    load_str(&text, &path.display().to_string())
}

/// Parse and compile a model description; `file` names it in messages.
pub fn load_str(text: &str, file: &str) -> Result<crate::Model, ModelError> {
    let de = toml::de::Deserializer::parse(text)
        .map_err(|e| ModelError::from_toml(file, text, "", e))?;
    let desc: ModelDescription = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        ModelError::from_toml(file, text, &path, e.into_inner())
    })?;
    compile(&desc).map_err(|(path, message)| ModelError::at_path(file, text, &path, message))
}
