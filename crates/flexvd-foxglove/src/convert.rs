//! Writes a copy of a vdyn log with the Foxglove scene added: every schema, channel,
//! message and metadata record of the input (messages restamped `epoch + t`, see
//! [`crate::epoch`]), plus the protobuf channels below, one message set per logged sample
//! at the sample's time, and a `foxglove` metadata record. The output is written to a
//! temporary file beside it and renamed into place; it never replaces the input.
//!
//! | topic | schema |
//! |---|---|
//! | `/tf` | `foxglove.FrameTransform` (one message per edge of the frame tree) |
//! | `/scene/chassis` | `foxglove.SceneUpdate` (true scale) |
//! | `/scene/chassis_magnified` | `foxglove.SceneUpdate` (only when the magnification is not 1) |
//! | `/scene/suspension` | `foxglove.SceneUpdate` (arms, tyres, springs) |
//! | `/scene/road` | `foxglove.SceneUpdate` |

use crate::entities::SceneBuilder;
use crate::epoch::{self, Epoch};
use crate::error::{FoxgloveError, Result};
use flexvd_files::log::PositionedFile;
use flexvd_post::run_log::RunLog;
use flexvd_post::scene::FrameModel;
use foxglove::Encode;
use foxglove::messages::{FrameTransform, SceneUpdate};
use mcap::records::{MessageHeader, Metadata, Record};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const TOPIC_TF: &str = "/tf";
pub const TOPIC_CHASSIS: &str = "/scene/chassis";
pub const TOPIC_CHASSIS_MAGNIFIED: &str = "/scene/chassis_magnified";
pub const TOPIC_SUSPENSION: &str = "/scene/suspension";
pub const TOPIC_ROAD: &str = "/scene/road";
/// Name of the metadata record describing the scene.
pub const METADATA: &str = "foxglove";

/// Chunk size of the output: larger than vdyn's (the scene is ~100 kB per sample).
const CHUNK_SIZE: u64 = 1 << 20;

#[derive(Debug, Clone, Copy)]
pub struct SceneOptions {
    pub epoch: Epoch,
    /// Magnification of the deformation in `/scene/chassis_magnified` (1: none drawn).
    pub magnification: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SceneSummary {
    pub output: PathBuf,
    pub samples: usize,
    pub copied_messages: usize,
    pub scene_messages: usize,
    pub bytes: u64,
}

type Writer = mcap::Writer<PositionedFile>;

struct SceneChannels {
    tf: u16,
    chassis: u16,
    magnified: Option<u16>,
    suspension: u16,
    road: u16,
}

fn add<T: Encode>(w: &mut Writer, topic: &str) -> mcap::McapResult<u16> {
    let s = T::get_schema().expect("well-known schemas carry their schema");
    let sid = w.add_schema(&s.name, &s.encoding, &s.data)?;
    w.add_channel(sid, topic, &T::get_message_encoding(), &BTreeMap::new())
}

fn put<T: Encode>(
    w: &mut Writer,
    channel: u16,
    seq: &mut u32,
    ns: u64,
    msg: &T,
    buf: &mut Vec<u8>,
) -> mcap::McapResult<()> {
    buf.clear();
    msg.encode(buf).expect("a Vec grows as needed");
    *seq += 1;
    w.write_to_known_channel(
        &MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time: ns,
            publish_time: ns,
        },
        &buf[..],
    )
}

/// The Foxglove copy of `log` in `out_dir`, named `<log stem>.foxglove.mcap`; the epoch
/// defaults to the log file's modification time.
pub fn export_log(
    log: &RunLog,
    modes: &flexvd_files::ModesFile,
    out_dir: &Path,
    epoch: Option<Epoch>,
    magnification: f64,
) -> Result<SceneSummary> {
    let model = FrameModel::new(log, modes)?;
    let epoch = match epoch {
        Some(e) => e,
        None => Epoch::of_file(&log.path)?,
    };
    let stem = log
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    let output = out_dir.join(format!("{stem}.foxglove.mcap"));
    write_scene_log(
        &log.path,
        log,
        &model,
        &output,
        &SceneOptions {
            epoch,
            magnification,
        },
    )
}

