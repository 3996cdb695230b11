"""A Cyclone DDS peer of a fleet of blade_node processes (launch_scripts/fleet.sh).

    python3 tests/wire/fleet_peer.py BLADES SECONDS TARGET

Subscribes to /disc/blade_NN/state of every blade; once this peer has received 1 s of
simulated time from every blade (a blade that matched late is heard from for as long as one that
matched early) and every blade's subscription is matched, publishes TARGET (rad/s) once on the
shared /disc/disc_speed_cmd; once every blade has then published a disc speed of TARGET, or
after SECONDS of wall time at the latest, prints one JSON object: per blade, the (stamp, y1, disc_speed) samples
received, and the stamp each blade had reached when the command went out. Run it in the same
private network namespace and ROS_DOMAIN_ID as the fleet (launch_scripts/netns.sh).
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

from blade_types import BladeState, Float64

# Simulated seconds received from every blade before the command goes out.
HEARD_FOR = 1.0
QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(1000),
          Policy.Durability.Volatile)


def main():
    blades, seconds, target = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    readers = [DataReader(dp, Topic(dp, f"rt/disc/blade_{i:02d}/state", BladeState, qos=QOS),
                          qos=QOS) for i in range(blades)]
    cmd = DataWriter(dp, Topic(dp, "rt/disc/disc_speed_cmd", Float64, qos=QOS), qos=QOS)
    out = {"blades": [[] for _ in range(blades)], "sent_at": None}
    end = time.time() + seconds
    while time.time() < end:
        for i, r in enumerate(readers):
            for s in r.take(N=1000):
                out["blades"][i].append([s.header.stamp.sec + s.header.stamp.nanosec * 1e-9,
                                         s.blade_displacement, s.disc_speed])
        last = [b[-1][0] if b else -1.0 for b in out["blades"]]
        heard = [b[-1][0] - b[0][0] if b else -1.0 for b in out["blades"]]
        if (out["sent_at"] is None and min(heard) >= HEARD_FOR
                and len(cmd.get_matched_subscriptions()) >= blades):
            cmd.write(Float64(data=target))
            out["sent_at"] = last
        if out["sent_at"] is not None and all(
                b[-1][0] > t and b[-1][2] == target for b, t in zip(out["blades"], out["sent_at"])):
            break
        time.sleep(0.005)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
