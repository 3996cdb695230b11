"""`ros2 topic pub --once` and `ros2 service call`, done by a Cyclone DDS peer, N times each:
a fresh writer (or a client in a fresh participant, as `ros2 service call` is) waits until it
sees the node's reader matched, sends one sample (or request) and is deleted at once. Written without any code of this project's Rust side.

    python3 tests/wire/once_peer.py once SECONDS      # ONCE_COUNT times each (default 100)

Prints one JSON object: how many were sent, the amplitudes that took effect (from the node's
`events`), the refusals it logged (from /rosout, with the ones its throttling counted), and how
many Trigger calls were answered. Run it in the same private
network namespace and ROS_DOMAIN_ID as the node.
"""
import json
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.util import duration

import blade_types as bt
from control_peer import Peer
from jsonout import clean, excitation_amplitude, throttled_count


def main():
    n = int(os.environ.get("ONCE_COUNT", "100"))
    p = Peer(False)
    rosout_qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000),
                     Policy.Durability.TransientLocal)
    rosout = p.DataReader(p.dp, p.Topic(p.dp, "rt/rosout", bt.Log, qos=rosout_qos), qos=rosout_qos)
    # What took effect: the node's events (latched), one EXCITATION event per accepted command.
    events = p.DataReader(p.dp, p.Topic(p.dp, "rt/events", bt.SimulationEvent, qos=rosout_qos),
                          qos=rosout_qos)
    amplitudes = []
    topic = p.Topic(p.dp, "rt/excitation_amplitude_cmd", bt.Float64, qos=p.qos)
    lines = []

    def drain():
        for m in rosout.take(N=1000):
            lines.append(m.msg)
        for e in events.take(N=1000):
            if e.kind == 3:
                amplitudes.append(excitation_amplitude(e.parameters))

    def matched(entity, how, timeout=10.0):
        end = time.time() + timeout
        while time.time() < end:
            if getattr(entity, how)():
                return True
            p.pump(0.002)
        return False

    p.pump(1.0)
    for values in ([100.0 + i for i in range(n)], [-1.0 - i for i in range(n)]):
        for v in values:
            w = p.DataWriter(p.dp, topic, qos=p.qos)
            matched(w, "get_matched_subscriptions")
            w.write(bt.Float64(data=v))
            del w  # deleted at once, as `ros2 topic pub --once` does
            drain()
    answered = 0
    for i in range(n):
        # A fresh client alone in a fresh participant, as `ros2 service call` is.
        name = "pause" if i % 2 == 0 else "unpause"
        q = Peer(False)
        q.service(name, bt.TriggerRequest, bt.TriggerResponse)
        _, w, r = q.services[name]
        matched(w, "get_matched_subscriptions")
        matched(r, "get_matched_publications")
        answered += q.call(name, timeout=10.0, structure_needs_at_least_one_member=0) is not None
        del q, w, r
        drain()
    end = time.time() + 3.0
    while time.time() < end:
        drain()
        p.pump(0.05)
    refused = throttled_count(lines, "rejected excitation_amplitude_cmd",
                              "rejected excitation_amplitude_cmd")
    json.dump(clean({"sent_valid": n, "sent_bad": n, "accepted": amplitudes, "refused": refused,
                     "service_answers": answered, "service_calls": n}), sys.stdout)


if __name__ == "__main__":
    if sys.argv[1] != "once":
        raise SystemExit("usage: once_peer.py once SECONDS")
    main()
