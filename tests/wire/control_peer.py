"""A Cyclone DDS peer that drives blade_node's services, and the bag checks of its recordings,
written without any code of this project's Rust side (tests/node_control.rs runs it).

    python3 tests/wire/control_peer.py control plain|cyclone   # the simulation-control services
    python3 tests/wire/control_peer.py long_step                # a 10 000 000-step request, stopped
    python3 tests/wire/control_peer.py record                   # recording by service and parameter
    python3 tests/wire/control_peer.py record_total             # five recordings in a row
    python3 tests/wire/control_peer.py bag DIR                  # a finished bag: rosbags, mcap_ros2
    python3 tests/wire/control_peer.py killed DIR               # a bag of a node killed with -9

Prints one JSON object on stdout: what was sent, what came back, and what the node published
around each call (the Rust test asserts on it). `plain` sends plain payloads (the node's
"enhanced" mapping, RMW_IMPLEMENTATION unset); `cyclone` puts rmw_cyclonedds_cpp's 16-byte
header `uint64 guid; int64 seq` in front of each request and reads it back from each reply (the
node started with RMW_IMPLEMENTATION=rmw_cyclonedds_cpp). The DDS modes run in the same private
network namespace and ROS_DOMAIN_ID as the node (launch_scripts/netns.sh); the bag modes open no
DDS participant.
"""
import json
import os
import random
import sys
import time

import blade_types as bt
from jsonout import clean

MAX_STEPS = 2**64 - 1  # what a client's steps = -1 becomes on the wire


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


# ---------------------------------------------------------------------------------------------
# DDS modes.

class Peer:
    def __init__(self, cyclone):
        from cyclonedds.core import Policy, Qos
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        from cyclonedds.util import duration
        self.Topic, self.DataReader = Topic, DataReader
        from cyclonedds.pub import DataWriter
        self.DataWriter = DataWriter
        # As rmw offers services: reliable, volatile, keep last 10.
        self.qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10),
                       Policy.Durability.Volatile)
        stream_qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                         Policy.History.KeepLast(1000), Policy.Durability.Volatile)
        self.dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
        self.cyclone = cyclone
        self.state = DataReader(self.dp, Topic(self.dp, "rt/state", bt.BladeState, qos=stream_qos),
                                qos=stream_qos)
        self.clock = DataReader(self.dp, Topic(self.dp, "rt/clock", bt.Clock, qos=stream_qos),
                                qos=stream_qos)
        self.states = []  # (stamp, blade_displacement) of every state received
        self.clocks = []
        self.services = {}
        # rmw_cyclonedds_cpp's header: the client's GUID (lower half) and a sequence number.
        self.guid = random.getrandbits(64)
        self.seq = 0
        self.echo = []  # [sent guid, sent seq, received guid, received seq] per call

    def service(self, name, request, response):
        """A client of service `name` (relative to the root namespace)."""
        rq = self.Topic(self.dp, f"rq/{name}Request", request, qos=self.qos)
        rr = self.Topic(self.dp, f"rr/{name}Reply", response, qos=self.qos)
        self.services[name] = (request, self.DataWriter(self.dp, rq, qos=self.qos),
                               self.DataReader(self.dp, rr, qos=self.qos))

    def pump(self, seconds=0.0):
        """Takes what the node published, for `seconds`."""
        end = time.time() + seconds
        while True:
            for s in self.state.take(N=1000):
                self.states.append([stamp(s.header), s.blade_displacement])
            for c in self.clock.take(N=1000):
                self.clocks.append(c.clock.sec + c.clock.nanosec * 1e-9)
            if time.time() >= end:
                return
            time.sleep(0.002)

    def wait_for_node(self, timeout=20.0):
        """Until the node publishes and every service is matched both ways (requests and
        replies are volatile: one sent before the match is lost)."""
        end = time.time() + timeout
        while time.time() < end:
            self.pump(0.05)
            if self.states and all(w.get_matched_subscriptions() and r.get_matched_publications()
                                   for _, w, r in self.services.values()):
                # Let the node's side of the discovery settle too.
                self.pump(0.5)
                return True
        return False

    def send(self, name, **fields):
        """Sends one request without waiting for its reply ([`reply`] takes it)."""
        request, writer, reader = self.services[name]
        for _ in reader.take(N=100):
            pass  # nothing stale
        if self.cyclone and request.__name__.startswith("Cyclone"):
            self.seq += 1
            fields = dict(guid=self.guid, seq=self.seq, **fields)
        writer.write(request(**fields))
        return fields

    def reply(self, name, timeout=10.0):
        """The next reply of service `name`, or None on timeout."""
        return self.call(name, timeout, _sent=True)

    def call(self, name, timeout=10.0, _sent=False, **fields):
        """Sends one request and returns the reply (a dataclass), or None on timeout."""
        request, writer, reader = self.services[name]
        if not _sent:
            fields = self.send(name, **fields)
        end = time.time() + timeout
        while time.time() < end:
            replies = reader.take(N=1)
            if replies:
                r = replies[0]
                if "guid" in fields:
                    self.echo.append([name, fields["guid"], fields["seq"], r.guid, r.seq])
                return r
            self.pump(0.002)
        return None


