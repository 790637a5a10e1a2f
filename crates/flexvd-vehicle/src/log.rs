//! What a vehicle run puts into its log: the metadata records built from the compiled
//! vehicle and one message per channel per output sample built from its signals. The log
//! contract itself (channels, schemas, writer, reader) is `flexvd_files::log`
//! (docs/mcap-channels.md); this module only fills it.

use crate::signals::Signals;
use crate::vehicle::Vehicle;
use flexvd_files::log::proto::Proto;
use flexvd_files::log::{Channel, DeferredSample, LogError, LogWriter, Messages};
use flexvd_files::road_profile::{self, RoadProfile, TrackProfile};
use flexvd_mbd::Sample;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use flexvd_files::log::{
    FLUSH_EVERY, LogContents, LogEncoding, RunStatus, partial_path, read_log,
};

/// The run's metadata records that do not come from the vehicle itself.
#[derive(Debug, Clone, Default)]
pub struct LogMetadata {
    pub vehicle_file: String,
    pub vehicle_text: String,
    pub modes_path: String,
    /// `ModesFile::content_hash` of the modes file the run used.
    pub modes_content_hash: String,
    pub versions: BTreeMap<String, String>,
    pub extra_settings: BTreeMap<String, String>,
    /// The channels' message encoding (default protobuf).
    pub encoding: LogEncoding,
}

/// A vehicle run's log (written as `NAME.partial` until it completes; see
/// `flexvd_files::log::writer`). Each output sample's numbers are copied into a
/// [`SampleRecord`] and encoded on the log's writer thread, off the run's thread.
pub struct McapLog {
    writer: LogWriter,
    /// The messages' names, from the first sample's model (fixed for a run).
    names: Option<Arc<SampleNames>>,
}

impl McapLog {
    pub fn create(path: &Path, vehicle: &Vehicle, meta: &LogMetadata) -> Result<Self, LogError> {
        let mut writer = LogWriter::create_with_encoding(
            path,
            &format!("flexvd-vehicle {}", env!("CARGO_PKG_VERSION")),
            &metadata(vehicle, meta),
            meta.encoding,
        )?;
        let profile = road_profile(vehicle);
        match meta.encoding {
            LogEncoding::Json => writer.put(Channel::RoadProfile, 0.0, &profile.to_message())?,
            LogEncoding::Protobuf => {
                writer.put_message(Channel::RoadProfile, 0.0, &road_profile_proto(&profile))?
            }
        }
        Ok(Self {
            writer,
            names: None,
        })
    }

    /// The file being written.
    pub fn partial(&self) -> &Path {
        self.writer.partial()
    }

    /// Logs one output sample on every data channel: hands a copy of its numbers to the
    /// writer thread, which encodes and writes them. An error of the writer thread (a
    /// full disk; an encoding error) comes back at a later sample.
    pub fn write_sample(&mut self, v: &Vehicle, s: &Sample, sig: &Signals) -> Result<(), LogError> {
        let names = self
            .names
            .get_or_insert_with(|| Arc::new(SampleNames::new(v, s.model)));
        let mut record = self
            .writer
            .spare_sample::<SampleRecord>()
            .unwrap_or_default();
        record.fill(names, v, s, sig);
        record.encoding = self.writer.encoding();
        self.writer.put_sample(record);
        self.writer.end_sample()
    }

    /// Writes the final status and the summary section; a completed run's log is renamed
    /// to its final name. Returns where the log is.
    pub fn finish(self, t: f64, status: RunStatus, message: &str) -> Result<PathBuf, LogError> {
        self.writer.finish(t, status, message)
    }
}

/// The data channels of one output sample, in the order the log writes them.
pub const SAMPLE_CHANNELS: [Channel; 7] = [
    Channel::State,
    Channel::Chassis,
    Channel::Forces,
    Channel::Energy,
    Channel::Diagnostics,
    Channel::ChassisPoints,
    Channel::ChassisLoads,
];

/// The names in a sample's messages, the same for every sample of a run.
#[derive(Debug, Default)]
pub struct SampleNames {
    /// Per wheel: its spring's and its tire's force element names.
    springs: Vec<String>,
    tires: Vec<String>,
    /// Per chassis point: name and node.
    points: Vec<(String, usize)>,
}

