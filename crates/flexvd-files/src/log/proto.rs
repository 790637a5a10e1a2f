//! The log's protobuf encoding (docs/mcap-channels.md, "Encodings"): the schemas
//! (`proto/flexvd.proto`, compiled into the FileDescriptorSet [`DESCRIPTOR_SET`] that every
//! protobuf channel's schema record holds) and a protobuf wire-format writer.
//!
//! The writer is by hand, not prost's generated code: the messages are encoded on the
//! log's writer thread from the sample's numbers in place (slices of the state vector,
//! the signals' structs), without first building owned message structs; it is the few
//! wire types the schemas use (varint, 64-bit, length-delimited: packed doubles, strings,
//! nested messages). Every field is written, zeros included, in field-number order, so a
//! message's bytes are fixed by its values. Decoding is the reader's, through prost-reflect
//! and the file's own descriptors ([`crate::log::reader`]); `tests/proto_log.rs`
//! decodes what this writes with it.

/// `proto/flexvd.proto` compiled (a serialized `google.protobuf.FileDescriptorSet`, by
/// protox; `tests/proto_schema.rs` recompiles the text and compares).
pub const DESCRIPTOR_SET: &[u8] = include_bytes!("../../proto/flexvd.binpb");

/// The MCAP schema encoding and message encoding of protobuf channels.
pub const SCHEMA_ENCODING: &str = "protobuf";
pub const MESSAGE_ENCODING: &str = "protobuf";

const VARINT: u32 = 0;
const FIXED64: u32 = 1;
const LENGTH_DELIMITED: u32 = 2;

/// Appends protobuf fields to a byte buffer.
pub struct Proto<'a>(pub &'a mut Vec<u8>);

impl Proto<'_> {
    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.0.push((v as u8 & 0x7f) | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
    }

    fn key(&mut self, field: u32, wire: u32) {
        self.varint(u64::from(field << 3 | wire));
    }

    /// A `double` field.
    pub fn double(&mut self, field: u32, v: f64) {
        self.key(field, FIXED64);
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// A `repeated double` field, packed (proto3's default); nothing for an empty slice
    /// (an absent repeated field is the empty one).
    pub fn doubles(&mut self, field: u32, v: &[f64]) {
        if v.is_empty() {
            return;
        }
        self.key(field, LENGTH_DELIMITED);
        self.varint(8 * v.len() as u64);
        self.0.reserve(8 * v.len());
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }

    /// A `uint64` field.
    pub fn uint(&mut self, field: u32, v: u64) {
        self.key(field, VARINT);
        self.varint(v);
    }

    /// A `string` field (one element of a `repeated string`, called once per element).
    pub fn string(&mut self, field: u32, s: &str) {
        self.key(field, LENGTH_DELIMITED);
        self.varint(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }

    /// A nested message field (one element of a repeated one), its fields written by
    /// `body`. The length goes before the body: the body is written first, then moved up
    /// by the length's size (a few bytes, once per item).
    pub fn message(&mut self, field: u32, body: impl FnOnce(&mut Proto<'_>)) {
        self.key(field, LENGTH_DELIMITED);
        let start = self.0.len();
        body(&mut Proto(self.0));
        let len = (self.0.len() - start) as u64;
        let mut prefix = [0u8; 10];
        let mut n = 0;
        let mut v = len;
        loop {
            let more = v >= 0x80;
            prefix[n] = (v as u8 & 0x7f) | if more { 0x80 } else { 0 };
            n += 1;
            v >>= 7;
            if !more {
                break;
            }
        }
        self.0.extend_from_slice(&prefix[..n]);
        self.0[start..].rotate_right(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Byte sequences from the protobuf encoding guide's examples
    /// (protobuf.dev/programming-guides/encoding): field 1 = 150 is `08 96 01`, field 2 =
    /// "testing" is `12 07 74 65 73 74 69 6e 67`, a nested field 3 holding the first is
    /// `1a 03 08 96 01`, a packed field 4 of doubles its 8-byte little-endian values.
    #[test]
    fn the_wire_bytes_are_the_encoding_guides() {
        let mut b = Vec::new();
        Proto(&mut b).uint(1, 150);
        assert_eq!(b, [0x08, 0x96, 0x01]);
        b.clear();
        Proto(&mut b).string(2, "testing");
        assert_eq!(b, [0x12, 0x07, b't', b'e', b's', b't', b'i', b'n', b'g']);
        b.clear();
        Proto(&mut b).message(3, |m| m.uint(1, 150));
        assert_eq!(b, [0x1a, 0x03, 0x08, 0x96, 0x01]);
        b.clear();
        Proto(&mut b).doubles(4, &[1.0, -0.0]);
        let mut want = vec![0x22, 16];
        want.extend_from_slice(&1.0f64.to_le_bytes());
        want.extend_from_slice(&(-0.0f64).to_le_bytes());
        assert_eq!(b, want);
        b.clear();
        Proto(&mut b).double(1, 0.5);
        assert_eq!(b[0], 0x09);
        assert_eq!(b[1..], 0.5f64.to_le_bytes());
    }

    /// A nested body of 200 bytes (a 197-byte string: key, two-byte length, text) needs a
    /// two-byte length (200 = 0xc8 0x01): the body is moved up intact.
    #[test]
    fn a_long_nested_message_gets_a_two_byte_length() {
        let mut b = vec![0xff];
        let name = "x".repeat(197);
        Proto(&mut b).message(2, |m| m.string(1, &name));
        assert_eq!(&b[..4], &[0xff, 0x12, 0xc8, 0x01]);
        assert_eq!(&b[4..7], &[0x0a, 0xc5, 0x01]);
        assert_eq!(&b[7..], name.as_bytes());
    }
}
