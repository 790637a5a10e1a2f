//! The protobuf encoding of the log (docs/mcap-channels.md, "Encodings"): what the writer
//! writes reads back, through the descriptors in the file, as the values the JSON
//! encoding gives, with the written bits (non-finite numbers as JSON's null); a message
//! that is not its type's, a schema that is not a descriptor set, and JSON given to a
//! protobuf log are errors that say so; other protobuf channels (a Foxglove scene's) are
//! skipped.

use flexvd_files::log::proto::{DESCRIPTOR_SET, Proto};
use flexvd_files::log::{
    Channel, LogEncoding, LogError, LogWriter, RunStatus, read_log, read_log_bytes,
};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// Awkward numbers: signed zero, a subnormal, the extremes, one not exactly decimal,
/// and the non-finite ones.
const XS: [f64; 9] = [
    -0.0,
    5e-324,
    f64::MAX,
    f64::MIN_POSITIVE,
    0.1 + 0.2,
    -1.0 / 3.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

fn meta() -> Vec<(&'static str, BTreeMap<String, String>)> {
    vec![("model", BTreeMap::from([("bodies".into(), "[]".into())]))]
}

/// A `/state` message with `t` and `q = XS` scaled by `k`, and a `/diagnostics` one with
/// an integer `order`, in the protobuf encoding (flexvd.State, flexvd.Diagnostics).
fn state_proto(t: f64, k: f64) -> Vec<u8> {
    let q: Vec<f64> = XS.iter().map(|x| x * k).collect();
    let mut b = Vec::new();
    let p = &mut Proto(&mut b);
    p.double(1, t);
    p.doubles(2, &q);
    p.doubles(3, &[]);
    p.doubles(4, &[k]);
    b
}

fn diagnostics_proto(t: f64, order: u64) -> Vec<u8> {
    let mut b = Vec::new();
    let p = &mut Proto(&mut b);
    p.double(1, t);
    for f in 2..=5 {
        p.double(f, 0.0);
    }
    p.uint(6, order);
    b
}

/// A number as the JSON encoding has it: `null` when not finite.
fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

#[test]
fn a_protobuf_log_reads_back_with_the_written_bits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut w =
        LogWriter::create_with_encoding(&path, "test", &meta(), LogEncoding::Protobuf).unwrap();
    assert_eq!(w.encoding(), LogEncoding::Protobuf);
    let n = 250; // several chunks and flushes
    for s in 0..n {
        let t = s as f64 * 0.005;
        let k = 1.0 + s as f64;
        w.put_encoded(Channel::State, t, &state_proto(t, k))
            .unwrap();
        w.put_encoded(Channel::Diagnostics, t, &diagnostics_proto(t, s as u64))
            .unwrap();
        w.end_sample().unwrap();
    }
    let at = w
        .finish(1.25, RunStatus::Interrupted, "stopped \"here\"")
        .unwrap();
    let log = read_log(&at).unwrap();
    assert!(!log.truncated);
    let states = &log.messages["/state"];
    assert_eq!(states.len(), n);
    for (s, m) in states.iter().enumerate() {
        let k = 1.0 + s as f64;
        let q: Vec<Value> = XS.iter().map(|x| num(x * k)).collect();
        // The JSON encoding's value, every field present (qdot empty).
        let want = json!({"t": s as f64 * 0.005, "q": q, "qdot": [], "lambda": [k]});
        assert_eq!(m, &want, "sample {s}");
        // The bits themselves, not only equal numbers: -0.0 stays negative.
        for (x, v) in XS.iter().zip(m["q"].as_array().unwrap()) {
            if let Some(v) = v.as_f64() {
                assert_eq!(v.to_bits(), (x * k).to_bits(), "sample {s}");
            }
        }
    }
    let d = &log.messages["/diagnostics"];
    assert_eq!(d[249]["order"], json!(249u64));
    assert!(d[249]["order"].is_u64(), "an integer, as in JSON");
    assert_eq!(
        log.messages["/run_status"],
        vec![json!({"t": 1.25, "status": "interrupted", "message": "stopped \"here\""})]
    );
}

