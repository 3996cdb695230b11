"""A hostile Cyclone DDS peer of blade_node: traffic a buggy or malicious script on the domain
could send. Written without any code of this project's Rust side.

    python3 tests/wire/hostile_peer.py lengths SECONDS   # commands whose length is wrong
    python3 tests/wire/hostile_peer.py big_reply SECONDS # a parameter reply sent in fragments
    python3 tests/wire/hostile_peer.py trigger_flood SECONDS  # 2 kHz of Trigger calls
    python3 tests/wire/hostile_peer.py command_flood SECONDS  # invalid commands, fast
    python3 tests/wire/hostile_peer.py setpoint_stream SECONDS  # valid speed set-points, 1 kHz
    python3 tests/wire/hostile_peer.py slow_reader SECONDS    # readers that never take
    python3 tests/wire/hostile_peer.py read_only SECONDS      # what a read-only node offers

Prints one JSON object on stdout: what was sent (with the last state stamp seen) and what the
node said on /rosout. Run it in the same private network namespace and ROS_DOMAIN_ID as the
node (launch_scripts/netns.sh).
"""
import json
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, sequence, uint8, float64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from jsonout import clean
from blade_types import BladeState, DiscSpeedCommand, Float64, Log

QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10),
          Policy.Durability.Volatile)
STREAM_QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000),
                 Policy.Durability.Volatile)
ROSOUT_QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100000),
                 Policy.Durability.Volatile)


# The wrong-length payloads, each under the real type's DDS name. A sender pads a sample to a
# multiple of 4 bytes; DDS-XTypes (7.6.3.1.2) has it declare that padding in the last two bits
# of the representation options. cyclonedds-python pads without declaring it (so does Fast DDS
# under rclpy), which makes a 7-byte body plus a zero pad byte the same 8 bytes on the wire as a
# float64 whose top byte is 0: no receiver can tell them apart. These types therefore declare
# their padding, as XTypes says, or carry bytes that are more than padding.
def declared_padding(cls):
    """Makes `cls` serialise as its `data` bytes plus the padding to 4, declared in the
    options."""
    def serialize(self, buffer=None, endianness=None, use_version_2=None):
        body = bytes(self.data)
        pad = -len(body) % 4
        return bytes([0x00, 0x01, 0x00, pad]) + body + bytes(pad)
    cls.serialize = serialize
    return cls


@declared_padding
@dataclass
class Float64Of7(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    """7 bytes for a float64 (read with its pad byte as the top byte: 1.6e-306 N)."""
    data: array[uint8, 7]


@declared_padding
@dataclass
class DiscSpeedCommandOf15(IdlStruct, typename="blade_dynamics::msg::dds_::DiscSpeedCommand_"):
    """15 bytes for two float64: target 300 rad/s, ramp_time short by its last byte."""
    data: array[uint8, 15]


@dataclass
class Float64Of12(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    """12 bytes for a float64: target 300 rad/s, then 4 bytes that are no padding."""
    data: float64
    extra: array[uint8, 4]


@dataclass
class ExcitationCommandNoNul(IdlStruct, typename="blade_dynamics::msg::dds_::ExcitationCommand_"):
    """phase_form as 6 bytes "paperX" without the NUL a CDR string ends in: read one byte
    shorter it would be the valid "paper"."""
    amplitude: float64
    engine_order: float64
    phase_form: sequence[uint8]


def le_double(x):
    import struct
    return list(struct.pack("<d", x))


def rosout_rows(reader, out):
    for s in reader.take(N=100000):
        out.append([s.level, s.msg])


def trigger_flood(calls, rate):
    """`calls` requests to `unpause` at `rate` per second from one client, its writer and
    reader as rmw makes them (reliable, keep last 10), without waiting for replies; then the
    replies are counted (the reply reader keeps every one)."""
    import blade_types as bt
    from control_peer import Peer
    c = Peer(False)
    deep = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100000),
               Policy.Durability.Volatile)
    writer = DataWriter(c.dp, Topic(c.dp, "rq/unpauseRequest", bt.TriggerRequest, qos=QOS),
                        qos=QOS)
    replies = DataReader(c.dp, Topic(c.dp, "rr/unpauseReply", bt.TriggerResponse, qos=QOS),
                         qos=deep)
    c.services["unpause"] = (bt.TriggerRequest, writer, replies)
    found = c.wait_for_node()
    end = time.time() + 5
    while not replies.get_matched_publications() and time.time() < end:
        time.sleep(0.01)
    answered = 0
    start = time.time()
    for i in range(calls):
        while time.time() < start + i / rate:
            answered += len(replies.take(N=1000))
            time.sleep(0.0002)
        writer.write(bt.TriggerRequest(structure_needs_at_least_one_member=0))
    sent_for = time.time() - start
    end = time.time() + 3
    while time.time() < end:
        answered += len(replies.take(N=1000))
        time.sleep(0.01)
    return {"found": found, "calls": calls, "answered": answered, "sent_for": sent_for}