def trigger(r):
    return None if r is None else {"success": r.success, "message": r.message}


def result(r):
    return None if r is None else {"result": r.result.result, "message": r.result.error_message}


def control(mapping):
    cy = mapping == "cyclone"
    p = Peer(cy)
    c = "Cyclone" if cy else ""
    for name in ("pause", "unpause"):
        p.service(name, getattr(bt, c + "TriggerRequest"), getattr(bt, c + "TriggerResponse"))
    for name, t in [("reset_simulation", "ResetSimulation"), ("step_simulation", "StepSimulation"),
                    ("get_simulation_state", "GetSimulationState"),
                    ("set_simulation_state", "SetSimulationState"),
                    ("get_simulator_features", "GetSimulatorFeatures")]:
        p.service(name, getattr(bt, f"{c}{t}Request"), getattr(bt, f"{c}{t}Response"))
    out = {"mapping": mapping, "discovered": p.wait_for_node()}
    empty = {"structure_needs_at_least_one_member": 0}

    def since(i):
        return p.states[i:]  # [stamp, y1] pairs

    def get_state():
        r = p.call("get_simulation_state", **empty)
        return None if r is None else {"state": r.state.state, **result(r)}

    f = p.call("get_simulator_features", **empty)
    out["features"] = None if f is None else {
        "features": list(f.features.features), "spawn_formats": list(f.features.spawn_formats),
        "custom_info": f.features.custom_info}
    out["state_playing"] = get_state()
    out["step_running"] = result(p.call("step_simulation", steps=10))
    out["pause"] = trigger(p.call("pause", **empty))
    out["state_paused"] = get_state()
    # Samples computed before the pause may still be on their way: let them arrive, then the
    # stream must stand still.
    p.pump(0.5)
    first_window = len(p.states)
    out["paused_last_stamp"] = p.states[-1][0] if p.states else None
    p.pump(0.7)
    out["paused_later"] = since(first_window)
    # 5000 steps of 2e-5 s while paused.
    i, k = len(p.states), len(p.clocks)
    out["step_5000"] = result(p.call("step_simulation", steps=5000))
    p.pump(0.5)
    out["step_5000_states"] = since(i)
    out["step_5000_clock"] = p.clocks[k:]
    out["step_0"] = result(p.call("step_simulation", steps=0))
    out["step_max"] = result(p.call("step_simulation", steps=MAX_STEPS))
    i = len(p.states)
    out["reset_all"] = result(p.call("reset_simulation", scope=0))
    p.pump(0.5)
    out["reset_states"] = since(i)
    out["state_after_reset"] = get_state()
    out["reset_time"] = result(p.call("reset_simulation", scope=1))
    out["set_7"] = result(p.call("set_simulation_state", state=bt.SimulationState(state=7)))
    i = len(p.states)
    out["set_playing"] = result(p.call("set_simulation_state", state=bt.SimulationState(state=1)))
    p.pump(0.7)
    out["unpause"] = trigger(p.call("unpause", **empty))
    # Every state since PLAYING, and how many of them came before the unpause reply.
    out["unpause_after"] = len(p.states) - i
    p.pump(0.7)
    out["playing_states"] = since(i)
    out["echo"] = p.echo
    return out


