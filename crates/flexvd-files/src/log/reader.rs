//! Reads a run log back and checks it: every chunk's CRC (before any of its messages is
//! used), the data-section and summary CRCs of a complete file, record lengths against a
//! limit before anything is allocated, and every message against its channel's encoding
//! (JSON, or protobuf through the descriptors the file holds).
//!
//! The outcome is one of three:
//! - complete: footer and end magic present, every CRC verified;
//! - truncated: the file is a clean prefix of a log (a killed run): every complete record
//!   is verified and used, `truncated` is set and `stop_reason` says where it ends;
//! - corrupt at byte N: a CRC mismatch, a decompression failure, a bad record or a
//!   message that is not JSON or not its protobuf type, reported as
//!   [`LogError::Corrupt`] with the offset of the top-level record that holds it.
//!
//! The top-level record framing (opcode u8, length u64) is walked here, by hand, because
//! the mcap crate's readers report no byte offsets; each record is then handed to the
//! crate's sans-I/O `LinearReader`, which does the CRCs, decompression and parsing.

use super::error::LogError;
use super::proto;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor, ReflectMessage};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

const OP_FOOTER: u8 = 0x02;
const OP_CHUNK: u8 = 0x06;
const OP_DATA_END: u8 = 0x0F;

/// Bounds on what a log may make the reader allocate.
#[derive(Debug, Clone, Copy)]
pub struct ReadLimits {
    /// Largest record (compressed or decompressed chunk, metadata) accepted [bytes]. vdyn's
    /// chunks are 128 KiB and its metadata a few KiB; 64 MiB leaves room for any vehicle.
    pub max_record: u64,
}

impl Default for ReadLimits {
    fn default() -> Self {
        ReadLimits {
            max_record: 64 << 20,
        }
    }
}

#[derive(Debug, Default)]
pub struct LogContents {
    /// Every message of the run's channels, decoded (JSON or protobuf, as the channel's
    /// encoding is) into the JSON encoding's values, by topic, in file order.
    pub messages: BTreeMap<String, Vec<Value>>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The file ends before its footer (a killed run): what precedes was verified and read.
    pub truncated: bool,
    /// Where and how a truncated file ends.
    pub stop_reason: Option<String>,
}

/// Reads and verifies the log at `path`.
pub fn read_log(path: &Path) -> Result<LogContents, LogError> {
    let f = std::fs::File::open(path).map_err(|source| LogError::Io {
        path: path.to_owned(),
        action: "cannot read".into(),
        source,
    })?;
    read_from(path, std::io::BufReader::new(f), ReadLimits::default())
}

/// Reads and verifies a log held in memory; `path` is only used in messages.
pub fn read_log_bytes(
    path: &Path,
    bytes: &[u8],
    limits: ReadLimits,
) -> Result<LogContents, LogError> {
    read_from(path, bytes, limits)
}

/// Reads up to `buf.len()` bytes; fewer only at the end of the input.
fn read_full(path: &Path, r: &mut impl Read, buf: &mut [u8]) -> Result<usize, LogError> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(source) => {
                return Err(LogError::Io {
                    path: path.to_owned(),
                    action: "cannot read".into(),
                    source,
                });
            }
        }
    }
    Ok(n)
}

struct State<'p> {
    path: &'p Path,
    /// The run's channels: topic, and the message type of a protobuf one (`None`: JSON).
    channels: BTreeMap<u16, (String, Option<MessageDescriptor>)>,
    /// The message types of the protobuf schemas of the run (`flexvd.*`), from the
    /// descriptors the schema records hold; other schemas are not kept.
    schemas: BTreeMap<u16, MessageDescriptor>,
    /// Channels of another encoding (not the run's data): their messages are skipped.
    skipped: std::collections::BTreeSet<u16>,
    out: LogContents,
}

