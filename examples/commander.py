"""Steps the disc speed through the blade's resonance and prints the peak blade vibration at each step.

    launch_scripts/netns.sh bash -c '. launch_scripts/ros_env.sh; target/release/blade_node --ros-args -p disc.profile:=constant 2>/dev/null & sleep 2; python3 examples/commander.py; kill %1'

prints, after the resonance it expects, one line per speed step (about 35 s in all):

    resonance expected at omega_n / EO = 894.4 rad/s (k1 = 400000 N/m, m1 = 0.5 kg, EO = 1); 13 steps 760.3 -> 1028.6 rad/s
    step  1/13: target  760.26 rad/s  reached  760.26 rad/s  peak |y1| =  12.798 mm, second half   3.624 mm  (t = 3.22 .. 5.22 s)
    ...
    step  6/13: target  872.07 rad/s  reached  872.07 rad/s  peak |y1| =  33.210 mm, second half  19.327 mm  (t = 15.71 .. 17.71 s)
    step  7/13: target  894.43 rad/s  reached  894.43 rad/s  peak |y1| = 290.204 mm, second half 290.204 mm  (t = 18.21 .. 20.21 s)
    step  8/13: target  916.79 rad/s  reached  916.79 rad/s  peak |y1| = 137.244 mm, second half  24.160 mm  (t = 20.71 .. 22.71 s)
    step  9/13: target  939.15 rad/s  reached  939.15 rad/s  peak |y1| =  12.119 mm, second half   9.465 mm  (t = 23.21 .. 25.21 s)
    ...
    largest peak |y1| in a second half: 290.204 mm at 894.43 rad/s

Each step publishes a blade_dynamics/DiscSpeedCommand (target_speed, ramp_time = --ramp) on
`disc_speed_command`, waits until the disc has reached the target, then holds it for --dwell
seconds of simulated time and takes the peak |y1| over that dwell and over its second half
(the step after the resonance starts with the resonant vibration still dying away). The blade's
natural frequency is omega_n = sqrt(k1 / m1) (paper Table 1: 4e5 N/m, 0.5 kg, 894 rad/s or 142 Hz) and
the excitation runs at EO times the disc speed, so the resonance is at omega_n / EO; the default
range is that speed +-15 %, with k1, m1 and EO asked from the node.

The peak comes from `state_batch` (every sample at 10 kHz), not `state`: at the default 100 Hz
`state` samples a 142 Hz vibration at a few phases only and can miss its peak entirely.

Start the node with -p disc.profile:=constant (its default spin-up would also move the disc).
With --json the last line is one JSON object with every step. Exit code 0 when every step
reached its target, 1 otherwise.
"""
import argparse
import json
import math
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from blade_dynamics.msg import BladeStateBatch, DiscSpeedCommand

# The paper's blade (Table 1), for when the node does not answer parameter requests.
PAPER = {"blade.stiffness": 4e5, "blade.mass": 0.5, "excitation.engine_order": 1.0}


def qos(depth):
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=depth, durability=DurabilityPolicy.VOLATILE)


def node_parameters(node, target, names, timeout=5.0):
    """{name: value} of the node's parameters, or {} if it does not answer in time."""
    client = AsyncParameterClient(node, target)
    if not client.wait_for_services(timeout_sec=timeout):
        return {}
    future = client.get_parameters(names)
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    if future.result() is None:
        return {}
    return {n: parameter_value_to_python(v) for n, v in zip(names, future.result().values)}


class Batches:
    """The samples of `state_batch` as they arrive: (simulated time [s], w [rad/s], y1 [m])."""

    def __init__(self, node, topic):
        self.samples = []
        # 100 messages = 1 s of batches at the default batch.period of 0.01 s.
        node.create_subscription(BladeStateBatch, topic, self._on, qos(100))

    def _on(self, m):
        t0 = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        for i, (w, y1) in enumerate(zip(m.disc_speed, m.blade_displacement)):
            self.samples.append((t0 + i * m.sample_period, w, y1))

    def take(self):
        out, self.samples = self.samples, []
        return out


def spin_until(node, predicate, wall_timeout):
    end = time.monotonic() + wall_timeout
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        if predicate():
            return True
    return False