impl SampleNames {
    /// The names of `v`'s wheels and chassis points, as the samples' `model` calls them.
    pub fn new(v: &Vehicle, model: &flexvd_mbd::Model) -> Self {
        Self {
            springs: v
                .wheels
                .iter()
                .map(|w| model.forces[w.spring].name().to_owned())
                .collect(),
            tires: v
                .wheels
                .iter()
                .map(|w| model.forces[w.tire].name().to_owned())
                .collect(),
            points: v
                .chassis_points
                .iter()
                .map(|p| (p.name.clone(), p.node))
                .collect(),
        }
    }
}

/// One output sample's numbers, copied out of the solver's data so that its messages can
/// be encoded elsewhere (on the log's writer thread), and encoded as compact JSON written
/// by hand ([`Json`]). The bytes are the ones the former `json!` trees gave: serde_json's
/// `Value` objects are sorted maps (the workspace does not switch on its `preserve_order`
/// feature), so every message writes its keys in bytewise-sorted order ("R" before
/// "ab_deflection"); the numbers go through serde_json's own formatters (shortest
/// round-trip `f64`, `null` for a non-finite value, integers as integers).
/// `tests/log_encoding.rs` compares the bytes with the old trees'. Reused from sample to
/// sample: [`Self::fill`] keeps the buffers' capacity.
#[derive(Debug, Default)]
pub struct SampleRecord {
    names: Arc<SampleNames>,
    t: f64,
    q: Vec<f64>,
    qdot: Vec<f64>,
    lambda: Vec<f64>,
    /// The chassis' coordinates in `q`.
    chassis: std::ops::Range<usize>,
    sig: Signals,
    /// Which encoding the writer thread uses ([`DeferredSample::encode`]).
    encoding: LogEncoding,
}

impl SampleRecord {
    /// Copies what the messages of sample `s` with signals `sig` need.
    pub fn fill(&mut self, names: &Arc<SampleNames>, v: &Vehicle, s: &Sample, sig: &Signals) {
        if !Arc::ptr_eq(&self.names, names) {
            self.names = Arc::clone(names);
        }
        let d = s.data;
        self.t = s.t;
        copy(&mut self.q, d.q.as_slice());
        copy(&mut self.qdot, d.qdot.as_slice());
        copy(&mut self.lambda, d.lambda.as_slice());
        // The sample's model (the solver's): the vehicle may have handed its own over.
        self.chassis = s.model.bodies[v.chassis].range();
        self.sig.copy_from(sig);
    }

