"""Compares a vdyn log in the protobuf encoding with the same run logged as JSON, message
by message and field by field, decoding the protobuf with the independent Python readers
(`mcap` and `mcap-protobuf-support`, which builds the message classes from the
descriptors in the file) and the JSON with Python's own parser (correctly rounded).
Every number must have the same bits (a non-finite one is JSON's null), every field
of a protobuf message must be in the JSON object and the other way round.
Usage: python3 protobuf_log.py PROTOBUF.mcap JSON.mcap; prints a summary, exits 1 on any
difference."""

import json
import math
import struct
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def bits(x):
    return struct.pack("<d", x)


def compare(pb, js, path, out):
    if isinstance(js, dict):
        names = {f.name for f in pb.DESCRIPTOR.fields}
        if names != set(js):
            out.append(f"{path}: fields {sorted(names)} against {sorted(js)}")
            return
        for k, v in js.items():
            compare(getattr(pb, k), v, f"{path}.{k}", out)
    elif isinstance(js, list):
        if len(pb) != len(js):
            out.append(f"{path}: {len(pb)} items against {len(js)}")
            return
        for i, (a, b) in enumerate(zip(pb, js)):
            compare(a, b, f"{path}[{i}]", out)
    elif js is None:
        if not (isinstance(pb, float) and not math.isfinite(pb)):
            out.append(f"{path}: {pb!r} against null")
    elif isinstance(js, float):
        if not isinstance(pb, float) or bits(pb) != bits(js):
            out.append(f"{path}: {pb!r} against {js!r}")
    elif pb != js or type(pb) is not type(js):
        out.append(f"{path}: {pb!r} against {js!r}")


def main(pb_path, js_path):
    with open(pb_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        pb = [
            (c.topic, s.name, c.message_encoding, d)
            for s, c, _, d in reader.iter_decoded_messages()
        ]
    with open(js_path, "rb") as f:
        js = [(c.topic, json.loads(m.data)) for _, c, m in make_reader(f).iter_messages()]
    problems = []
    if len(pb) != len(js):
        problems.append(f"{len(pb)} messages against {len(js)}")
    for (topic, schema, enc, a), (jtopic, b) in zip(pb, js):
        if enc != "protobuf" or not schema.startswith("flexvd."):
            problems.append(f"{topic}: encoding {enc}, schema {schema}")
        if topic != jtopic:
            problems.append(f"{topic} against {jtopic}")
            break
        compare(a, b, topic, problems)
    channels = len({t for t, *_ in pb})
    print(f"{len(pb)} messages on {channels} channels, {len(problems)} differences")
    for p in problems[:20]:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