def run_step(node, batches, target, dwell, wall_timeout):
    """Holds `target` for `dwell` s of simulated time once the disc has reached it; the peak
    |y1| over the dwell and over its second half (what is left of the previous step's
    vibration has died down more by then)."""
    start, last, peak, late_peak, n = None, None, 0.0, 0.0, 0
    end = time.monotonic() + wall_timeout
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
        for t, w, y1 in batches.take():
            if start is None:
                # The cosine ramp ends exactly on the target speed.
                if abs(w - target) <= 1e-6 * max(1.0, target):
                    start = t
                else:
                    continue
            if t > start + dwell:
                return {"target": target, "reached": last[1], "peak_y1": peak,
                        "peak_y1_second_half": late_peak, "dwell_start": start,
                        "dwell_end": last[0], "samples": n}
            last, n = (t, w), n + 1
            peak = max(peak, abs(y1))
            if t >= start + dwell / 2:
                late_peak = max(late_peak, abs(y1))
    return {"target": target, "reached": last[1] if last else None, "peak_y1": peak if n else None,
            "peak_y1_second_half": late_peak if n else None, "dwell_start": start,
            "dwell_end": last[0] if last else None, "samples": n,
            "error": f"target not held for {dwell} s within {wall_timeout:.0f} s"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="w_from", type=float, default=None,
                    help="first target speed [rad/s] (default: 0.85 omega_n / EO)")
    ap.add_argument("--to", dest="w_to", type=float, default=None,
                    help="last target speed [rad/s] (default: 1.15 omega_n / EO)")
    ap.add_argument("--steps", type=int, default=13, help="target speeds, both ends included (default 13)")
    ap.add_argument("--dwell", type=float, default=2.0, help="simulated time held at each target [s] (default 2)")
    ap.add_argument("--ramp", type=float, default=0.5, help="ramp_time of each speed change [s] (default 0.5)")
    ap.add_argument("--node", default="/blade_node", help="the node to ask for k1, m1 and EO (default /blade_node)")
    ap.add_argument("--json", action="store_true", help="print a one-line JSON summary at the end")
    args = ap.parse_args()
    if args.steps < 1 or args.dwell <= 0 or args.ramp <= 0:
        ap.error("--steps must be >= 1, --dwell and --ramp > 0")

    rclpy.init()
    node = Node("blade_commander")
    names = ["blade.stiffness", "blade.mass", "excitation.engine_order", "disc.profile"]
    got = node_parameters(node, args.node, names)
    p = {**PAPER, **{k: v for k, v in got.items() if v is not None}}
    if got and p.get("disc.profile") != "constant":
        print(f"warning: the node runs disc.profile {p.get('disc.profile')!r}; start it with "
              "-p disc.profile:=constant", file=sys.stderr)
    omega_n = math.sqrt(p["blade.stiffness"] / p["blade.mass"])
    resonance = omega_n / p["excitation.engine_order"]
    source = "" if got else ", the paper's values: the node did not answer"
    w_from = args.w_from if args.w_from is not None else 0.85 * resonance
    w_to = args.w_to if args.w_to is not None else 1.15 * resonance
    targets = [w_from + (w_to - w_from) * i / max(1, args.steps - 1) for i in range(args.steps)]
    print(f"resonance expected at omega_n / EO = {resonance:.1f} rad/s (k1 = {p['blade.stiffness']:g} N/m, "
          f"m1 = {p['blade.mass']:g} kg, EO = {p['excitation.engine_order']:g}{source}); "
          f"{args.steps} steps {w_from:.1f} -> {w_to:.1f} rad/s", flush=True)

    pub = node.create_publisher(DiscSpeedCommand, "disc_speed_command", qos(10))
    batches = Batches(node, "state_batch")
    # A command published before the node's subscription is matched would go nowhere.
    if not spin_until(node, lambda: pub.get_subscription_count() > 0 and batches.samples, 20.0):
        print("error: no blade_node subscribed to disc_speed_command (or no state_batch) within 20 s",
              file=sys.stderr)
        return 1

    steps = []
    for i, target in enumerate(targets, 1):
        batches.take()
        pub.publish(DiscSpeedCommand(target_speed=target, ramp_time=args.ramp))
        # Wall time is simulated time at real_time_factor 1; allow a slower node twice over.
        s = run_step(node, batches, target, args.dwell, 2 * (args.ramp + args.dwell) + 10)
        steps.append(s)
        if "error" in s:
            print(f"step {i:2d}/{len(targets)}: target {target:7.2f} rad/s  {s['error']}", flush=True)
            break
        print(f"step {i:2d}/{len(targets)}: target {target:7.2f} rad/s  reached {s['reached']:7.2f} rad/s  "
              f"peak |y1| = {s['peak_y1'] * 1e3:7.3f} mm, second half {s['peak_y1_second_half'] * 1e3:7.3f} mm  "
              f"(t = {s['dwell_start']:.2f} .. {s['dwell_end']:.2f} s)",
              flush=True)
    ok = len(steps) == len(targets) and all("error" not in s for s in steps)
    # The resonance: the largest vibration once the previous step's has died down.
    best = max((s for s in steps if s.get("peak_y1_second_half") is not None),
               key=lambda s: s["peak_y1_second_half"], default=None)
    if best:
        print(f"largest peak |y1| in a second half: {best['peak_y1_second_half'] * 1e3:.3f} mm "
              f"at {best['reached']:.2f} rad/s", flush=True)
    if args.json:
        print(json.dumps({"ok": ok, "resonance_speed": resonance, "omega_n": omega_n,
                          "engine_order": p["excitation.engine_order"], "dwell": args.dwell,
                          "ramp": args.ramp, "steps": steps,
                          "peak_at": best["reached"] if best else None}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (KeyboardInterrupt, ExternalShutdownException):
        sys.exit(130)