    /// Appends the sample's messages, one per data channel in [`SAMPLE_CHANNELS`] order.
    pub fn encode_into(&self, out: &mut Messages) -> serde_json::Result<()> {
        let t = self.t;
        let sig = &self.sig;
        let names = &*self.names;
        let q = &self.q[self.chassis.clone()];
        let qd = &self.qdot[self.chassis.clone()];
        let e = &sig.energy;
        out.push_with(Channel::State, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"lambda\":");
            j.nums(&self.lambda);
            j.raw(",\"q\":");
            j.nums(&self.q);
            j.raw(",\"qdot\":");
            j.nums(&self.qdot);
            j.raw(",\"t\":");
            j.num(t);
            j.raw("}");
            Ok(())
        })?;
        out.push_with(Channel::Chassis, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"R\":");
            j.nums(&q[..3]);
            j.raw(",\"ab_deflection\":");
            j.num(sig.ab_deflection);
            j.raw(",\"com\":");
            j.nums(&sig.chassis_com);
            j.raw(",\"p\":");
            j.nums(&q[7..]);
            j.raw(",\"pdot\":");
            j.nums(&qd[7..]);
            j.raw(",\"t\":");
            j.num(t);
            j.raw(",\"th\":");
            j.nums(&q[3..7]);
            j.raw("}");
            Ok(())
        })?;
        out.push_with(Channel::Forces, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"springs\":[");
            for (k, (name, s)) in names.springs.iter().zip(&sig.springs).enumerate() {
                j.raw(if k == 0 {
                    "{\"length\":"
                } else {
                    ",{\"length\":"
                });
                j.num(s.length);
                j.raw(",\"name\":");
                j.string(name)?;
                j.raw(",\"rate\":");
                j.num(s.rate);
                j.raw(",\"tension\":");
                j.num(s.tension);
                j.raw("}");
            }
            j.raw("],\"t\":");
            j.num(t);
            j.raw(",\"tires\":[");
            for (k, (name, s)) in names.tires.iter().zip(&sig.tires).enumerate() {
                j.raw(if k == 0 {
                    "{\"centre\":"
                } else {
                    ",{\"centre\":"
                });
                j.nums(&s.centre);
                j.raw(",\"force\":");
                j.num(s.force);
                j.raw(",\"name\":");
                j.string(name)?;
                j.raw(",\"penetration\":");
                j.num(s.penetration);
                j.raw(",\"road_height\":");
                j.num(s.road_height);
                j.raw("}");
            }
            j.raw("]}");
            Ok(())
        })?;
        out.push_with(Channel::Energy, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"dissipation_rate\":");
            j.num(e.dissipation_rate);
            j.raw(",\"gravity\":");
            j.num(e.gravity);
            j.raw(",\"kinetic\":");
            j.num(e.kinetic);
            j.raw(",\"springs\":");
            j.num(e.springs);
            j.raw(",\"strain\":");
            j.num(e.strain);
            j.raw(",\"t\":");
            j.num(t);
            j.raw(",\"tires\":");
            j.num(e.tires);
            j.raw(",\"total\":");
            j.num(e.total);
            j.raw("}");
            Ok(())
        })?;
        out.push_with(Channel::Diagnostics, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"normalization_residual\":");
            j.num(sig.normalization_residual);
            j.raw(",\"order\":");
            j.uint(sig.order);
            j.raw(",\"position_residual\":");
            j.num(sig.position_residual);
            j.raw(",\"step_size\":");
            j.num(sig.step_size);
            j.raw(",\"t\":");
            j.num(t);
            j.raw(",\"velocity_residual\":");
            j.num(sig.velocity_residual);
            j.raw("}");
            Ok(())
        })?;
        out.push_with(Channel::ChassisPoints, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"points\":[");
            let points = names.points.iter().zip(&sig.chassis_points);
            for (k, ((name, node), m)) in points.enumerate() {
                j.raw(if k == 0 {
                    "{\"acceleration\":"
                } else {
                    ",{\"acceleration\":"
                });
                j.nums(&m.acceleration);
                j.raw(",\"acceleration_body\":");
                j.nums(&m.acceleration_body);
                j.raw(",\"name\":");
                j.string(name)?;
                j.raw(",\"node\":");
                j.uint(*node);
                j.raw(",\"position\":");
                j.nums(&m.position);
                j.raw(",\"velocity\":");
                j.nums(&m.velocity);
                j.raw(",\"velocity_body\":");
                j.nums(&m.velocity_body);
                j.raw("}");
            }
            j.raw("],\"t\":");
            j.num(t);
            j.raw("}");
            Ok(())
        })?;
        out.push_with(Channel::ChassisLoads, t, |b| {
            let j = &mut Json(b);
            j.raw("{\"loads\":[");
            for (k, l) in sig.chassis_loads.iter().enumerate() {
                j.raw(if k == 0 {
                    "{\"force\":"
                } else {
                    ",{\"force\":"
                });
                j.nums(&l.force);
                j.raw(",\"moment\":");
                j.nums(&l.moment);
                j.raw(",\"name\":");
                j.string(&l.name)?;
                j.raw(",\"node\":");
                j.uint(l.node);
                j.raw("}");
            }
            j.raw("],\"t\":");
            j.num(t);
            j.raw("}");
            Ok(())
        })
    }
}

/// Compact JSON written by hand into a byte buffer, byte for byte what serde_json writes
/// (the former encoding, and `tests/log_encoding.rs` compares with its `json!` trees):
/// numbers through the same formatters serde_json uses (zmij's shortest round-trip `f64`,
/// `null` for a non-finite value; itoa for integers), strings through serde_json itself
/// (its escaping), the keys as literals. Without serde's per-field machinery the paper
/// run's encoding costs about half the instructions (docs/vdyn-performance.md).
struct Json<'a>(&'a mut Vec<u8>);

