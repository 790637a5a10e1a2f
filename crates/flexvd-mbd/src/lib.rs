//! Data-driven constrained multibody dynamics (issue 3; docs/theory.md sections 1, 5, 6, 7).
//!
//! A [`model::Model`] is compiled once from a description (TOML, see `MODEL_FORMAT.md`,
//! or [`model::ModelBuilder`]); a [`data::Data`] holds every per-step buffer. Bodies own
//! coordinate blocks `[R, th, elastic]` behind the [`body::BodyDynamics`] trait (rigid
//! here; the flexible FFRF body of issue 4 plugs in the same way); joints and force
//! elements attach to [`marker::Marker`]s; [`force::ForceElement`] is the extension point
//! for tires and modal damping. [`solver::Solver`] is the API: initialize (optionally
//! from static equilibrium), then step or run with a per-sample callback, using the
//! paper's variable-order Adams PECE ([`integrator::adams`]) or the DOP853 reference
//! from the `differential-equations` crate ([`integrator::reference`]).

pub mod body;
pub mod data;
pub mod description;
pub mod dynamics;
pub mod equilibrium;
pub mod error;
pub mod force;
pub mod integrator;
pub mod joint;
pub mod linalg;
pub mod linearization;
pub mod marker;
pub mod model;
pub mod projection;
pub mod rotation;
pub mod settings;
pub mod solver;
pub mod system;
pub mod tree;

pub use error::{Failure, SolveError};
pub use model::{Model, ModelBuilder};
pub use solver::{Control, InitOptions, Sample, Solver};
pub use tree::ConstraintSolver;
