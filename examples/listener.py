"""Prints the contact's normal load N and friction force f1 as blade_node publishes them on `state`.

    launch_scripts/netns.sh bash -c '. launch_scripts/ros_env.sh; target/release/blade_node & sleep 2; python3 examples/listener.py --count 50; kill %1'

prints one line per BladeState message, then stops after 50 (without --count: at Ctrl-C):

    t =   2.5100 s  w =  583.68 rad/s  N =   177.96 N  f1 =   -35.592 N  slip
    t =   2.5200 s  w =  584.63 rad/s  N =   162.59 N  f1 =   -32.518 N  slip
    t =   2.5300 s  w =  585.54 rad/s  N =   165.00 N  f1 =    33.000 N  slip

t is the message's header.stamp (simulated time), w the disc speed. With --json the last line is
one JSON object: {"count": 50, "first_stamp": 2.51, "last_stamp": 3.0, "depth": 10, ...}.

Run it in the same network namespace and ROS_DOMAIN_ID as the node (rclpy, from ros_env.sh).
"""
import argparse
import json
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from blade_dynamics.msg import BladeState

CONTACT = {BladeState.STICK: "stick", BladeState.SLIP: "slip", BladeState.SEPARATED: "separated"}


def depth_for(rate_hz):
    """Keep-last depth for a subscription to a stream at rate_hz.

    A reliable writer keeps sending, and rclpy keeps at most `depth` samples that this process
    has not taken yet; what arrives beyond that replaces the oldest, unseen. Python can fall
    behind for tens of milliseconds (a garbage collection, a slow terminal), so the queue holds
    0.1 s of the stream and never fewer than rclpy's default 10: 10 at 100 Hz (the node's
    default publish_rate), 100 at 1 kHz, 500 at 5 kHz.
    """
    return max(10, int(round(rate_hz * 0.1)))


def node_publish_rate(node, target, timeout):
    """The node's publish_rate parameter (Hz), or None if it does not answer in time."""
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(node, target)
    if not client.wait_for_services(timeout_sec=timeout):
        return None
    future = client.get_parameters(["publish_rate"])
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    result = future.result()
    return result.values[0].double_value if result and result.values else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=0, help="stop after N messages (default: run until Ctrl-C)")
    ap.add_argument("--json", action="store_true", help="print a one-line JSON summary on exit")
    ap.add_argument("--rate", type=float, default=None,
                    help="the node's publish_rate (Hz) to size the queue for (default: ask the node, else 100)")
    ap.add_argument("--node", default="/blade_node", help="the node whose publish_rate to ask (default /blade_node)")
    ap.add_argument("--topic", default="state", help="BladeState topic (default state)")
    args = ap.parse_args()

    rclpy.init()
    node = Node("blade_listener")
    rate = args.rate
    if rate is None:
        rate = node_publish_rate(node, args.node, timeout=5.0) or 100.0
    depth = depth_for(rate)
    qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                     depth=depth, durability=DurabilityPolicy.VOLATILE)
    seen = {"count": 0, "first_stamp": None, "last_stamp": None}

    def on_state(m):
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if seen["first_stamp"] is None:
            seen["first_stamp"] = t
        seen["last_stamp"] = t
        seen["count"] += 1
        print(f"t = {t:8.4f} s  w = {m.disc_speed:7.2f} rad/s  N = {m.normal_load:8.2f} N  "
              f"f1 = {m.friction_force:9.3f} N  {CONTACT.get(m.contact_state, m.contact_state)}",
              flush=True)

    node.create_subscription(BladeState, args.topic, on_state, qos)
    try:
        while rclpy.ok() and (args.count <= 0 or seen["count"] < args.count):
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    if args.json:
        print(json.dumps({**seen, "depth": depth, "rate_hz": rate, "topic": node.resolve_topic_name(args.topic)}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
