"""Watches a bladed-disc node (blade_node with disc.blades >= 2): every batch of disc_state_batch
checked against the one before (none may be missing), and each second the worst blade's peak |y1|.

    launch_scripts/netns.sh bash -c '. launch_scripts/ros_env.sh; launch_scripts/blade_node.sh -p disc.blades:=24 -p disc.coupling_stiffness:=2e4 -p mistuning.scatter:=0.02 & sleep 2; python3 examples/disc_watch.py --duration 10; kill %1'

prints one line per second of simulated time:

    t = 13.00 s  w =  600.00 rad/s  batches 1085  lost 0  worst blade 18: 0.0020 m  node: x1.00, keeping up
    t = 14.00 s  w =  600.00 rad/s  batches 1185  lost 0  worst blade 18: 0.0020 m  node: x1.00, keeping up
    1197 batches of 24 blades (178524 bytes each), 0 samples lost; worst blade 13: 0.0741838058731163 m at t = 2.49 s

(that disc, seed 0, watched for 12 s from t = 2.16 s), then a summary. t is simulated time (the batches' stamps), w the disc speed; "node" is the node's
own `stats` (achieved real-time factor, whether it keeps up). With --json the last line is one
JSON object: {"batches": 1000, "lost": 0, "blades": 24, "bytes": 178524, ...}, bytes being the
size of the last batch as serialised (CDR, with its 4-byte encapsulation header).

Run it in the same network namespace and ROS_DOMAIN_ID as the node (rclpy, from ros_env.sh).
"""
import argparse
import json
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from blade_dynamics.msg import BladedDiscStateBatch, SimulationStats


def stamp(m):
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


class Watch:
    def __init__(self, node, topic, quiet):
        self.quiet = quiet
        self.batches = self.lost = self.samples = 0
        self.blades = None
        self.bytes = None
        self.next = None
        self.second = None
        self.peak = None  # (|y1|, blade) in the current second
        self.worst = (0.0, None, None)  # (|y1|, blade, t) over the whole watch
        self.stats = None
        self.first_stamp = self.last_stamp = None
        # A second of batches (100 at the default batch.period of 10 ms), reliable: a slow
        # moment of Python loses none.
        depth = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
        node.create_subscription(BladedDiscStateBatch, topic, self.on_batch, depth)
        node.create_subscription(SimulationStats, "stats", self.on_stats, QoSProfile(depth=10))

    def on_stats(self, m):
        self.stats = (m.real_time_factor, m.keeping_up)

    def on_batch(self, m):
        n, k, t = m.blades, len(m.disc_speed), stamp(m)
        if n == 0 or len(m.blade_displacement) != n * k:
            print(f"t = {t:.4f} s: a batch of {len(m.blade_displacement)} values for {k} samples of {n} blades; skipped")
            return
        if self.next is not None and t < self.next - 1e-3 * m.sample_period:
            # Time went back: the node was reset (or another run began); watch it from here.
            print(f"t = {t:.4f} s: the simulation went back from t = {self.next:.4f} s (a reset)")
        elif self.next is not None and t - self.next > 1e-3 * m.sample_period:
            missing = round((t - self.next) / m.sample_period)
            self.lost += max(missing, 1)
            print(f"t = {t:.4f} s: {missing} samples missing before this batch")
        self.next = t + k * m.sample_period
        self.batches += 1
        self.samples += k
        self.blades = n
        self.bytes = len(serialize_message(m))
        self.first_stamp = t if self.first_stamp is None else self.first_stamp
        self.last_stamp = t
        y = m.blade_displacement
        a, j = max((abs(y[i]), i % n) for i in range(len(y)))
        if self.peak is None or a > self.peak[0]:
            self.peak = (a, j)
        if a > self.worst[0]:
            self.worst = (a, j, t)
        second = int(t)
        if self.second is None:
            self.second = second
        elif second != self.second:
            self.line(second, m.disc_speed[-1])
            self.second, self.peak = second, None

    def line(self, second, w):
        if self.quiet:
            return
        node = (f"node: x{self.stats[0]:.2f}, {'keeping up' if self.stats[1] else 'NOT keeping up'}"
                if self.stats else "node: no stats yet")
        a, j = self.peak
        print(f"t = {second:5.2f} s  w = {w:7.2f} rad/s  batches {self.batches:4d}  lost {self.lost}  "
              f"worst blade {j}: {a:.4f} m  {node}", flush=True)

    def summary(self):
        return {"batches": self.batches, "lost": self.lost, "samples": self.samples,
                "blades": self.blades, "bytes": self.bytes, "first_stamp": self.first_stamp,
                "last_stamp": self.last_stamp, "worst_blade": self.worst[1],
                "worst_abs_y1_m": self.worst[0], "worst_at_s": self.worst[2],
                "node_real_time_factor": self.stats[0] if self.stats else None,
                "node_keeping_up": self.stats[1] if self.stats else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=0.0,
                    help="stop after this many seconds of wall time (default: at Ctrl-C)")
    ap.add_argument("--topic", default="disc_state_batch", help="the BladedDiscStateBatch topic")
    ap.add_argument("--json", action="store_true", help="print a one-line JSON summary on exit")
    ap.add_argument("--quiet", action="store_true", help="no line per second")
    args = ap.parse_args()
    rclpy.init()
    node = Node("disc_watch")
    watch = Watch(node, args.topic, args.quiet)
    end = time.monotonic() + args.duration if args.duration > 0 else None
    try:
        while end is None or time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    except KeyboardInterrupt:
        pass
    s = watch.summary()
    print(f"{s['batches']} batches of {s['blades']} blades ({s['bytes']} bytes each), {s['lost']} samples lost; "
          f"worst blade {s['worst_blade']}: {s['worst_abs_y1_m']} m at t = {s['worst_at_s']} s")
    if args.json:
        print(json.dumps(s))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