def long_step():
    """A step request of 10 000 000 steps (the most one may ask) while paused: the node
    answers get_simulation_state, a second step request and a pause meanwhile, and the pause
    stops the step; then the same with a reset."""
    p = Peer(False)
    p.service("pause", bt.TriggerRequest, bt.TriggerResponse)
    for name, t in [("reset_simulation", "ResetSimulation"), ("step_simulation", "StepSimulation"),
                    ("get_simulation_state", "GetSimulationState")]:
        p.service(name, getattr(bt, f"{t}Request"), getattr(bt, f"{t}Response"))
    out = {"discovered": p.wait_for_node()}
    empty = {"structure_needs_at_least_one_member": 0}
    out["pause"] = trigger(p.call("pause", **empty))
    for stop in ("pause", "reset"):
        p.send("step_simulation", steps=10_000_000)
        st = p.call("get_simulation_state", **empty)
        out[f"{stop}_state_while_stepping"] = None if st is None else st.state.state
        if stop == "pause":
            out[f"{stop}_stop"] = trigger(p.call("pause", **empty))
        else:
            out[f"{stop}_stop"] = result(p.call("reset_simulation", scope=0))
        out[f"{stop}_step"] = result(p.reply("step_simulation"))
    # 99 requests at once, as the tester sent them: one is taken, the others are refused at
    # once, and the node still answers.
    for _ in range(99):
        p.send("step_simulation", steps=10_000_000)
    st = p.call("get_simulation_state", **empty)
    out["flood_state"] = None if st is None else st.state.state
    out["flood_pause"] = trigger(p.call("pause", **empty))
    return out


def parameter(name, value):
    """A rcl_interfaces/Parameter: bool (1) or string (4)."""
    v = dict(type=0, bool_value=False, integer_value=0, double_value=0.0, string_value="",
             byte_array_value=[], bool_array_value=[], integer_array_value=[],
             double_array_value=[], string_array_value=[])
    if isinstance(value, bool):
        v.update(type=1, bool_value=value)
    else:
        v.update(type=4, string_value=value)
    return bt.Parameter(name=name, value=bt.ParameterValue(**v))


def record():
    """Recording by service and by parameter; the node's cwd is the test's directory, where
    `afile` is a regular file."""
    p = Peer(False)
    for name in ("start_recording", "stop_recording"):
        p.service(name, bt.TriggerRequest, bt.TriggerResponse)
    p.service("blade_node/set_parameters", bt.SetParametersRequest, bt.SetParametersResponse)
    out = {"discovered": p.wait_for_node()}
    empty = {"structure_needs_at_least_one_member": 0}

    def set_param(name, value):
        r = p.call("blade_node/set_parameters", parameters=[parameter(name, value)])
        return None if r is None else [[x.successful, x.reason] for x in r.results]

    out["set_path"] = set_param("record.path", "bag1")
    out["start"] = trigger(p.call("start_recording", **empty))
    out["start_again"] = trigger(p.call("start_recording", **empty))
    p.pump(1.0)
    out["stop"] = trigger(p.call("stop_recording", **empty))
    out["stop_again"] = trigger(p.call("stop_recording", **empty))
    out["enable_existing"] = set_param("record.enabled", True)
    out["set_bad_path"] = set_param("record.path", "afile/bag")
    out["start_bad"] = trigger(p.call("start_recording", **empty))
    # Names that would leave the recording directory (the node's cwd) or forge log lines are
    # refused by the parameter; `link` is a symbolic link out of it, refused at the start.
    out["set_escaping"] = {path: set_param("record.path", path)
                           for path in ("/tmp/anywhere", "../up", "a/../../b", "bag\nforged", "")}
    out["set_link"] = set_param("record.path", "link/bag")
    out["start_link"] = trigger(p.call("start_recording", **empty))
    i = len(p.states)
    p.pump(0.7)
    out["after_bad"] = [s[0] for s in p.states[i:]]
    return out


def record_total():
    """Five recordings in a row (start, 1.5 s, stop), as an anonymous peer that fills the disk
    would make them; the node bounds them together (record.max_total_size)."""
    p = Peer(False)
    for name in ("start_recording", "stop_recording"):
        p.service(name, bt.TriggerRequest, bt.TriggerResponse)
    out = {"discovered": p.wait_for_node(), "starts": [], "stops": []}
    empty = {"structure_needs_at_least_one_member": 0}
    for _ in range(5):
        out["starts"].append(trigger(p.call("start_recording", **empty)))
        p.pump(1.5)
        out["stops"].append(trigger(p.call("stop_recording", **empty)))
    return out


# ---------------------------------------------------------------------------------------------
# Bag modes.

