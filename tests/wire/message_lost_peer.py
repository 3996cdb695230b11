"""What `ros2 topic echo` would report as lost ("A message was lost!!!") against blade_node: a
real ROS 2 peer, rclpy (ROS 2 Kilted) on rmw_fastrtps_cpp, counting the `message_lost` QoS
events of its subscriptions. Written without any code of this project's Rust side.

    python3 tests/wire/message_lost_peer.py late SECONDS     # late joiners, one participant
    python3 tests/wire/message_lost_peer.py fresh SECONDS    # late joiners, a participant each
    python3 tests/wire/message_lost_peer.py stream SECONDS   # one subscription per topic

`late`: on each of joint_states, /clock and state, LOST_RUNS times (default 6) in turn: a fresh
subscription is created, spun until its first message (at most SECONDS) and LOST_LINGER s more
(default 0.2; `ros2 topic echo --once` exits at the first message), then destroyed. `fresh`: the
same, each subscription in a fresh participant (its own rclpy context) spun LOST_SETTLE s
(default 0.5, as ros2cli's DirectNode) before it subscribes, as each `ros2 topic echo` process
is. `stream`: one subscription per topic for SECONDS.

The QoS is the one `ros2 topic echo` chooses against the node (ros2topic/verb/echo.py,
choose_qos: the sensor_data profile, KEEP_LAST 5, made RELIABLE and VOLATILE because every
publisher is): RELIABLE, VOLATILE, KEEP_LAST 5.

Prints one JSON object:
  late / fresh: {"mode", "runs", "topics": {TOPIC: {"received": runs that got a message,
                 "runs_with_loss", "lost_total", "lost_before_first": [per run],
                 "lost": [per run]}}}
  stream: {"mode", "seconds", "topics": {TOPIC: {"received", "lost_events", "lost_total",
           "lost_after_first": lost once the first message was in (the join left out)}}}
LOST_TRACE=1 also writes a timestamped line on stderr per subscription, first message and
message_lost event (to line up with a capture). Run it in the same private network namespace
and ROS_DOMAIN_ID as the node.
"""
import json
import os
import sys
import time

import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy, DurabilityPolicy

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from blade_dynamics.msg import BladeState

TRACE = os.environ.get("LOST_TRACE") == "1"  # a timestamped line on stderr per event
NS = os.environ.get("BLADE_NS", "")  # e.g. "disc/blade_00/"
NODE = os.environ.get("BLADE_NODE_NAME", "blade_node")
TOPICS = [("joint_states", f"/{NS}joint_states", JointState), ("clock", "/clock", Clock),
          ("state", f"/{NS}state", BladeState)]
# What `ros2 topic echo` subscribes with here (see the module docstring).
ECHO_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=5, durability=DurabilityPolicy.VOLATILE)


class Counted:
    """One subscription and what it saw: messages, message_lost events and their total."""

    def __init__(self, node, name, msg_type):
        self.received = 0
        self.lost_events = 0
        self.lost_total = 0
        self.lost_before_first = 0
        self.sub = node.create_subscription(
            msg_type, name, self._on_msg, ECHO_QOS,
            event_callbacks=SubscriptionEventCallbacks(message_lost=self._on_lost))

    def _on_msg(self, _msg):
        self.received += 1
        if self.received == 1:
            trace(f"first message on {self.sub.topic_name}")

    def _on_lost(self, info):
        self.lost_events += 1
        trace(f"lost change={info.total_count_change} total={info.total_count} on {self.sub.topic_name}")
        self.lost_total = info.total_count
        if self.received == 0:
            self.lost_before_first = info.total_count


def trace(text):
    if TRACE:
        print(f"{time.time():.6f} {text}", file=sys.stderr, flush=True)


def spin(executor, seconds, until=None):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.005)
        if until is not None and until():
            return True
    return until() if until is not None else True


def wait_for_node(node, executor, seconds=20.0):
    fq = f"/{NS}{NODE}".replace("//", "/").rstrip("/")
    if not spin(executor, seconds, lambda: any(
            (ns.rstrip("/") + "/" + n) == fq for n, ns in node.get_node_names_and_namespaces())):
        raise SystemExit(f"node {fq} not seen in {seconds} s")


class Participant:
    """An rclpy node in a context of its own (so a DDS participant of its own)."""

    def __init__(self, name):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def one_late_joiner(p, name, msg_type, timeout, linger):
    c = Counted(p.node, name, msg_type)
    trace(f"subscribed {name}")
    got = spin(p.executor, timeout, lambda: c.received > 0)
    if got:
        spin(p.executor, linger)
    p.node.destroy_subscription(c.sub)
    return got, c


def late(fresh, timeout):
    runs = int(os.environ.get("LOST_RUNS", "6"))
    linger = float(os.environ.get("LOST_LINGER", "0.2"))
    main = Participant(f"message_lost_peer_{os.getpid()}")
    wait_for_node(main.node, main.executor)
    spin(main.executor, 1.0)  # let the node's endpoints be discovered
    out = {}
    for key, name, msg_type in TOPICS:
        t = out[key] = {"received": 0, "runs_with_loss": 0, "lost_total": 0,
                        "lost_before_first": [], "lost": []}
        for i in range(runs):
            if fresh:
                p = Participant(f"message_lost_echo_{os.getpid()}_{key}_{i}")
                # As ros2cli's DirectNode: 0.5 s of spinning before subscribing (LOST_SETTLE).
                spin(p.executor, float(os.environ.get("LOST_SETTLE", "0.5")))
            else:
                p = main
            got, c = one_late_joiner(p, name, msg_type, timeout, linger)
            if fresh:
                p.close()
            t["received"] += got
            t["runs_with_loss"] += c.lost_total > 0
            t["lost_total"] += c.lost_total
            t["lost_before_first"].append(c.lost_before_first)
            t["lost"].append(c.lost_total)
    main.close()
    return {"mode": "fresh" if fresh else "late", "runs": runs, "topics": out}


def stream(seconds):
    p = Participant(f"message_lost_peer_{os.getpid()}")
    wait_for_node(p.node, p.executor)
    subs = {key: Counted(p.node, name, msg_type) for key, name, msg_type in TOPICS}
    spin(p.executor, seconds)
    out = {k: {"received": c.received, "lost_events": c.lost_events, "lost_total": c.lost_total,
               "lost_after_first": c.lost_total - c.lost_before_first}
           for k, c in subs.items()}
    p.close()
    return {"mode": "stream", "seconds": seconds, "topics": out}


def main():
    mode, seconds = sys.argv[1], float(sys.argv[2])
    if mode in ("late", "fresh"):
        result = late(mode == "fresh", seconds)
    elif mode == "stream":
        result = stream(seconds)
    else:
        raise SystemExit("usage: message_lost_peer.py late|fresh|stream SECONDS")
    json.dump(result, sys.stdout)
    print()


if __name__ == "__main__":
    main()
