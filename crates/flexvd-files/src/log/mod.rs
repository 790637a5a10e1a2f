//! The vdyn run log contract (docs/mcap-channels.md): the channels and their JSON schemas
//! ([`channels`]), the writer that keeps a run's output atomic and locked ([`writer`]) and
//! the reader that checks every CRC and tells a truncated file from a corrupt one
//! ([`reader`]). It knows MCAP and JSON, nothing of vehicles: the dynamics crate fills the
//! messages, the post-processor decodes them.

pub mod channels;
pub mod error;
pub mod proto;
pub mod reader;
pub mod sink;
pub mod writer;

pub use channels::{
    CHANNELS, Channel, RunStatus, TOPIC_CHASSIS, TOPIC_CHASSIS_LOADS, TOPIC_CHASSIS_POINTS,
    TOPIC_DIAGNOSTICS, TOPIC_ENERGY, TOPIC_FORCES, TOPIC_ROAD_PROFILE, TOPIC_STATE, TOPIC_STATUS,
};
pub use error::LogError;
pub use reader::{LogContents, ReadLimits, read_log, read_log_bytes};
pub use sink::PositionedFile;
pub use writer::{DeferredSample, FLUSH_EVERY, LogEncoding, LogWriter, Messages, partial_path};
