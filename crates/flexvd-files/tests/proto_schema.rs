//! The checked-in descriptor set `proto/flexvd.binpb` is `proto/flexvd.proto` compiled:
//! protox (an independent protobuf compiler, pure Rust) compiles the text here and the
//! bytes must be equal, so the schema text users read and the descriptors in every log
//! cannot drift apart. After editing the .proto, regenerate with
//! `FLEXVD_BLESS=1 cargo test -p flexvd-files --test proto_schema`.

use prost::Message;
use std::path::Path;

fn compiled() -> Vec<u8> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("proto");
    let set = protox::Compiler::new([&dir])
        .unwrap()
        .include_imports(true)
        .include_source_info(false)
        .open_file("flexvd.proto")
        .unwrap()
        .file_descriptor_set();
    set.encode_to_vec()
}

#[test]
fn the_descriptor_set_is_the_proto_file_compiled() {
    let bytes = compiled();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("proto/flexvd.binpb");
    if std::env::var_os("FLEXVD_BLESS").is_some() {
        std::fs::write(&path, &bytes).unwrap();
    }
    assert!(
        bytes == flexvd_files::log::proto::DESCRIPTOR_SET,
        "proto/flexvd.binpb is not proto/flexvd.proto compiled: regenerate it (FLEXVD_BLESS=1)"
    );
}

/// Every channel's schema name is a message of the set, and the set holds nothing else
/// than the one file.
#[test]
fn every_channel_names_a_message_of_the_set() {
    let pool =
        prost_reflect::DescriptorPool::decode(flexvd_files::log::proto::DESCRIPTOR_SET).unwrap();
    assert_eq!(pool.files().count(), 1);
    for ch in flexvd_files::log::CHANNELS {
        let m = pool
            .get_message_by_name(ch.schema_name())
            .unwrap_or_else(|| panic!("{} is not in the set", ch.schema_name()));
        assert!(
            m.get_field_by_name("t").is_some(),
            "{}: no t",
            ch.schema_name()
        );
    }
}
