"""A Cyclone DDS peer of blade_node, written without any code of this project's Rust side.

    python3 tests/wire/peer.py receive SECONDS        # record what the node publishes
    python3 tests/wire/peer.py command SECONDS        # also send commands and a parameter set

Prints one JSON object on stdout: the samples received per topic, and for `command` the
instants (stamps of the last state seen) at which each command was sent, and the replies.
Run it in the same private network namespace and ROS_DOMAIN_ID as the node
(launch_scripts/netns.sh).
"""
import json
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from jsonout import clean
from blade_types import (BladeState, BladeStateBatch, Clock, DiscSpeedCommand, ExcitationCommand,
                         Float64, JointState, Log, ShortFloat64, SetParametersRequest, SetParametersResponse,
                         SimulationStats, WrenchStamped, double_parameter)

QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10),
          Policy.Durability.Volatile)
STREAM_QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000),
                 Policy.Durability.Volatile)


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


def main():
    mode, seconds = sys.argv[1], float(sys.argv[2])
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    topics = {
        "state": BladeState, "state_batch": BladeStateBatch, "joint_states": JointState,
        "contact_wrench": WrenchStamped, "clock": Clock, "stats": SimulationStats, "rosout": Log,
    }
    # BLADE_NS: the node's namespace (e.g. disc/blade_00/); /clock and /rosout are absolute.
    ns = os.environ.get("BLADE_NS", "")
    name = lambda n: "rt/" + (n if n in ("clock", "rosout") else ns + n)
    readers = {n: DataReader(dp, Topic(dp, name(n), t, qos=STREAM_QOS), qos=STREAM_QOS)
               for n, t in topics.items()}
    out = {n: [] for n in topics}
    out["sent"] = []
    out["parameter_replies"] = []
    writers = {}
    if mode == "command":
        for name, t in [("disc_speed_cmd", Float64), ("excitation_cmd", ExcitationCommand),
                        ("excitation_amplitude_cmd", Float64),
                        ("disc_speed_command", DiscSpeedCommand)]:
            writers[name] = DataWriter(dp, Topic(dp, "rt/" + name, t, qos=QOS), qos=QOS)
        # Its own participant: one participant cannot hold one topic with two types.
        dp_short = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
        writers["disc_speed_cmd_short"] = DataWriter(
            dp_short, Topic(dp_short, "rt/disc_speed_cmd", ShortFloat64, qos=QOS), qos=QOS)
        request = DataWriter(dp, Topic(dp, "rq/blade_node/set_parametersRequest",
                                       SetParametersRequest, qos=QOS), qos=QOS)
        reply = DataReader(dp, Topic(dp, "rr/blade_node/set_parametersReply",
                                     SetParametersResponse, qos=QOS), qos=QOS)
    # A schedule of (wall time after the first state, action).
    schedule = [
        # Undecodable: the subscription must skip it and take the next one.
        (0.5, "disc_speed_cmd_short", ShortFloat64(data=7)),
        (1.0, "disc_speed_cmd", Float64(data=300.0)),
        (1.0, "excitation_cmd", ExcitationCommand(amplitude=200.0, engine_order=1.0, phase_form="")),
        (3.5, "disc_speed_cmd", Float64(data=float("nan"))),
        (3.5, "disc_speed_cmd", Float64(data=-5.0)),
        (3.5, "disc_speed_command", DiscSpeedCommand(target_speed=1e9, ramp_time=0.0)),
        (3.5, "excitation_amplitude_cmd", Float64(data=-1.0)),
        (3.5, "excitation_cmd", ExcitationCommand(amplitude=100.0, engine_order=0.0, phase_form="")),
        (3.5, "excitation_cmd", ExcitationCommand(amplitude=100.0, engine_order=1.0, phase_form="sideways")),
        (4.0, "set_parameters", ("excitation.amplitude", 100.0)),
        (4.5, "set_parameters", ("integration.step", 1e-5)),
    ] if mode == "command" else []
    first = None
    end = time.time() + seconds
    while time.time() < end:
        for n, r in readers.items():
            for s in r.take(N=1000):
                if n == "state":
                    first = first or time.time()
                    out[n].append([stamp(s.header), s.blade_displacement, s.blade_velocity,
                                   s.damper_displacement, s.damper_velocity, s.normal_load,
                                   s.friction_force, s.contact_state, s.disc_speed,
                                   s.disc_acceleration, s.excitation_force,
                                   s.undamped_blade_displacement, s.relative_displacement])
                elif n == "state_batch":
                    out[n].append([stamp(s.header), s.sample_period, list(s.blade_displacement),
                                   list(s.friction_force), list(s.contact_state),
                                   list(s.excitation_force), list(s.disc_speed)])
                elif n == "joint_states":
                    out[n].append([stamp(s.header), list(s.name), list(s.position), list(s.velocity), list(s.effort)])
                elif n == "contact_wrench":
                    out[n].append([stamp(s.header), s.wrench.force.y, s.wrench.force.z])
                elif n == "clock":
                    out[n].append(s.clock.sec + s.clock.nanosec * 1e-9)
                elif n == "stats":
                    out[n].append([s.simulated_time, s.real_time_factor, s.overruns, s.dropped_samples, s.keeping_up])
                elif n == "rosout":
                    out[n].append([s.level, s.name, s.msg])
        if mode == "command":
            for s in reply.take(N=10):
                out["parameter_replies"].append([[r.successful, r.reason] for r in s.results])
        while first and schedule and time.time() - first >= schedule[0][0]:
            _, name, msg = schedule.pop(0)
            last = out["state"][-1][0] if out["state"] else None
            if name == "set_parameters":
                request.write(SetParametersRequest(parameters=[double_parameter(*msg)]))
                out["sent"].append([last, name, list(msg)])
            else:
                writers[name].write(msg)
                out["sent"].append([last, name, repr(msg)])
        time.sleep(0.002)
    json.dump(clean(out), sys.stdout)


if __name__ == "__main__":
    main()