impl Json<'_> {
    fn raw(&mut self, s: &str) {
        self.0.extend_from_slice(s.as_bytes());
    }
    fn num(&mut self, v: f64) {
        if v.is_finite() {
            self.raw(zmij::Buffer::new().format_finite(v));
        } else {
            self.raw("null");
        }
    }
    fn nums(&mut self, v: &[f64]) {
        self.0.push(b'[');
        for (k, x) in v.iter().enumerate() {
            if k > 0 {
                self.0.push(b',');
            }
            self.num(*x);
        }
        self.0.push(b']');
    }
    fn uint(&mut self, v: usize) {
        self.raw(itoa::Buffer::new().format(v));
    }
    fn string(&mut self, s: &str) -> serde_json::Result<()> {
        serde_json::to_writer(&mut *self.0, s)
    }
}

impl SampleRecord {
    /// Appends the sample's messages in the protobuf encoding (`proto/flexvd.proto` of
    /// flexvd-files; the field numbers are its), one per data channel in
    /// [`SAMPLE_CHANNELS`] order. vdyn's `tests/cli.rs` (`both_log_encodings_...`) reads a
    /// run logged both ways and compares every value, by the crate's reader and by the
    /// Python readers.
    pub fn encode_proto_into(&self, out: &mut Messages) {
        let t = self.t;
        let sig = &self.sig;
        let names = &*self.names;
        let q = &self.q[self.chassis.clone()];
        let qd = &self.qdot[self.chassis.clone()];
        let e = &sig.energy;
        let put = |out: &mut Messages, ch, body: &dyn Fn(&mut Proto<'_>)| {
            let _ = out.push_with(ch, t, |b| {
                body(&mut Proto(b));
                Ok::<(), ()>(())
            });
        };
        // flexvd.State
        put(out, Channel::State, &|p| {
            p.double(1, t);
            p.doubles(2, &self.q);
            p.doubles(3, &self.qdot);
            p.doubles(4, &self.lambda);
        });
        // flexvd.Chassis
        put(out, Channel::Chassis, &|p| {
            p.double(1, t);
            p.doubles(2, &sig.chassis_com);
            p.doubles(3, &q[..3]);
            p.doubles(4, &q[3..7]);
            p.doubles(5, &q[7..]);
            p.doubles(6, &qd[7..]);
            p.double(7, sig.ab_deflection);
        });
        // flexvd.Forces
        put(out, Channel::Forces, &|p| {
            p.double(1, t);
            for (name, s) in names.springs.iter().zip(&sig.springs) {
                p.message(2, |m| {
                    m.string(1, name);
                    m.double(2, s.tension);
                    m.double(3, s.length);
                    m.double(4, s.rate);
                });
            }
            for (name, s) in names.tires.iter().zip(&sig.tires) {
                p.message(3, |m| {
                    m.string(1, name);
                    m.double(2, s.force);
                    m.double(3, s.penetration);
                    m.double(4, s.road_height);
                    m.doubles(5, &s.centre);
                });
            }
        });
        // flexvd.Energy
        put(out, Channel::Energy, &|p| {
            p.double(1, t);
            p.double(2, e.kinetic);
            p.double(3, e.gravity);
            p.double(4, e.springs);
            p.double(5, e.tires);
            p.double(6, e.strain);
            p.double(7, e.total);
            p.double(8, e.dissipation_rate);
        });
        // flexvd.Diagnostics
        put(out, Channel::Diagnostics, &|p| {
            p.double(1, t);
            p.double(2, sig.position_residual);
            p.double(3, sig.velocity_residual);
            p.double(4, sig.normalization_residual);
            p.double(5, sig.step_size);
            p.uint(6, sig.order as u64);
        });
        // flexvd.ChassisPoints
        put(out, Channel::ChassisPoints, &|p| {
            p.double(1, t);
            for ((name, node), m) in names.points.iter().zip(&sig.chassis_points) {
                p.message(2, |pm| {
                    pm.string(1, name);
                    pm.uint(2, *node as u64);
                    pm.doubles(3, &m.position);
                    pm.doubles(4, &m.velocity);
                    pm.doubles(5, &m.acceleration);
                    pm.doubles(6, &m.velocity_body);
                    pm.doubles(7, &m.acceleration_body);
                });
            }
        });
        // flexvd.ChassisLoads
        put(out, Channel::ChassisLoads, &|p| {
            p.double(1, t);
            for l in &sig.chassis_loads {
                p.message(2, |m| {
                    m.string(1, &l.name);
                    m.uint(2, l.node as u64);
                    m.doubles(3, &l.force);
                    m.doubles(4, &l.moment);
                });
            }
        });
    }
}