#[test]
fn json_given_to_a_protobuf_log_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut w =
        LogWriter::create_with_encoding(&path, "test", &meta(), LogEncoding::Protobuf).unwrap();
    let e = w
        .put(Channel::RoadProfile, 0.0, &json!({"t": 0.0}))
        .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, LogError::Encode { .. }), "{e:?}");
    assert!(
        text.contains("/road_profile") && text.contains("protobuf") && text.contains("run.mcap"),
        "{text}"
    );
}

/// A message whose bytes are not its type's (a length running past its end) is corrupt,
/// at the offset of the chunk that holds it, naming the channel and the type.
#[test]
fn a_message_that_is_not_its_type_is_corrupt() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut w =
        LogWriter::create_with_encoding(&path, "test", &meta(), LogEncoding::Protobuf).unwrap();
    w.put_encoded(Channel::State, 0.0, &state_proto(0.0, 1.0))
        .unwrap();
    w.end_sample().unwrap();
    // Field 2 (q), length-delimited, claiming 100 bytes of which 3 follow.
    w.put_encoded(Channel::State, 0.005, &[0x12, 100, 1, 2, 3])
        .unwrap();
    w.end_sample().unwrap();
    let at = w.finish(0.005, RunStatus::Completed, "").unwrap();
    match read_log(&at) {
        Err(LogError::Corrupt { offset, reason, .. }) => {
            assert!(
                reason.contains("/state") && reason.contains("flexvd.State"),
                "{reason}"
            );
            let bytes = std::fs::read(&at).unwrap();
            assert_eq!(bytes[offset as usize], 0x06, "a chunk record's opcode");
        }
        other => panic!("{other:?}"),
    }
}

/// An MCAP file written with the mcap crate directly: a `flexvd.State` schema record
/// whose data is `schema_data`, a channel on it, one message; and a protobuf channel of
/// another package with bytes that are no message at all.
fn raw_log(schema_data: &[u8]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut out).unwrap();
        let sid = w
            .add_schema("flexvd.State", "protobuf", schema_data)
            .unwrap();
        let ch = w
            .add_channel(sid, "/state", "protobuf", &BTreeMap::new())
            .unwrap();
        let other = w
            .add_schema("foxglove.SceneUpdate", "protobuf", b"not ours")
            .unwrap();
        let och = w
            .add_channel(other, "/scene", "protobuf", &BTreeMap::new())
            .unwrap();
        let header = |channel_id| mcap::records::MessageHeader {
            channel_id,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header(ch), &state_proto(0.0, 2.0))
            .unwrap();
        w.write_to_known_channel(&header(och), &[0xff; 7]).unwrap();
        w.finish().unwrap();
    }
    out.into_inner()
}

#[test]
fn other_protobuf_channels_are_skipped() {
    let bytes = raw_log(DESCRIPTOR_SET);
    let log = read_log_bytes(Path::new("raw.mcap"), &bytes, Default::default()).unwrap();
    assert_eq!(log.messages.len(), 1, "{:?}", log.messages.keys());
    assert_eq!(log.messages["/state"][0]["lambda"], json!([2.0]));
}