impl State<'_> {
    fn corrupt(&self, offset: u64, reason: impl Into<String>) -> LogError {
        LogError::Corrupt {
            path: self.path.to_owned(),
            offset,
            reason: reason.into(),
        }
    }

    /// Feeds `bytes` to the linear reader and handles every record it yields.
    fn feed(&mut self, lr: &mut LinearReader, bytes: &[u8], offset: u64) -> Result<(), LogError> {
        if !bytes.is_empty() {
            lr.insert(bytes.len()).copy_from_slice(bytes);
        }
        // notify_read(0) is the end of the input.
        lr.notify_read(bytes.len());
        loop {
            match lr.next_event() {
                None | Some(Ok(LinearReadEvent::ReadRequest(_))) => return Ok(()),
                Some(Err(mcap::McapError::BadDataCrc { saved, calculated })) => {
                    // Chunks carry their own CRCs (all verified by now): the damage is in
                    // a record outside them, somewhere before this one.
                    return Err(self.corrupt(
                        offset,
                        format!(
                            "data section CRC mismatch (stored {saved:08x}, computed {calculated:08x}): a record before this byte, outside the chunks, was changed"
                        ),
                    ));
                }
                Some(Err(e)) => return Err(self.corrupt(offset, e.to_string())),
                Some(Ok(LinearReadEvent::Record { data, opcode })) => {
                    attachment_fits(opcode, data).map_err(|m| self.corrupt(offset, m))?;
                    let rec = mcap::parse_record(opcode, data)
                        .map_err(|e| self.corrupt(offset, e.to_string()))?;
                    self.record(rec, offset)?;
                }
            }
        }
    }

    fn record(&mut self, rec: Record<'_>, offset: u64) -> Result<(), LogError> {
        match rec {
            // The run's protobuf schemas: their message types, from the file's own
            // descriptors (so a log decodes with the schemas it was written with).
            Record::Schema { header, data }
                if header.encoding == proto::SCHEMA_ENCODING
                    && header.name.starts_with(RUN_SCHEMA_PREFIX) =>
            {
                let m = run_message_type(&header.name, &data)
                    .map_err(|e| self.corrupt(offset, format!("schema {}: {e}", header.name)))?;
                self.schemas.insert(header.id, m);
            }
            // The run's data are its JSON channels and its protobuf channels of a
            // `flexvd.*` schema; other channels (a Foxglove scene added by vpost
            // --foxglove, protobuf of `foxglove.*` schemas) are skipped, not decoded.
            Record::Channel(c) if c.message_encoding == "json" => {
                self.channels.insert(c.id, (c.topic, None));
            }
            Record::Channel(c) => match self.schemas.get(&c.schema_id) {
                Some(m) if c.message_encoding == proto::MESSAGE_ENCODING => {
                    let m = m.clone();
                    self.channels.insert(c.id, (c.topic, Some(m)));
                }
                // A channel of the run's protobuf schemas in another encoding: not a log
                // any vdyn writes, and its data would be missing without a word.
                Some(m) => {
                    return Err(self.corrupt(
                        offset,
                        format!(
                            "channel {} of protobuf schema {} has message encoding {:?}",
                            c.topic,
                            m.full_name(),
                            c.message_encoding
                        ),
                    ));
                }
                None => {
                    self.skipped.insert(c.id);
                }
            },
            Record::Message { header, .. } if self.skipped.contains(&header.channel_id) => {}
            Record::Message { header, data } => {
                let Some((topic, kind)) = self.channels.get(&header.channel_id) else {
                    return Err(self.corrupt(
                        offset,
                        format!("message on unknown channel {}", header.channel_id),
                    ));
                };
                let v: Value = match kind {
                    None => serde_json::from_slice(&data).map_err(|e| {
                        self.corrupt(offset, format!("message on {topic} is not JSON: {e}"))
                    })?,
                    Some(m) => {
                        let msg = DynamicMessage::decode(m.clone(), &*data).map_err(|e| {
                            self.corrupt(
                                offset,
                                format!("message on {topic} is not a {}: {e}", m.full_name()),
                            )
                        })?;
                        message_value(&msg)
                    }
                };
                let topic = topic.clone();
                self.out.messages.entry(topic).or_default().push(v);
            }
            Record::Metadata(m) => {
                self.out.metadata.insert(m.name, m.metadata);
            }
            _ => {}
        }
        Ok(())
    }
}