impl DeferredSample for SampleRecord {
    fn encode(&self, out: &mut Messages) -> Result<(), String> {
        match self.encoding {
            LogEncoding::Json => self.encode_into(out).map_err(|e| e.to_string()),
            LogEncoding::Protobuf => {
                self.encode_proto_into(out);
                Ok(())
            }
        }
    }
}

/// The `/road_profile` message in the protobuf encoding (`flexvd.RoadProfile`).
pub fn road_profile_proto(profile: &RoadProfile) -> Vec<u8> {
    let mut b = Vec::new();
    let p = &mut Proto(&mut b);
    p.double(1, 0.0);
    p.uint(2, road_profile::VERSION as u64);
    for tr in &profile.tracks {
        p.message(3, |m| {
            for w in &tr.wheels {
                m.string(1, w);
            }
            m.double(2, tr.z);
            m.double(3, tr.x_start);
            m.double(4, tr.dx);
            m.doubles(5, &tr.heights);
        });
    }
    b
}

/// `dst` becomes a copy of `src`, in `dst`'s buffer.
fn copy(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// The messages of one sample encoded on the calling thread (the log encodes on its
/// writer thread; the bytes are the same): for tests and other sinks.
#[derive(Debug, Default)]
pub struct SampleEncoder {
    record: SampleRecord,
    messages: Messages,
}

impl SampleEncoder {
    /// Encodes every data channel's message of the sample (replacing the previous ones).
    pub fn encode(&mut self, v: &Vehicle, s: &Sample, sig: &Signals) -> serde_json::Result<()> {
        let names = Arc::new(SampleNames::new(v, s.model));
        self.record.fill(&names, v, s, sig);
        self.messages.clear();
        self.record.encode_into(&mut self.messages)
    }

    /// [`Self::encode`] in the protobuf encoding.
    pub fn encode_proto(&mut self, v: &Vehicle, s: &Sample, sig: &Signals) {
        let names = Arc::new(SampleNames::new(v, s.model));
        self.record.fill(&names, v, s, sig);
        self.messages.clear();
        self.record.encode_proto_into(&mut self.messages)
    }

    /// The messages of the latest [`Self::encode`] or [`Self::encode_proto`], channel by
    /// channel.
    pub fn messages(&self) -> impl Iterator<Item = (Channel, &[u8])> {
        self.messages.iter().map(|(c, _, b)| (c, b))
    }
}

fn metadata(v: &Vehicle, meta: &LogMetadata) -> Vec<(&'static str, BTreeMap<String, String>)> {
    let m = |pairs: Vec<(&str, String)>| -> BTreeMap<String, String> {
        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    };
    let js = |v: &Value| v.to_string();
    let d = &v.description;
    let freqs: Vec<f64> = v
        .flexible
        .as_ref()
        .map(|f| {
            f.omega2
                .iter()
                .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI))
                .collect()
        })
        .unwrap_or_default();
    let s = &v.model.settings;
    // Every value is a JSON text (a number, a boolean, a quoted string or an object with
    // the vehicle file's keys), so a reader parses it instead of guessing.
    let j = |v: Value| v.to_string();
    let mut settings = m(vec![
        ("method", j(json!(s.integrator.method))),
        ("rtol", j(json!(s.integrator.rtol))),
        ("atol", j(json!(s.integrator.atol))),
        ("max_order", j(json!(s.integrator.max_order))),
        ("drift", j(json!(s.integrator.drift))),
        ("sample_rate", j(json!(s.output.sample_rate))),
        ("t_end", j(json!(s.run.t_end))),
        ("equilibrium", j(json!(s.run.equilibrium))),
        ("chassis_damping", j(json!(d.chassis.damping))),
        ("constraint_solve", j(json!(v.model.constraint_solve()))),
    ]);
    settings.extend(meta.extra_settings.clone());
    let bodies: Vec<Value> = v
        .model
        .bodies
        .iter()
        .map(|b| json!({"name": b.name, "kind": b.dynamics.kind(), "offset": b.offset, "n_coords": b.n_coords()}))
        .collect();
    let wheels: Vec<Value> = v
        .wheels
        .iter()
        .map(|w| json!({"name": w.name, "body": v.model.bodies[w.body].name,
                        "spring": v.model.forces[w.spring].name(), "tire": v.model.forces[w.tire].name(),
                        "spring_design_length": w.design_length, "spring_free_length": w.free_length,
                        "spring_preload": w.preload}))
        .collect();
    let joints: Vec<Value> = v
        .model
        .joints
        .iter()
        .map(|j| json!({"name": j.name, "kind": j.kind.name(), "row": j.row, "n_equations": j.n_equations()}))
        .collect();
    vec![
        (
            "vehicle",
            m(vec![
                ("name", d.name.clone()),
                ("file", meta.vehicle_file.clone()),
                ("toml", meta.vehicle_text.clone()),
            ]),
        ),
        (
            "modes",
            m(vec![
                ("path", meta.modes_path.clone()),
                ("input_hash", v.modes_input_hash.clone()),
                ("content_hash", meta.modes_content_hash.clone()),
                ("modes_used", v.n_modes.to_string()),
                ("frequencies_hz", js(&json!(freqs))),
            ]),
        ),
        ("versions", meta.versions.clone()),
        ("settings", settings),
        (
            "model",
            m(vec![
                ("bodies", js(&json!(bodies))),
                ("wheels", js(&json!(wheels))),
                ("joints", js(&json!(joints))),
                ("chassis_body", v.chassis.to_string()),
                ("deflection_nodes", js(&json!(v.deflection_nodes))),
            ]),
        ),
    ]
}