/// True when `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Writes `output`: the log at `input` (already read as `log`, geometry `model`) with the
/// scene channels added.
pub fn write_scene_log(
    input: &Path,
    log: &RunLog,
    model: &FrameModel,
    output: &Path,
    opts: &SceneOptions,
) -> Result<SceneSummary> {
    let k = opts.magnification;
    if !(k.is_finite() && k >= 0.0) {
        return Err(FoxgloveError::Magnification(k));
    }
    if same_file(input, output) {
        return Err(FoxgloveError::OutputIsInput {
            path: output.to_owned(),
        });
    }
    let bytes = std::fs::read(input).map_err(|source| FoxgloveError::Read {
        path: input.to_owned(),
        source,
    })?;
    let bad = |e: mcap::McapError| FoxgloveError::BadLog {
        path: input.to_owned(),
        message: e.to_string(),
    };
    let werr = |e: mcap::McapError| FoxgloveError::McapWrite {
        path: output.to_owned(),
        message: e.to_string(),
    };
    let wio = |source| FoxgloveError::Write {
        path: output.to_owned(),
        source,
    };
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::NamedTempFile::new_in(&dir).map_err(wio)?;
    let file = tmp.reopen().map_err(wio)?;
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(CHUNK_SIZE))
        .profile("")
        .library(format!("flexvd-foxglove {}", env!("CARGO_PKG_VERSION")))
        .create(PositionedFile::new(file).map_err(wio)?)
        .map_err(werr)?;

    // A killed run's log ends without a footer: read what is complete, as RunLog did.
    let read_opts = mcap::read::Options::IgnoreEndMagic.into();
    for r in mcap::read::LinearReader::new_with_options(&bytes, read_opts).map_err(bad)? {
        match r {
            Ok(Record::Metadata(m)) => w.write_metadata(&m).map_err(werr)?,
            Ok(_) => {}
            Err(_) => break,
        }
    }
    let fx = SceneChannels {
        tf: add::<FrameTransform>(&mut w, TOPIC_TF).map_err(werr)?,
        chassis: add::<SceneUpdate>(&mut w, TOPIC_CHASSIS).map_err(werr)?,
        magnified: if k != 1.0 {
            Some(add::<SceneUpdate>(&mut w, TOPIC_CHASSIS_MAGNIFIED).map_err(werr)?)
        } else {
            None
        },
        suspension: add::<SceneUpdate>(&mut w, TOPIC_SUSPENSION).map_err(werr)?,
        road: add::<SceneUpdate>(&mut w, TOPIC_ROAD).map_err(werr)?,
    };
    let scene_meta = |s: &str| serde_json::to_string(s).expect("a string serializes");
    w.write_metadata(&Metadata {
        name: METADATA.into(),
        // Values are JSON texts (a string is quoted), as every metadata value should be.
        metadata: BTreeMap::from([
            ("epoch".into(), scene_meta(&opts.epoch.to_rfc3339())),
            ("epoch_unix_ns".into(), opts.epoch.unix_ns().to_string()),
            (
                "magnification".into(),
                serde_json::to_string(&k).expect("finite"),
            ),
            ("source".into(), scene_meta(&input.display().to_string())),
            (
                "frames".into(),
                r#"["world","model","chassis","wheel/NAME"]"#.into(),
            ),
            (
                "segments_per_element".into(),
                model.curves.segments.to_string(),
            ),
            (
                "colour_top_m".into(),
                serde_json::to_string(&model.max_deformation).unwrap_or("0".into()),
            ),
        ]),
    })
    .map_err(werr)?;

    let builder = SceneBuilder::new(log, model, k);
    let overflow = |t: f64| FoxgloveError::TimeOverflow {
        path: input.to_owned(),
        t,
    };
    let mut channel_map: BTreeMap<u16, u16> = BTreeMap::new();
    let mut seq = 0u32;
    let mut buf = vec![];
    let mut next = 0usize;
    let mut copied = 0usize;
    let mut scene = 0usize;
    let write_sample =
        |w: &mut Writer, i: usize, seq: &mut u32, buf: &mut Vec<u8>| -> Result<usize> {
            let t = log.t[i];
            let ns = opts.epoch.at(t).ok_or_else(|| overflow(t))?;
            let s = builder.sample(i, epoch::timestamp(ns));
            let mut n = 0;
            for tf in &s.transforms {
                put(w, fx.tf, seq, ns, tf, buf).map_err(werr)?;
                n += 1;
            }
            put(w, fx.chassis, seq, ns, &s.chassis, buf).map_err(werr)?;
            if let (Some(c), Some(m)) = (fx.magnified, &s.magnified) {
                put(w, c, seq, ns, m, buf).map_err(werr)?;
                n += 1;
            }
            put(w, fx.suspension, seq, ns, &s.suspension, buf).map_err(werr)?;
            put(w, fx.road, seq, ns, &s.road, buf).map_err(werr)?;
            Ok(n + 3)
        };
    for m in mcap::MessageStream::new_with_options(&bytes, read_opts).map_err(bad)? {
        // The stream's first error is where a cut-short log ends; RunLog stopped there too.
        let Ok(m) = m else { break };
        // Scene of every sample at or before this message, so the file stays in time order.
        while next < log.t.len() && epoch::sim_ns(log.t[next]) <= m.log_time {
            scene += write_sample(&mut w, next, &mut seq, &mut buf)?;
            next += 1;
        }
        let id = match channel_map.get(&m.channel.id) {
            Some(&id) => id,
            None => {
                let sid = match &m.channel.schema {
                    Some(s) => w.add_schema(&s.name, &s.encoding, &s.data).map_err(werr)?,
                    None => 0,
                };
                let id = w
                    .add_channel(
                        sid,
                        &m.channel.topic,
                        &m.channel.message_encoding,
                        &m.channel.metadata,
                    )
                    .map_err(werr)?;
                channel_map.insert(m.channel.id, id);
                id
            }
        };
        let shift = |ns: u64| {
            opts.epoch
                .shift(ns)
                .ok_or_else(|| overflow(ns as f64 * 1e-9))
        };
        seq += 1;
        w.write_to_known_channel(
            &MessageHeader {
                channel_id: id,
                sequence: seq,
                log_time: shift(m.log_time)?,
                publish_time: shift(m.publish_time)?,
            },
            &m.data,
        )
        .map_err(werr)?;
        copied += 1;
    }
    while next < log.t.len() {
        scene += write_sample(&mut w, next, &mut seq, &mut buf)?;
        next += 1;
    }
    w.finish().map_err(werr)?;
    let file = w
        .into_inner()
        .into_inner()
        .map_err(|e| wio(e.into_error()))?;
    // A temporary file is private (0600); the output is an ordinary file like vdyn's log.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        file.set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(wio)?;
    }
    file.sync_all().map_err(wio)?;
    let bytes = file.metadata().map_err(wio)?.len();
    tmp.persist(output).map_err(|e| wio(e.error))?;
    Ok(SceneSummary {
        output: output.to_owned(),
        samples: log.t.len(),
        copied_messages: copied,
        scene_messages: scene,
        bytes,
    })
}