/// The schema names of the run's own messages (`proto/flexvd.proto`'s package).
const RUN_SCHEMA_PREFIX: &str = "flexvd.";

/// Fields of one message type of a run schema, at most (vdyn's widest has 8).
const MAX_FIELDS: usize = 64;
/// Nesting of message types in a run schema, at most (vdyn's: 2, e.g. `Forces.Spring`).
const MAX_DEPTH: usize = 4;

/// The message type `name` of a run schema's descriptor set `data`. vdyn's own set (every
/// log vdyn writes) is decoded once per process; another one (another version's) is
/// decoded with prost-reflect, whose panics on some malformed sets are caught and
/// reported ([`decode_quietly`]), and must have the shape of a run schema: at most
/// [`MAX_FIELDS`] fields per type and message types nested at most [`MAX_DEPTH`] deep (so
/// no recursive type): what a message decodes into is then bounded by its bytes times
/// [`MAX_FIELDS`].
fn run_message_type(name: &str, data: &[u8]) -> Result<MessageDescriptor, String> {
    static OURS: std::sync::OnceLock<DescriptorPool> = std::sync::OnceLock::new();
    let pool = if data == proto::DESCRIPTOR_SET {
        OURS.get_or_init(|| {
            DescriptorPool::decode(proto::DESCRIPTOR_SET).expect("tests/proto_schema.rs")
        })
        .clone()
    } else {
        decode_quietly(data)
            .ok_or_else(|| "not a valid protobuf descriptor set (the decoder failed)".to_string())?
            .map_err(|e| format!("not a protobuf descriptor set: {e}"))?
    };
    let m = pool
        .get_message_by_name(name)
        .ok_or_else(|| "its descriptor set has no message of that name".to_string())?;
    check_shape(&m, 1, &mut BTreeMap::new())?;
    Ok(m)
}

