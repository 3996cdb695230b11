"""The rclpy side of benches/rclpy_reception.rs: a subscriber as a user's script would be, on
rclpy of ROS 2 Kilted (rmw_fastrtps_cpp). It measures; the bench runs it and does the sums.

    python3 benches/rclpy_reception.py reception DEPTH SECONDS [events]
    python3 benches/rclpy_reception.py latency COUNT SPACING_S [STATE_DEPTH]

reception  subscribes to `state` (reliable, keep-last DEPTH) and to `stats`; from 1 s after the
           first message on, for SECONDS of wall time, keeps every stamp [ns] it takes and the
           node's stats at both ends; prints them and its own CPU time as one JSON object.
           Spins rclpy's SingleThreadedExecutor (what rclpy.spin uses), or with `events`
           rclpy.experimental.EventsExecutor.
latency    publishes COUNT distinct values on `excitation_amplitude_cmd`, SPACING_S apart, and
           times each from just before publish() to the callback that takes the node's /rosout
           line "accepted excitation_amplitude_cmd VALUE"; with STATE_DEPTH, the same process
           also takes `state` (at the node's rate) meanwhile. Prints the times [ms] as JSON.

Run in the node's network namespace and ROS_DOMAIN_ID (the bench does).
"""
import json
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from blade_dynamics.msg import BladeState, SimulationStats
from rcl_interfaces.msg import Log
from std_msgs.msg import Float64

WARM_UP = 1.0  # s of wall time after the first message, not counted (discovery, first bursts)


def qos(depth, durability=DurabilityPolicy.VOLATILE):
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=depth, durability=durability)


def spin_until(executor, deadline, done=lambda: False):
    while time.monotonic() < deadline and not done():
        executor.spin_once(timeout_sec=max(0.0, min(0.01, deadline - time.monotonic())))
    return done()


def stats_dict(m):
    return {"stamp": m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, "overruns": m.overruns,
            "dropped_samples": m.dropped_samples, "real_time_factor": m.real_time_factor}


def reception(node, executor, depth, seconds):
    stamps, measuring, stats, first = [], [False], [], [None]

    def on_state(m):
        if measuring[0]:
            stamps.append(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)
        elif first[0] is None:
            first[0] = time.monotonic()

    node.create_subscription(BladeState, "state", on_state, qos(depth))
    node.create_subscription(SimulationStats, "stats", lambda m: stats.append(stats_dict(m)), qos(10))
    if not spin_until(executor, time.monotonic() + 20.0, lambda: first[0] is not None):
        return {"error": "no state within 20 s"}
    spin_until(executor, first[0] + WARM_UP)
    measuring[0] = True
    n_stats = len(stats)
    cpu0, wall0 = time.process_time(), time.monotonic()
    spin_until(executor, wall0 + seconds)
    measuring[0] = False
    cpu, wall = time.process_time() - cpu0, time.monotonic() - wall0
    window_stats = stats[max(0, n_stats - 1):]
    return {"depth": depth, "stamps_ns": stamps, "wall_s": wall, "cpu_s": cpu,
            "stats_first": window_stats[0] if window_stats else None,
            "stats_last": window_stats[-1] if window_stats else None}


def latency(node, executor, count, spacing, state_depth):
    prefix = "accepted excitation_amplitude_cmd "
    sent, answered = {}, {}

    def on_log(m):
        now = time.perf_counter()
        if m.msg.startswith(prefix):
            v = float(m.msg[len(prefix):])
            if v in sent and v not in answered:
                answered[v] = now

    pub = node.create_publisher(Float64, "excitation_amplitude_cmd", qos(10))
    # Our own volatile subscription to the node's transient-local /rosout: no old lines.
    rosout = node.create_subscription(Log, "/rosout", on_log, qos(1000))
    states = [0]
    if state_depth:
        node.create_subscription(BladeState, "state", lambda m: states.__setitem__(0, states[0] + 1),
                                 qos(state_depth))
    if not spin_until(executor, time.monotonic() + 20.0,
                      lambda: pub.get_subscription_count() > 0 and rosout.get_publisher_count() > 0):
        return {"error": "node not matched within 20 s"}
    spin_until(executor, time.monotonic() + WARM_UP)  # both directions matched, queues settled
    next_at = time.monotonic()
    for i in range(count):
        v = 200.0 + 0.25 * i  # distinct, exact in binary, within the allowed F0 >= 0 N
        sent[v] = time.perf_counter()
        pub.publish(Float64(data=v))
        next_at += spacing
        spin_until(executor, next_at)
    spin_until(executor, time.monotonic() + 2.0, lambda: len(answered) == len(sent))
    return {"count": count, "spacing_s": spacing, "state_depth": state_depth, "states_taken": states[0],
            "latencies_ms": [(answered[v] - t) * 1e3 for v, t in sent.items() if v in answered],
            "unanswered": len(sent) - len(answered)}


def main():
    mode = sys.argv[1]
    rclpy.init()
    node = Node("rclpy_reception_bench")
    if mode == "reception":
        events = len(sys.argv) > 4 and sys.argv[4] == "events"
        executor = EventsExecutor() if events else SingleThreadedExecutor()
        executor.add_node(node)
        out = reception(node, executor, int(sys.argv[2]), float(sys.argv[3]))
        out["executor"] = "events" if events else "single_threaded"
    elif mode == "latency":
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        out = latency(node, executor, int(sys.argv[2]), float(sys.argv[3]),
                      int(sys.argv[4]) if len(sys.argv) > 4 else 0)
    else:
        raise SystemExit(f"unknown mode {mode!r}: reception or latency")
    print(json.dumps(out))
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
