"""A live plot of the blade displacement y1 and the friction force f1 against simulated time.

    launch_scripts/netns.sh bash -c '. launch_scripts/ros_env.sh; target/release/blade_node 2>/dev/null & sleep 2; python3 examples/live_plot.py --seconds 5 --save out/live_plot.png; kill %1'

runs headless (matplotlib's Agg backend) for 5 s of wall time and prints

    saved out/live_plot.png: 50500 samples, t = 2.81 .. 7.86 s

The figure has two panels sharing the time axis: y1 [mm] above, f1 [N] below, every sample of
the last --window seconds of simulated time (default 0.1 s, ten cycles of the vibration at
600 rad/s: f1 follows y1 while the contact sticks, and is +-mu N, with the Coriolis ripple of
the normal load, while it slips). --window 0 shows the whole run, the envelope of the spin-up.
Without --save it opens a window that scrolls until it is closed or Ctrl-C; that needs a display
(run it outside netns.sh, with the node on the same network).

The data come from `state_batch` (every sample at batch.sample_rate, 10 kHz by default), not
`state`: at the default 100 Hz, `state` samples the blade's vibration (95 Hz at 600 rad/s, up to
its natural 142 Hz) below the Nyquist rate and would draw an alias.
"""
import argparse
import bisect
import json
import os
import sys
import time

import matplotlib

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--seconds", type=float, default=0.0,
                help="stop after this many wall seconds (default: until the window is closed)")
ap.add_argument("--save", metavar="FILE.png", default=None,
                help="draw off screen and write the figure here at the end")
ap.add_argument("--window", type=float, default=0.1,
                help="simulated seconds shown, the latest (default 0.1: about ten cycles; 0: all since start)")
ap.add_argument("--topic", default="state_batch", help="BladeStateBatch topic (default state_batch)")
ap.add_argument("--json", action="store_true", help="print a one-line JSON summary at the end")
args = ap.parse_args()
if args.save:
    matplotlib.use("Agg")  # before pyplot is imported: no display needed

import matplotlib.pyplot as plt  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import ExternalShutdownException  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from blade_dynamics.msg import BladeStateBatch  # noqa: E402

t, y1, f1 = [], [], []


def on_batch(m):
    t0 = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    t.extend(t0 + i * m.sample_period for i in range(len(m.blade_displacement)))
    y1.extend(v * 1e3 for v in m.blade_displacement)  # m -> mm
    f1.extend(m.friction_force)


def draw(lines, axes, window, forget):
    # Samples arrive in time order: the window starts at a bisection.
    lo = bisect.bisect_left(t, t[-1] - window) if window is not None and t else 0
    if forget:  # live: what has scrolled out is not needed again
        del t[:lo], y1[:lo], f1[:lo]
        lo = 0
    lines[0].set_data(t[lo:], y1[lo:])
    lines[1].set_data(t[lo:], f1[lo:])
    for ax in axes:
        ax.relim()
        ax.autoscale_view()


def main():
    rclpy.init()
    node = Node("blade_live_plot")
    # Drawing takes tens of ms, during which batches (100 per second by default) queue up:
    # 100 of them is one second of simulated time.
    node.create_subscription(BladeStateBatch, args.topic, on_batch, QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=100,
        durability=DurabilityPolicy.VOLATILE))

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(10, 6))
    lines = [axes[0].plot([], [], lw=0.6, color="tab:blue")[0],
             axes[1].plot([], [], lw=0.6, color="tab:red")[0]]
    axes[0].set_ylabel("blade displacement y1 [mm]")
    axes[1].set_ylabel("friction force f1 [N]")
    axes[1].set_xlabel("simulated time t [s]")
    axes[0].set_title(f"blade_node {node.resolve_topic_name(args.topic)}")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()

    window = args.window if args.window > 0 else None
    end = time.monotonic() + args.seconds if args.seconds > 0 else None
    if not args.save:
        plt.show(block=False)
    try:
        while end is None or time.monotonic() < end:
            # Spin for a frame (~20 frames per second), then redraw.
            frame_end = time.monotonic() + 0.05
            while time.monotonic() < frame_end:
                rclpy.spin_once(node, timeout_sec=0.01)
            if not args.save:
                if not plt.fignum_exists(fig.number):
                    break
                draw(lines, axes, window, forget=True)
                plt.pause(0.001)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass

    summary = {"samples": len(t), "first_stamp": t[0] if t else None, "last_stamp": t[-1] if t else None}
    if args.save:
        draw(lines, axes, window, forget=False)
        os.makedirs(os.path.dirname(os.path.abspath(args.save)), exist_ok=True)
        fig.savefig(args.save, dpi=100)
        summary["saved"] = args.save
        span = f"t = {t[0]:.2f} .. {t[-1]:.2f} s" if t else "no data received"
        print(f"saved {args.save}: {len(t)} samples, {span}", flush=True)
    if args.json:
        print(json.dumps(summary))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if t else 1


if __name__ == "__main__":
    sys.exit(main())