thread_local! {
    /// Set while this thread decodes a file's descriptor set ([`decode_quietly`]).
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `DescriptorPool::decode`, with a panic inside it (prost-reflect 0.16 panics while
/// describing some errors of malformed sets) caught and not printed: `None` then. The
/// process' panic hook is wrapped once to stay silent on this thread during the call
/// only; every other panic is reported as before.
fn decode_quietly(data: &[u8]) -> Option<Result<DescriptorPool, prost_reflect::DescriptorError>> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                previous(info)
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let r = std::panic::catch_unwind(|| DescriptorPool::decode(data));
    QUIET.with(|q| q.set(false));
    r.ok()
}

/// `checked`: the types found to fit, each with the deepest level it was checked at (it
/// then fits at every shallower one): each type is walked at most `MAX_DEPTH` times.
fn check_shape(
    m: &MessageDescriptor,
    depth: usize,
    checked: &mut BTreeMap<String, usize>,
) -> Result<(), String> {
    if checked.get(m.full_name()).is_some_and(|&d| d >= depth) {
        return Ok(());
    }
    if m.fields().len() > MAX_FIELDS {
        return Err(format!(
            "message type {} has {} fields: a run schema has at most {MAX_FIELDS}",
            m.full_name(),
            m.fields().len()
        ));
    }
    for f in m.fields() {
        if let prost_reflect::Kind::Message(sub) = f.kind() {
            if depth >= MAX_DEPTH {
                return Err(format!(
                    "message type {} nests message types more than {MAX_DEPTH} deep (or itself)",
                    m.full_name()
                ));
            }
            check_shape(&sub, depth + 1, checked)?;
        }
    }
    checked.insert(m.full_name().to_owned(), depth);
    Ok(())
}

/// A protobuf message as the JSON encoding's value: every field of its type by name
/// (absent ones at their defaults, as vdyn writes every field; an absent singular message
/// field, which vdyn's schemas do not have, as `null`), `f64` numbers (`null` for a
/// non-finite one, as JSON has it), unsigned integers, strings, arrays, objects. So
/// readers see the same values from either encoding, the written bits.
fn message_value(m: &DynamicMessage) -> Value {
    let mut out = serde_json::Map::new();
    for f in m.descriptor().fields() {
        let singular_message = !f.is_list() && !f.is_map() && f.kind().as_message().is_some();
        let v = if singular_message && !m.has_field(&f) {
            Value::Null
        } else {
            field_value(&m.get_field(&f))
        };
        out.insert(f.name().to_owned(), v);
    }
    Value::Object(out)
}

fn field_value(v: &prost_reflect::Value) -> Value {
    use prost_reflect::Value as P;
    match v {
        P::F64(x) => serde_json::Number::from_f64(*x).map_or(Value::Null, Value::Number),
        P::F32(x) => serde_json::Number::from_f64(f64::from(*x)).map_or(Value::Null, Value::Number),
        P::U64(x) => Value::from(*x),
        P::U32(x) => Value::from(*x),
        P::I64(x) => Value::from(*x),
        P::I32(x) | P::EnumNumber(x) => Value::from(*x),
        P::Bool(x) => Value::Bool(*x),
        P::String(x) => Value::String(x.clone()),
        P::Bytes(x) => Value::Array(x.iter().map(|b| Value::from(*b)).collect()),
        P::List(l) => Value::Array(l.iter().map(field_value).collect()),
        P::Message(m) => message_value(m),
        P::Map(m) => Value::Object(
            m.iter()
                .map(|(k, v)| (map_key(k), field_value(v)))
                .collect(),
        ),
    }
}

fn map_key(k: &prost_reflect::MapKey) -> String {
    use prost_reflect::MapKey as K;
    match k {
        K::Bool(b) => b.to_string(),
        K::I32(x) => x.to_string(),
        K::I64(x) => x.to_string(),
        K::U32(x) => x.to_string(),
        K::U64(x) => x.to_string(),
        K::String(s) => s.clone(),
    }
}

/// An attachment record's body must hold its header (log and create time, name, media
/// type, data length) and the 4-byte CRC after it. mcap 0.26's `parse_record` slices
/// `body[header_len..len - 4]` without checking this and panics on a short body (found by
/// fuzzing, fuzz/corpus/mcap_log/crash-attachment-short-body); checked here first, by hand
/// because the crate exposes no length check. Other opcodes pass: their lengths are
/// checked by mcap.
fn attachment_fits(opcode: u8, body: &[u8]) -> Result<(), String> {
    if opcode != mcap::records::op::ATTACHMENT {
        return Ok(());
    }
    let u32_at = |at: usize| -> Option<usize> {
        let b = body.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes(b.try_into().ok()?) as usize)
    };
    // log_time, create_time (2 x 8 bytes), then two length-prefixed strings, then the
    // 8-byte data length.
    let header_len = (|| {
        let after_name = 20usize.checked_add(u32_at(16)?)?;
        let after_media = after_name
            .checked_add(4)?
            .checked_add(u32_at(after_name)?)?;
        after_media.checked_add(8)
    })();
    match header_len {
        // A header that does not even parse: mcap reports it as an error.
        None => Ok(()),
        Some(h) if h > body.len() => Ok(()),
        Some(h) if body.len() - h < 4 => Err(format!(
            "attachment record of {} bytes ends inside its header and CRC ({} bytes)",
            body.len(),
            h + 4
        )),
        Some(_) => Ok(()),
    }
}

