#!/usr/bin/env python3
"""Sweep throughput: an 8-case sweep with `--jobs 2` against `--jobs 1`, and the Python
package's overhead per case against the CLI's, all measured in the same run.

    cargo build --release && pip install ./crates/hdvib-py   # the second for part 2 only
    python3 bench/sweep.py [--repeat 5] [--json] [--bin target/release/hdvib]

1. `hdvib sweep SPEC --out DIR --jobs N` for N = 1 and 2 on the same 8 cases (exp1, one
   response period each, all 27 channels written, speeds 1500..3250 rpm), wall time of the whole
   command (median of --repeat, the two interleaved); the speed-up is jobs-1 time / jobs-2 time
   (also given for the fastest run of each).
2. Per case, one period of exp1 with all channels written: `hdvib simulate --out DIR` (process
   start, config, integration, files) against `hdvib.simulate(cfg)` + `run.save(dir)` in this
   process, and `hdvib.sweep(spec, out)` per case against `hdvib sweep` per case. The
   differences are the overheads.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SPEC = """preset = "exp1"
[set]
"simulation.periods" = 1
[grid]
"operation.input_speed_rpm" = [1500.0, 1750.0, 2000.0, 2250.0, 2500.0, 2750.0, 3000.0, 3250.0]
"""


def timed(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "hdvib"))
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="hdvib-sweep-bench-")
    spec = os.path.join(work, "spec.toml")
    with open(spec, "w") as f:
        f.write(SPEC)
    result = {"cases": 8, "cores": os.cpu_count()}

    def cli_sweep(jobs):
        out = os.path.join(work, f"jobs{jobs}")
        shutil.rmtree(out, ignore_errors=True)
        subprocess.run([args.bin, "sweep", spec, "--out", out, "-q", "--jobs", str(jobs)], check=True)

    # Interleaved, so that a slow spell of the machine weighs on both alike.
    times = {1: [], 2: []}
    for _ in range(args.repeat):
        for jobs in (1, 2):
            t = time.perf_counter()
            cli_sweep(jobs)
            times[jobs].append(time.perf_counter() - t)
    for jobs in (1, 2):
        result[f"jobs{jobs}_s"] = statistics.median(times[jobs])
        result[f"jobs{jobs}_min_s"] = min(times[jobs])
    result["speedup_jobs2"] = result["jobs1_s"] / result["jobs2_s"]
    result["speedup_jobs2_of_minima"] = result["jobs1_min_s"] / result["jobs2_min_s"]

    def cli_simulate():
        out = os.path.join(work, "sim")
        shutil.rmtree(out, ignore_errors=True)
        subprocess.run(
            [args.bin, "simulate", "-q", "--set", "simulation.periods=1", "--out", out], check=True
        )

    result["cli_simulate_s"] = timed(cli_simulate, args.repeat)
    try:
        import hdvib
    except ImportError:
        hdvib = None
    if hdvib is not None:
        cfg = hdvib.Config.preset("exp1").set("simulation.periods", 1)

        def py_simulate():
            out = os.path.join(work, "pysim")
            shutil.rmtree(out, ignore_errors=True)
            hdvib.simulate(cfg).save(out)

        def py_sweep():
            out = os.path.join(work, "pysweep")
            shutil.rmtree(out, ignore_errors=True)
            hdvib.sweep(spec, out, jobs=1)

        result["python_simulate_save_s"] = timed(py_simulate, args.repeat)
        result["python_overhead_per_case_s"] = result["python_simulate_save_s"] - result["cli_simulate_s"]
        result["python_sweep_jobs1_s"] = timed(py_sweep, args.repeat)
        result["python_sweep_overhead_per_case_s"] = (result["python_sweep_jobs1_s"] - result["jobs1_s"]) / 8
    shutil.rmtree(work, ignore_errors=True)
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"8-case sweep (exp1, 1 period, 27 channels) on {result['cores']} cores, median of {args.repeat}:")
    print(f"  --jobs 1: {result['jobs1_s']:.2f} s   --jobs 2: {result['jobs2_s']:.2f} s   speed-up {result['speedup_jobs2']:.2f}x"
          f"  (of the fastest runs: {result['jobs1_min_s']:.2f} s / {result['jobs2_min_s']:.2f} s = {result['speedup_jobs2_of_minima']:.2f}x)")
    print(f"one case: hdvib simulate --out (CLI) {result['cli_simulate_s']:.3f} s")
    if hdvib is not None:
        print(f"          hdvib.simulate + save (Python) {result['python_simulate_save_s']:.3f} s"
              f"  (overhead {result['python_overhead_per_case_s']*1e3:+.1f} ms)")
        print(f"8-case hdvib.sweep(jobs=1) {result['python_sweep_jobs1_s']:.2f} s"
              f"  (overhead per case against the CLI {result['python_sweep_overhead_per_case_s']*1e3:+.1f} ms)")
    else:
        print("          (the Python package is not installed: pip install ./crates/hdvib-py)")


if __name__ == "__main__":
    sys.exit(main())
