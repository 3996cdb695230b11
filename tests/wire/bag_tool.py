"""Reads and rewrites rosbag2 bags with libraries this project did not write.

    python3 tests/wire/bag_tool.py dump BAG OUT.json
        Decodes every message with rosbags (AnyReader, types from the definitions embedded in
        the bag) and, for each .mcap file, with mcap-ros2-support; writes counts per topic and
        reader, the types, their hashes (metadata.yaml and the MCAP channels), and the samples
        of state_batch, state, /clock and events.
    python3 tests/wire/bag_tool.py rewrite-rosbags BAG OUT_BAG
        Writes the same messages as another recorder would: rosbags' Writer (metadata version 8),
        channels registered in reverse order, log times jittered by up to 5 ms (as receive times
        are) and the messages in that order, and the latched `events` delivered twice.
    python3 tests/wire/bag_tool.py rewrite-mcap BAG OUT.mcap
        Writes one bare .mcap file with the `mcap` package's writer: zstd-compressed chunks,
        its own chunk size, no metadata.yaml.
"""
import json
import random
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader


def dump(bag, out):
    bag = Path(bag)
    res = {"rosbags": {}, "mcap_ros2": {}, "types": {}, "batch": [], "state": [], "clock": [],
           "events": []}
    with AnyReader([bag]) as r:
        for c in r.connections:
            res["types"][c.topic] = c.msgtype
        for conn, _t, raw in r.messages():
            m = r.deserialize(raw, conn.msgtype)
            res["rosbags"][conn.topic] = res["rosbags"].get(conn.topic, 0) + 1
            ty = conn.msgtype
            if ty == "blade_dynamics/msg/BladeStateBatch":
                t0 = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
                for i in range(len(m.blade_displacement)):
                    res["batch"].append([t0 + i * m.sample_period, float(m.blade_displacement[i]),
                                         float(m.friction_force[i]), float(m.normal_load[i]),
                                         int(m.contact_state[i]),
                                         float(m.undamped_blade_displacement[i])])
            elif ty == "blade_dynamics/msg/BladeState":
                res["state"].append([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                                     m.blade_displacement, m.disc_speed])
            elif ty == "rosgraph_msgs/msg/Clock":
                res["clock"].append(m.clock.sec + m.clock.nanosec * 1e-9)
            elif ty == "blade_dynamics/msg/SimulationEvent":
                res["events"].append([int(m.kind), int(m.step)])
    from mcap_ros2.reader import read_ros2_messages
    from mcap.reader import make_reader
    # The type hashes, as rosbag2 reads them: `type_description_hash` of metadata.yaml, and the
    # channels' `topic_type_hash` metadata in each .mcap file.
    res["type_hashes"] = {"metadata": {}, "mcap": {}}
    if (bag / "metadata.yaml").is_file():
        import yaml
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        for t in info["topics_with_message_count"]:
            m = t["topic_metadata"]
            res["type_hashes"]["metadata"][m["name"]] = m.get("type_description_hash")
    for f in sorted(bag.glob("*.mcap")) if bag.is_dir() else [bag]:
        with open(f, "rb") as stream:
            for ch in make_reader(stream).get_summary().channels.values():
                res["type_hashes"]["mcap"][ch.topic] = ch.metadata.get("topic_type_hash")
        for m in read_ros2_messages(str(f)):
            res["mcap_ros2"][m.channel.topic] = res["mcap_ros2"].get(m.channel.topic, 0) + 1
    Path(out).write_text(json.dumps(res))


def messages(bag):
    """(connection, log time, raw) of every message, and the connections."""
    with AnyReader([Path(bag)]) as r:
        conns = list(r.connections)
        return conns, [(c, t, bytes(raw)) for c, t, raw in r.messages()]


def rewrite_rosbags(bag, out):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    conns, msgs = messages(bag)
    # The types from the definitions in the bag, as a reader without our .msg files has them.
    store = get_typestore(Stores.EMPTY)
    for c in conns:
        store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
    rng = random.Random(7)
    jittered = [(t + rng.randrange(0, 5_000_000), c.topic, raw) for c, t, raw in msgs]
    events = [m for m in jittered if m[1].endswith("/events")]
    # A late joiner gets the latched events again.
    jittered += [(t + 1_000_000_000, topic, raw) for t, topic, raw in events]
    jittered.sort(key=lambda m: m[0])
    with Writer(Path(out), version=8, storage_plugin=StoragePlugin.MCAP) as w:
        new = {}
        for c in reversed(conns):
            new[c.topic] = w.add_connection(c.topic, c.msgtype, typestore=store)
        for t, topic, raw in jittered:
            w.write(new[topic], t, raw)


def rewrite_mcap(bag, out):
    from mcap.writer import CompressionType, Writer
    conns, msgs = messages(bag)
    with open(out, "wb") as f:
        w = Writer(f, chunk_size=200_000, compression=CompressionType.ZSTD)
        w.start(profile="ros2", library="bag_tool")
        ids = {}
        for c in conns:
            s = w.register_schema(c.msgtype, "ros2msg", c.msgdef.data.encode())
            ids[c.topic] = w.register_channel(c.topic, "cdr", s, {})
        for c, t, raw in msgs:
            w.add_message(ids[c.topic], t, raw, t)
        w.finish()


if __name__ == "__main__":
    {"dump": dump, "rewrite-rosbags": rewrite_rosbags,
     "rewrite-mcap": rewrite_mcap}[sys.argv[1]](*sys.argv[2:])