def batch_row(start, period, y1):
    return [start, period, [float(y) for y in y1]]


def metadata(bag):
    import yaml
    with open(os.path.join(bag, "metadata.yaml")) as f:
        m = yaml.safe_load(f)["rosbag2_bagfile_information"]
    return {"message_count": m["message_count"],
            "topics": {t["topic_metadata"]["name"]: t["message_count"]
                       for t in m["topics_with_message_count"]},
            "files": [x["path"] for x in m["files"]]}


def read_rosbags(bag):
    """Every message through rosbags' AnyReader (types from the bag's own definitions)."""
    from pathlib import Path
    from rosbags.highlevel import AnyReader
    out = {"count": 0, "topics": {}, "batches": [], "error": None}
    try:
        with AnyReader([Path(bag)]) as reader:
            for conn, _, raw in reader.messages():
                msg = reader.deserialize(raw, conn.msgtype)
                out["count"] += 1
                out["topics"][conn.topic] = out["topics"].get(conn.topic, 0) + 1
                if conn.topic.endswith("state_batch"):
                    out["batches"].append(batch_row(stamp(msg.header), msg.sample_period,
                                                    msg.blade_displacement))
    except Exception as e:  # noqa: BLE001 - the report is the point
        out["error"] = f"{type(e).__name__}: {e}"
    return out


def bag(path):
    """A finished bag: metadata, rosbags and mcap_ros2 decode every message."""
    from mcap_ros2.reader import read_ros2_messages
    out = {"metadata": metadata(path), "rosbags": read_rosbags(path)}
    mcap_file = os.path.join(path, out["metadata"]["files"][0])
    count, topics, batches, states = 0, {}, [], []
    for m in read_ros2_messages(mcap_file):
        count += 1
        topics[m.channel.topic] = topics.get(m.channel.topic, 0) + 1
        if m.channel.topic.endswith("state_batch"):
            r = m.ros_msg
            batches.append(batch_row(stamp(r.header), r.sample_period, r.blade_displacement))
        elif m.channel.topic.endswith("/state"):
            states.append([stamp(m.ros_msg.header), m.ros_msg.blade_displacement])
    out["mcap_ros2"] = {"count": count, "topics": topics}
    out["states"] = states
    out["batches_agree"] = batches == out["rosbags"]["batches"]
    out["batches"] = batches
    out["rosbags"].pop("batches")
    return out


def killed(path):
    """A bag whose node was killed with -9: no summary, no footer; read it without seeking,
    as far as it goes."""
    from mcap.exceptions import EndOfFile, McapError
    from mcap.reader import NonSeekingReader
    from mcap_ros2.decoder import DecoderFactory
    out = {"files": sorted(os.listdir(path))}
    try:
        out["metadata"] = metadata(path)
    except Exception as e:  # noqa: BLE001
        out["metadata"] = None
        out["metadata_error"] = f"{type(e).__name__}: {e}"
    mcaps = [f for f in out["files"] if f.endswith(".mcap")]
    count, topics, batches, end = 0, {}, [], None
    with open(os.path.join(path, mcaps[0]), "rb") as f:
        reader = NonSeekingReader(f, decoder_factories=[DecoderFactory()])
        try:
            for _, channel, _, msg in reader.iter_decoded_messages(log_time_order=False):
                count += 1
                topics[channel.topic] = topics.get(channel.topic, 0) + 1
                if channel.topic.endswith("state_batch"):
                    batches.append(batch_row(stamp(msg.header), msg.sample_period,
                                             msg.blade_displacement))
        except (EndOfFile, McapError) as e:
            end = f"{type(e).__name__}: {e}"
    out["mcap"] = {"count": count, "topics": topics, "end": end}
    out["batches"] = batches
    r = read_rosbags(path)
    r.pop("batches")
    out["rosbags"] = r
    return out


def main():
    mode = sys.argv[1]
    if mode == "control":
        out = control(sys.argv[2])
    elif mode == "long_step":
        out = long_step()
    elif mode == "record_total":
        out = record_total()
    elif mode == "record":
        out = record()
    elif mode == "bag":
        out = bag(sys.argv[2])
    elif mode == "killed":
        out = killed(sys.argv[2])
    else:
        sys.exit(f"unknown mode {mode}")
    json.dump(clean(out), sys.stdout)


if __name__ == "__main__":
    main()