def big_reply():
    """Two clients of set_parameters, both connected first; one asks for 1000 sets (the node's
    limit per request), whose ~88 KB reply goes out as DATA_FRAG with the request's identity in
    inline QoS. Both clients must be answered before and after it."""
    import blade_types as bt
    from control_peer import Peer, parameter
    service = "blade_node/set_parameters"

    def client():
        c = Peer(False)
        c.service(service, bt.SetParametersRequest, bt.SetParametersResponse)
        return c

    def call(c, n):
        r = c.call(service, timeout=10.0,
                   parameters=[parameter(f"no_such_parameter_{i:04d}", "x") for i in range(n)])
        return None if r is None else [len(r.results), r.results[0].successful,
                                       r.results[0].reason]

    p, q = client(), client()
    found = [p.wait_for_node(), q.wait_for_node()]
    calls = {"found": found, "p_small": call(p, 1), "q_small": call(q, 1)}
    calls["p_big"] = call(p, 1000)
    calls["p_after"] = call(p, 1)
    calls["q_after"] = call(q, 1)
    return {"calls": calls}


def stalled_readers(domain, seconds):
    """Reliable readers of state and state_batch that never take. Keep all with room for 10
    samples: once full, Cyclone acknowledges nothing more, so the readers are stalled however
    fast the machine is (a keep-last reader goes on acknowledging every sample, overwriting its
    own oldest, and is behind by the round trip only, which depends on the load). A full keep-all
    reader also holds up the receive thread of its process's domain, hence a process of its own."""
    from blade_types import BladeStateBatch
    stalled = DomainParticipant(domain)
    qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepAll,
              Policy.ResourceLimits(max_samples=10), Policy.Durability.Volatile)
    keep = [DataReader(stalled, Topic(stalled, "rt/" + n, t, qos=QOS), qos=qos)
            for n, t in (("state", BladeState), ("state_batch", BladeStateBatch))]
    time.sleep(seconds)
    return keep


