"""Read a splashdown recording back with the reference Python `mcap` reader.

Every record is read linearly with CRC validation (chunks and data section), then every
message is decoded: JSON topics with json.loads (checking the fields their JSON Schema
requires), protobuf topics with the schema's own file descriptor set (mcap-protobuf-support).
Prints one JSON object: per-topic counts, schemas and decoded facts, the summary's statistics,
metadata names and attachments. Exits non-zero on any error.

    python read_run.py RUN.mcap
"""

import json
import sys
from collections import Counter, defaultdict

from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory


def main(path):
    schemas, channels = {}, {}
    counts = Counter()
    facts = defaultdict(dict)
    metadata, attachments = {}, []
    protobuf = DecoderFactory()
    decoders = {}
    with open(path, "rb") as f:
        for record in StreamReader(f, validate_crcs=True).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Metadata):
                metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Attachment):
                attachments.append(record.name)
            elif isinstance(record, Message):
                channel = channels[record.channel_id]
                schema = schemas[channel.schema_id]
                counts[channel.topic] += 1
                fact = facts[channel.topic]
                if channel.message_encoding == "json":
                    value = json.loads(record.data)
                    required = json.loads(schema.data).get("required", [])
                    missing = [k for k in required if k not in value]
                    if missing:
                        raise ValueError(f"{channel.topic}: message lacks {missing}")
                    fact["last_time"] = value.get("time")
                elif channel.message_encoding == "protobuf":
                    if channel.id not in decoders:
                        decoders[channel.id] = protobuf.decoder_for("protobuf", schema)
                    message = decoders[channel.id](record.data)
                    describe(schema.name, message, fact)
                else:
                    raise ValueError(f"{channel.topic}: unknown encoding {channel.message_encoding}")
    with open(path, "rb") as f:
        summary = make_reader(f, validate_crcs=True).get_summary()
    statistics = None
    if summary is not None and summary.statistics is not None:
        statistics = {
            channels[cid].topic: n
            for cid, n in summary.statistics.channel_message_counts.items()
        }
    topics = {
        c.topic: {
            "count": counts[c.topic],
            "message_encoding": c.message_encoding,
            "schema": schemas[c.schema_id].name,
            "schema_encoding": schemas[c.schema_id].encoding,
            **facts[c.topic],
        }
        for c in channels.values()
    }
    print(json.dumps({
        "topics": topics,
        "statistics": statistics,
        "metadata": metadata,
        "attachments": attachments,
    }, indent=1))


def describe(schema_name, m, fact):
    """Facts a test can check about a decoded Foxglove message."""
    if schema_name == "foxglove.PointCloud":
        names = [f.name for f in m.fields]
        if m.point_stride == 0 or len(m.data) % m.point_stride:
            raise ValueError(f"point data {len(m.data)} B is not a multiple of stride {m.point_stride}")
        fact["fields"] = names
        fact["points"] = len(m.data) // m.point_stride
        fact["frame_id"] = m.frame_id
    elif schema_name == "foxglove.FrameTransform":
        fact["parent"] = m.parent_frame_id
        fact["child"] = m.child_frame_id
        fact["last_translation"] = [m.translation.x, m.translation.y, m.translation.z]
    elif schema_name == "foxglove.SceneUpdate":
        fact["entities"] = [e.id for e in m.entities]
        fact["triangle_points"] = sum(len(t.points) for e in m.entities for t in e.triangles)


if __name__ == "__main__":
    main(sys.argv[1])
