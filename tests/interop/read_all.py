"""Decode every message of every channel of a quadron MCAP with readers we did not write.

Uses the official `mcap` reader with `mcap-protobuf-support` (which builds message classes from
the FileDescriptorSet embedded in the file) and parses `/scene` again with the published
`foxglove-schemas-protobuf` SceneUpdate class. Prints a JSON summary on stdout.
"""
import json
import math
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate


def main(path):
    counts, checks = {}, {"scene_entities": 0, "contacts": 0, "particles": 0,
                          "finite": True, "run_seed": None, "schema_versions": set()}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/scene":
                su = SceneUpdate()
                su.ParseFromString(message.data)
                checks["scene_entities"] += len(su.entities)
                assert su.entities, "empty scene"
                continue
            checks["schema_versions"].add(decoded.schema_version)
            if channel.topic == "/run":
                checks["run_seed"] = decoded.seed
            elif channel.topic == "/contacts":
                n = len(decoded.i)
                cols = [decoded.j, decoded.x, decoded.y, decoded.nx, decoded.ny,
                        decoded.normal_force, decoded.tangential_force,
                        decoded.overlap_area, decoded.sliding]
                assert all(len(c) == n for c in cols), "ragged contact columns"
                checks["finite"] &= all(math.isfinite(v) for v in decoded.normal_force)
                checks["contacts"] += n
            elif channel.topic == "/particles":
                n = len(decoded.id)
                assert all(len(c) == n for c in [decoded.x, decoded.y, decoded.angle,
                                                  decoded.mass, decoded.inertia])
                checks["particles"] += n
    checks["schema_versions"] = sorted(checks["schema_versions"])
    print(json.dumps({"counts": counts, "checks": checks}))


if __name__ == "__main__":
    main(sys.argv[1])