def main():
    mode, seconds = sys.argv[1], float(sys.argv[2])
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    if mode == "stalled_readers":
        stalled_readers(domain, seconds)
        return
    dp = DomainParticipant(domain)
    states = DataReader(dp, Topic(dp, "rt/state", BladeState, qos=STREAM_QOS), qos=STREAM_QOS)
    rosout = DataReader(dp, Topic(dp, "rt/rosout", Log, qos=ROSOUT_QOS), qos=ROSOUT_QOS)
    out = {"sent": [], "rosout": [], "speeds": []}
    last = [None]

    def poll():
        for s in states.take(N=1000):
            last[0] = s.header.stamp.sec + s.header.stamp.nanosec * 1e-9
            out["speeds"].append([last[0], s.disc_speed, s.excitation_force])
        rosout_rows(rosout, out["rosout"])

    def writer(participant, topic, t):
        return DataWriter(participant, Topic(participant, topic, t, qos=QOS), qos=QOS)

    def wait_for_state():
        end = time.time() + 10
        while last[0] is None and time.time() < end:
            poll()
            time.sleep(0.01)

    def run_for(t):
        end = time.time() + t
        while time.time() < end:
            poll()
            time.sleep(0.005)

    if mode == "lengths":
        # One participant per type name on a topic: a participant holds one type per topic.
        dps = [DomainParticipant(domain) for _ in range(4)]
        short_float = writer(dps[0], "rt/excitation_amplitude_cmd", Float64Of7)
        short_speed = writer(dps[1], "rt/disc_speed_command", DiscSpeedCommandOf15)
        no_nul = writer(dps[2], "rt/excitation_cmd", ExcitationCommandNoNul)
        long_speed = writer(dps[3], "rt/disc_speed_cmd", Float64Of12)
        good_speed = writer(dp, "rt/disc_speed_command", DiscSpeedCommand)
        good_amplitude = writer(dp, "rt/excitation_amplitude_cmd", Float64)
        wait_for_state()
        run_for(1.0)  # discovery of the writers settles
        for _ in range(5):
            short_float.write(Float64Of7(data=[0, 0, 0, 0, 0, 0, 0x79]))
            short_speed.write(DiscSpeedCommandOf15(data=(le_double(300.0) + [0] * 7)))
            no_nul.write(ExcitationCommandNoNul(amplitude=50.0, engine_order=1.0,
                                                phase_form=list(b"paperX")))
            long_speed.write(Float64Of12(data=300.0, extra=[1, 2, 3, 4]))
            out["sent"].append([last[0], "bad"])
            run_for(0.1)
        run_for(1.0)
        # Well-formed commands after them still work: the subscriptions go on.
        good_amplitude.write(Float64(data=123.0))
        good_speed.write(DiscSpeedCommand(target_speed=500.0, ramp_time=0.0))
        out["sent"].append([last[0], "good"])
        run_for(max(0.0, seconds - 2.5))
    elif mode == "trigger_flood":
        out.update(trigger_flood(int(os.environ.get("FLOOD_CALLS", "10000")),
                                 float(os.environ.get("FLOOD_RATE", "2000"))))
        run_for(seconds)
    elif mode == "command_flood":
        from blade_types import ExcitationCommand
        speed = writer(dp, "rt/disc_speed_cmd", Float64)
        excitation = writer(dp, "rt/excitation_cmd", ExcitationCommand)
        wait_for_state()
        run_for(1.0)
        huge = "x" * 1_000_000
        sent = {"disc_speed_cmd": 0, "excitation_cmd": 0}
        end = time.time() + seconds
        while time.time() < end:
            for _ in range(200):
                speed.write(Float64(data=float("nan")))
                sent["disc_speed_cmd"] += 1
            if sent["excitation_cmd"] < 20:
                excitation.write(ExcitationCommand(amplitude=100.0, engine_order=1.0,
                                                   phase_form=huge))
                sent["excitation_cmd"] += 1
            poll()
        out["flood_sent"] = sent
        # Well-formed after the flood: taken.
        out["sent"].append([last[0], "good"])
        speed.write(Float64(data=500.0))
        run_for(2.5)
    elif mode == "setpoint_stream":
        # Accepted commands: a speed set-point every millisecond, each taken by the node (an
        # event, a history entry, a log line before throttling).
        speed = writer(dp, "rt/disc_speed_command", DiscSpeedCommand)
        wait_for_state()
        run_for(1.0)
        sent = {"disc_speed_command": 0}
        end = time.time() + seconds
        next_at = time.time()
        while time.time() < end:
            target = 100.0 + (sent["disc_speed_command"] % 500)
            speed.write(DiscSpeedCommand(target_speed=target, ramp_time=0.01))
            sent["disc_speed_command"] += 1
            next_at += 0.001
            if sent["disc_speed_command"] % 100 == 0:
                poll()
            delay = next_at - time.time()
            if delay > 0:
                time.sleep(delay)
        out["flood_sent"] = sent
    elif mode == "slow_reader":
        from blade_types import BladeStateBatch, SimulationStats
        # Reliable readers of state and state_batch that never take, in a process of their own
        # (stalled_readers), and a reader of stats here.
        import subprocess
        stalled = subprocess.Popen([sys.executable, __file__, "stalled_readers", str(seconds + 5)])
        stats = DataReader(dp, Topic(dp, "rt/stats", SimulationStats, qos=STREAM_QOS),
                           qos=STREAM_QOS)
        out["stats"] = []
        end = time.time() + seconds
        while time.time() < end:
            for s in stats.take(N=100):
                out["stats"].append([s.simulated_time, s.steps, s.dropped_samples, s.keeping_up])
            rosout_rows(rosout, out["rosout"])
            time.sleep(0.01)
        stalled.terminate()
        stalled.wait()
        out["stalled_readers"] = 2
    elif mode == "read_only":
        import blade_types as bt
        from control_peer import Peer
        c = Peer(False)
        c.service("blade_node/set_parameters", bt.SetParametersRequest, bt.SetParametersResponse)
        c.service("get_simulation_state", bt.GetSimulationStateRequest,
                  bt.GetSimulationStateResponse)
        out["found"] = c.wait_for_node()
        commands = {n: writer(dp, "rt/" + n, t) for n, t in
                    (("disc_speed_cmd", Float64), ("excitation_amplitude_cmd", Float64),
                     ("disc_speed_command", DiscSpeedCommand))}
        controls = {n: writer(dp, f"rq/{n}Request", bt.TriggerRequest)
                    for n in ("pause", "reset", "start_recording")}
        wait_for_state()
        run_for(2.0)
        out["command_readers"] = {n: len(w.get_matched_subscriptions()) for n, w in commands.items()}
        out["control_readers"] = {n: len(w.get_matched_subscriptions()) for n, w in controls.items()}
        r = c.call("blade_node/set_parameters", parameters=[bt.double_parameter("excitation.amplitude", 100.0)])
        out["set"] = None if r is None else [[x.successful, x.reason] for x in r.results]
        r = c.call("get_simulation_state", structure_needs_at_least_one_member=0)
        out["state_answered"] = r is not None
        commands["disc_speed_cmd"].write(Float64(data=100.0))
        run_for(1.0)
    elif mode == "big_reply":
        out.update(big_reply())
    else:
        raise SystemExit(f"unknown mode {mode!r}")
    json.dump(clean(out), sys.stdout)


if __name__ == "__main__":
    main()