fn read_from(path: &Path, mut r: impl Read, limits: ReadLimits) -> Result<LogContents, LogError> {
    let mut magic = [0u8; 8];
    let n = read_full(path, &mut r, &mut magic)?;
    if n < 8 || magic != *mcap::MAGIC {
        return Err(LogError::NotMcap {
            path: path.to_owned(),
            found: magic[..n].to_vec(),
        });
    }
    let mut lr = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true)
            .with_record_length_limit(limits.max_record.try_into().unwrap_or(usize::MAX)),
    );
    let mut st = State {
        path,
        channels: BTreeMap::new(),
        schemas: BTreeMap::new(),
        skipped: Default::default(),
        out: LogContents::default(),
    };
    st.feed(&mut lr, &magic, 0)?;
    let mut offset = 8u64;
    let mut body = Vec::new();
    let truncated = |st: &mut State, why: String| {
        st.out.truncated = true;
        st.out.stop_reason = Some(why);
    };
    loop {
        let mut head = [0u8; 9];
        let n = read_full(path, &mut r, &mut head)?;
        if n == 0 {
            truncated(
                &mut st,
                format!("the file ends at byte {offset}, before its footer"),
            );
            break;
        }
        if n < 9 {
            truncated(
                &mut st,
                format!(
                    "the file ends at byte {}, inside a record header",
                    offset + n as u64
                ),
            );
            break;
        }
        let opcode = head[0];
        // The spec lets readers skip unknown opcodes; vdyn writes none, and skipping a
        // record whose opcode byte was damaged would drop data silently.
        if !(0x01..=0x0F).contains(&opcode) {
            return Err(st.corrupt(offset, format!("unknown record opcode 0x{opcode:02x}")));
        }
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        // The MCAP writer starts a chunk with a placeholder length (all ones) and patches
        // it when the chunk is closed: a run killed mid-chunk leaves exactly this.
        if opcode == OP_CHUNK && len == u64::MAX {
            truncated(
                &mut st,
                format!(
                    "the file ends in the chunk being written at byte {offset} (the run was killed)"
                ),
            );
            break;
        }
        if len > limits.max_record {
            return Err(st.corrupt(
                offset,
                format!(
                    "record 0x{opcode:02x} claims {len} bytes, above the limit of {} bytes",
                    limits.max_record
                ),
            ));
        }
        body.clear();
        // The length is bounded above, and read_to_end only grows with bytes present.
        let got = (&mut r)
            .take(len)
            .read_to_end(&mut body)
            .map_err(|source| LogError::Io {
                path: path.to_owned(),
                action: "cannot read".into(),
                source,
            })? as u64;
        if got < len {
            // A killed run never leaves the end magic: a file that ends with it was
            // complete, and a record running past its end has a damaged length.
            if got >= 8 && body[body.len() - 8..] == *mcap::MAGIC {
                return Err(st.corrupt(
                    offset,
                    format!(
                        "record 0x{opcode:02x} claims {len} bytes but only {got} follow, in a file that ends with the MCAP end magic"
                    ),
                ));
            }
            truncated(
                &mut st,
                format!(
                    "the file ends at byte {}, inside a record of {len} bytes starting at byte {offset}",
                    offset + 9 + got
                ),
            );
            break;
        }
        // vdyn always writes CRCs; a zero CRC would switch the check off.
        match opcode {
            OP_CHUNK => match mcap::parse_record(opcode, &body) {
                Ok(Record::Chunk { header, .. }) if header.uncompressed_crc == 0 => {
                    return Err(st.corrupt(offset, "chunk without a CRC"));
                }
                Ok(_) => {}
                Err(e) => return Err(st.corrupt(offset, e.to_string())),
            },
            OP_DATA_END => match mcap::parse_record(opcode, &body) {
                Ok(Record::DataEnd(d)) if d.data_section_crc == 0 => {
                    return Err(st.corrupt(offset, "data section without a CRC"));
                }
                Ok(_) => {}
                Err(e) => return Err(st.corrupt(offset, e.to_string())),
            },
            _ => {}
        }
        let mut rec = Vec::with_capacity(9 + body.len());
        rec.extend_from_slice(&head);
        rec.extend_from_slice(&body);
        st.feed(&mut lr, &rec, offset)?;
        offset += 9 + len;
        if opcode == OP_FOOTER {
            let mut end = [0u8; 8];
            let n = read_full(path, &mut r, &mut end)?;
            if n < 8 {
                truncated(
                    &mut st,
                    format!(
                        "the file ends at byte {}, inside the end magic",
                        offset + n as u64
                    ),
                );
                break;
            }
            st.feed(&mut lr, &end, offset)?;
            let mut extra = [0u8; 1];
            if read_full(path, &mut r, &mut extra)? != 0 {
                return Err(st.corrupt(offset + 8, "bytes after the end magic"));
            }
            st.feed(&mut lr, &[], offset + 8)?;
            break;
        }
    }
    Ok(st.out)
}
