#!/usr/bin/env python3
"""Time to the same answer: `blade_sim run` against the plain C RK4 of benches/c/blade_rk4.c.

    python3 benches/vs_c.py                 # 12 s, tolerance 1e-6, 5 alternating runs each
    python3 benches/vs_c.py --runs 9 --duration 12 --tolerance 1e-6

What it does (docs/performance.md, "Time to the same answer"):
1. builds the C kernel with `gcc -O3 -march=native` into target/vs_c/ and `blade_sim` in
   release;
2. takes the converged y1(duration) from blade_sim's RK4 with located transitions at a step of
   1.25e-6 s, and checks it against 6.25e-7 s;
3. finds, for the C kernel, the largest step of 2e-5 s / 2^k whose y1(duration) is within
   `tolerance` (relative) of it, and for each blade_sim configuration (`--config`, default:
   the paper's step 2e-5 s, 4e-5 s, 5e-5 s, and 5e-5 s with the transitions located to 1e-9 s
   instead of 1e-12 s) whether it is (`--c-step S` times the C kernel at a step of your choice
   instead);
4. times whole processes, alternating C and each configuration `--runs` times, and prints the
   medians and the ratios blade_sim / C.

Nothing here is asserted: it prints what it measured. Run it on a quiet machine.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=12.0, help="simulated seconds")
    ap.add_argument("--tolerance", type=float, default=1e-6, help="relative error of y1")
    ap.add_argument("--runs", type=int, default=5, help="timed runs of each, alternating")
    ap.add_argument(
        "--c-step",
        type=float,
        help="time the C kernel at this step instead of the largest that meets the tolerance "
        "(its error is printed either way)",
    )
    ap.add_argument(
        "--config",
        action="append",
        help="blade_sim overrides of one configuration, e.g. 'integration.step:=4e-5' "
        "(repeatable; default: the paper's step, 4e-5 s, 5e-5 s, and 5e-5 s with transitions "
        "located to 1e-9 s)",
    )
    args = ap.parse_args()
    configs = args.config or [
        "",
        "integration.step:=4e-5",
        "integration.step:=5e-5",
        "integration.step:=5e-5 integration.event_tolerance:=1e-9",
    ]

    out = os.path.join(ROOT, "target", "vs_c")
    os.makedirs(out, exist_ok=True)
    kernel = os.path.join(out, "blade_rk4_c")
    source = os.path.join(ROOT, "benches", "c", "blade_rk4.c")
    print(f"building {os.path.relpath(source, ROOT)} with gcc -O3 -march=native", flush=True)
    run(["gcc", "-O3", "-march=native", "-o", kernel, source, "-lm"])
    print("building blade_sim (cargo build --release)", flush=True)
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "blade_dynamics", "--bin", "blade_sim"],
        check=True,
        cwd=ROOT,
    )
    sim = os.path.join(ROOT, "target", "release", "blade_sim")
    duration = f"{args.duration:g}"

    def sim_cmd(config):
        cmd = [sim, "run", "--duration", duration, "-q"]
        for override in config.split():
            cmd += ["-p", override]
        return cmd

    def sim_y1(config):
        return json.loads(run(sim_cmd(config)))["final_y1_damped_m"]

    def c_y1(step):
        return float(run([kernel, duration, f"{step:.10g}"]).split()[0])

    reference = sim_y1("integration.step:=1.25e-6")
    finer = sim_y1("integration.step:=6.25e-7")
    print(f"\nconverged y1({duration} s) = {reference:.12e} m (blade_sim, step 1.25e-6 s; "
          f"6.25e-7 s differs by {abs(finer - reference) / abs(reference):.1e} relative)")

    def error(y):
        return abs(y - reference) / abs(reference)

    print("\nC kernel (return mapping, no event location):")
    c_step = None
    step = 2e-5
    while step >= 2e-5 / 2**6:
        e = error(c_y1(step))
        print(f"  step {step:.4g} s: relative error {e:.2e}")
        if e <= args.tolerance:
            c_step = step
            break
        step /= 2
    if args.c_step:
        print(f"  timed at the step asked for, {args.c_step:.4g} s: relative error "
              f"{error(c_y1(args.c_step)):.2e}")
        c_step = args.c_step
    if c_step is None:
        sys.exit(f"the C kernel did not reach {args.tolerance:g} down to a step of {step * 2:.3g} s")

    print("\nblade_sim (RK4 with every transition located):")
    accepted = []
    for config in configs:
        e = error(sim_y1(config))
        ok = e <= args.tolerance
        print(f"  {config or 'paper defaults (step 2e-5 s)'}: relative error {e:.2e}"
              f"{'' if ok else '  (misses the tolerance: not timed)'}")
        if ok:
            accepted.append(config)

    c_cmd = [kernel, duration, f"{c_step:.10g}"]
    times = {"C": []}
    for config in accepted:
        times[config] = []
    for _ in range(args.runs):
        for name, cmd in [("C", c_cmd)] + [(c, sim_cmd(c)) for c in accepted]:
            t = time.perf_counter()
            run(cmd)
            times[name].append(time.perf_counter() - t)
    c_median = statistics.median(times["C"])
    print(f"\nwhole processes, median of {args.runs} alternating runs:")
    print(f"  C kernel, step {c_step:.4g} s: {c_median * 1e3:.1f} ms")
    for config in accepted:
        m = statistics.median(times[config])
        print(f"  blade_sim {config or '(paper defaults)'}: {m * 1e3:.1f} ms, "
              f"ratio to C {m / c_median:.3f}")


if __name__ == "__main__":
    main()