/// Road drawn beyond the wheels' extreme positions over the run [m]: vpost draws the road
/// 3.5 m either side of the chassis origin, which lies between the wheels.
pub const ROAD_PROFILE_MARGIN: f64 = 5.0;

/// The road heights along each wheel track (one track per distinct initial wheel centre
/// Z) over the X the wheels cover at the initial speed in `run.t_end`, plus
/// [`ROAD_PROFILE_MARGIN`] at each end, every [`road_profile::SPACING`] (wider if that
/// gives more than [`road_profile::MAX_SAMPLES`] samples): the log's `/road_profile`
/// channel's one message (docs/mcap-channels.md), so post-processing draws every road kind.
pub fn road_profile(v: &Vehicle) -> RoadProfile {
    let d = &v.description;
    let travel = d.velocity[0] * d.run.t_end;
    let mut tracks: Vec<TrackProfile> = vec![];
    let xs: Vec<f64> = d.wheels.iter().map(|w| w.centre[0]).collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min) + travel.min(0.0);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) + travel.max(0.0);
    if !(lo.is_finite() && hi.is_finite()) {
        return RoadProfile { tracks };
    }
    let (x0, x1) = (lo - ROAD_PROFILE_MARGIN, hi + ROAD_PROFILE_MARGIN);
    let n = (((x1 - x0) / road_profile::SPACING).ceil() as usize)
        .clamp(1, road_profile::MAX_SAMPLES - 1);
    let dx = (x1 - x0) / n as f64;
    for w in &d.wheels {
        let z = w.centre[2];
        if let Some(t) = tracks.iter_mut().find(|t| t.z == z) {
            t.wheels.push(w.name.clone());
            continue;
        }
        let mut t = TrackProfile {
            wheels: vec![w.name.clone()],
            z,
            x_start: x0,
            dx,
            heights: vec![],
        };
        t.heights = (0..=n).map(|i| v.road.height(t.x(i), z).h).collect();
        tracks.push(t);
    }
    RoadProfile { tracks }
}
