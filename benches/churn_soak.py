"""The churning subscriber of benches/churn_soak.rs: one visit of a `state` subscriber, as a
user's process that starts, listens for a while and exits would make. A Cyclone DDS peer
(tests/wire/blade_types.py for the type), so a new DDS participant each run.

    python3 benches/churn_soak.py SECONDS [best_effort]

Opens a participant, subscribes to `rt/state` (reliable unless `best_effort`, keep-last 10,
volatile: a ROS 2 default subscription), takes what arrives for SECONDS of wall time after the
reader is created, deletes the participant and prints {"received": N} on stdout.

Run in the node's network namespace and ROS_DOMAIN_ID (the bench does).
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "wire"))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from blade_types import BladeState  # noqa: E402


def main():
    seconds = float(sys.argv[1])
    best_effort = len(sys.argv) > 2 and sys.argv[2] == "best_effort"
    reliability = (Policy.Reliability.BestEffort if best_effort
                   else Policy.Reliability.Reliable(duration(seconds=1)))
    qos = Qos(reliability, Policy.History.KeepLast(10), Policy.Durability.Volatile)
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    reader = DataReader(dp, Topic(dp, "rt/" + os.environ.get("BLADE_NS", "") + "state",
                                  BladeState, qos=qos), qos=qos)
    received = 0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        received += len(reader.take(N=1000))
        time.sleep(0.005)
    # Leave as a process that ends cleanly does: the participant is deleted (SPDP dispose).
    reader = None
    dp = None
    json.dump({"received": received}, sys.stdout)


if __name__ == "__main__":
    main()