#[test]
fn a_schema_that_is_not_a_descriptor_set_is_corrupt() {
    let bytes = raw_log(&[0x0a, 0x05, 1]);
    match read_log_bytes(Path::new("raw.mcap"), &bytes, Default::default()) {
        Err(LogError::Corrupt { reason, path, .. }) => {
            assert!(
                reason.contains("flexvd.State") && reason.contains("descriptor"),
                "{reason}"
            );
            assert_eq!(path, Path::new("raw.mcap"));
        }
        other => panic!("{other:?}"),
    }
    // A valid set without the message the schema names.
    let empty = {
        use prost::Message;
        prost_reflect::prost_types::FileDescriptorSet { file: vec![] }.encode_to_vec()
    };
    match read_log_bytes(Path::new("raw.mcap"), &raw_log(&empty), Default::default()) {
        Err(LogError::Corrupt { reason, .. }) => {
            assert!(reason.contains("no message of that name"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

fn corrupt_reason(schema_data: &[u8]) -> String {
    match read_log_bytes(
        Path::new("raw.mcap"),
        &raw_log(schema_data),
        Default::default(),
    ) {
        Err(LogError::Corrupt { reason, .. }) => reason,
        other => panic!("{other:?}"),
    }
}

/// A one-file descriptor set of package `flexvd` with the message `State` of `fields`.
fn set_with_state(fields: Vec<prost_reflect::prost_types::FieldDescriptorProto>) -> Vec<u8> {
    use prost::Message;
    use prost_reflect::prost_types::{DescriptorProto, FileDescriptorProto, FileDescriptorSet};
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some("x.proto".into()),
            package: Some("flexvd".into()),
            syntax: Some("proto3".into()),
            message_type: vec![DescriptorProto {
                name: Some("State".into()),
                field: fields,
                ..Default::default()
            }],
            ..Default::default()
        }],
    }
    .encode_to_vec()
}

fn field(
    name: &str,
    number: i32,
    message: Option<&str>,
) -> prost_reflect::prost_types::FieldDescriptorProto {
    use prost_reflect::prost_types::field_descriptor_proto::{Label, Type};
    prost_reflect::prost_types::FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(Label::Optional as i32),
        r#type: Some(if message.is_some() {
            Type::Message
        } else {
            Type::Double
        } as i32),
        type_name: message.map(String::from),
        ..Default::default()
    }
}

/// Descriptor sets a crafted file could hold, each refused with a reason instead of a
/// panic (prost-reflect 0.16 panics on some malformed sets: one changed byte of ours
/// is enough), a stack overflow (a type holding itself: an absent message field would
/// be expanded without end) or a blow-up (a type of thousands of fields, each filled in
/// for every message).
#[test]
fn crafted_descriptor_sets_are_refused_with_a_reason() {
    let mut broken = DESCRIPTOR_SET.to_vec();
    let at = broken.windows(6).position(|w| w == b"proto3").unwrap();
    broken[at + 3] = b'u'; // "prouo3"
    let r = corrupt_reason(&broken);
    assert!(
        r.contains("flexvd.State") && r.contains("descriptor set"),
        "{r}"
    );

    let recursive = set_with_state(vec![
        field("t", 1, None),
        field("next", 2, Some(".flexvd.State")),
    ]);
    let r = corrupt_reason(&recursive);
    assert!(r.contains("deep"), "{r}");

    let wide = set_with_state((1..=65).map(|k| field(&format!("f{k}"), k, None)).collect());
    let r = corrupt_reason(&wide);
    assert!(r.contains("65 fields"), "{r}");

    // Within the limits another version's set is read with its own types: here one
    // that knows only `t` and `lambda` (our `q`, `qdot` are unknown fields to it).
    let mut lambda = field("lambda", 4, None);
    lambda.label = Some(prost_reflect::prost_types::field_descriptor_proto::Label::Repeated as i32);
    let narrow = set_with_state(vec![field("t", 1, None), lambda]);
    let log = read_log_bytes(Path::new("raw.mcap"), &raw_log(&narrow), Default::default()).unwrap();
    assert_eq!(
        log.messages["/state"],
        vec![json!({"t": 0.0, "lambda": [2.0]})]
    );
}

/// A channel of a run protobuf schema in another message encoding is an error, not a
/// channel silently missing.
#[test]
fn a_run_schema_channel_in_another_encoding_is_corrupt() {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut out).unwrap();
        let sid = w
            .add_schema("flexvd.State", "protobuf", DESCRIPTOR_SET)
            .unwrap();
        w.add_channel(sid, "/state", "cbor", &BTreeMap::new())
            .unwrap();
        w.finish().unwrap();
    }
    match read_log_bytes(Path::new("raw.mcap"), out.get_ref(), Default::default()) {
        Err(LogError::Corrupt { reason, .. }) => {
            assert!(
                reason.contains("/state") && reason.contains("cbor"),
                "{reason}"
            )
        }
        other => panic!("{other:?}"),
    }
}
