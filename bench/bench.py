#!/usr/bin/env python3
"""hdvib's benchmark: speed and accuracy of the default exp1 run, and the SciPy peer at equal
accuracy, all measured in the same run on the same machine.

    pip install -r bench/requirements.txt
    python3 bench/bench.py [--repeat 3] [--json]

1. Full default run: `hdvib simulate --out DIR` (exp1: 20.2 s record + 0.5 s settle at 51.2 kHz,
   all 27 channels, written to npy) into a new DIR, wall time of the whole command (median of
   --repeat), and the real-time factor = record length / wall time.
   The same with `--set simulation.threads=1` (one core: the two subsystems in lock-step), and,
   as baselines in the same run, on one thread with the previous default (`method = "abm6"`) and
   the paper's RK4 at 12 substeps.
2. Accuracy on one steady period: every translational channel of the default (EABM6), of ABM6 and
   of RK4 at 12 substeps against RK4 at 48, as max |x - x_ref| / max |x_ref|
   (examples/accuracy.rs).
3. Peer: on a short record (0.5 s settle + 0.1 s, the 18 translational channels), hdvib's default
   run and scipy's solve_ivp(DOP853) (bench/peer_scipy.py, max_step = half a sample so its dense
   output meets the same accuracy) are both compared with an hdvib DOPRI5 run at rtol 1e-12; the
   ratio of their integration wall times is reported. So is a numba RK4 of the same translational
   equations (bench/peer_numba.py, compilation excluded) at the paper's 12 substeps and at 32,
   where its error matches hdvib's default.
   Integration throughput: record + settling over simulate's own wall time (run.json), for one
   channel (yf.acc, the translational subsystem) on one thread and all channels on one and two.
   The steady-state option (simulation.repeat_period = true) for all channels and for one, and
   its deviation from the full run per channel.
4. Analysis: `hdvib analyze` of the full run's yf.acc (whole command: reading the channel from
   the 27-channel npy, Hann spectrum, peaks, matching, the table) and `hdvib spectrum --out`
   against numpy reading the same column (mmap) and taking a Hann-windowed `numpy.fft.rfft`,
   interleaved, median of max(--repeat, 5).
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

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HDVIB = os.path.join(ROOT, "target", "release", "hdvib")
ACCURACY = os.path.join(ROOT, "target", "release", "examples", "accuracy")
TRANSLATIONAL = [f"{d}.{q}" for d in ("xw", "yw", "xf", "yf", "xc", "yc") for q in ("disp", "vel", "acc")]
SHORT = ["--set", "simulation.duration=0.1"]


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def timed(cmd, out_dir):
    """Wall time of an hdvib run into `out_dir`, which is removed first, outside the timing: a
    run into a new directory, as a user's is (replacing a 224 MB output with --force adds its
    deletion, 0.1-0.2 s on this machine). Dirty pages of earlier runs are flushed first
    (`os.sync`), so that a run does not pay for the writeback of the one before."""
    shutil.rmtree(out_dir, ignore_errors=True)
    os.sync()
    start = time.perf_counter()
    run([*cmd, "--out", out_dir])
    return time.perf_counter() - start


def worst_error(a_dir, ref_dir):
    a = np.load(os.path.join(a_dir, "response.npy"))
    r = np.load(os.path.join(ref_dir, "response.npy"))
    peak = np.abs(r).max(axis=0)
    return float((np.abs(a - r).max(axis=0) / peak).max())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    run(["cargo", "build", "--release", "--quiet", "--bins", "--examples"], cwd=ROOT)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        # 1. Full default run.
        times = []
        for _ in range(args.repeat):
            times.append(timed([HDVIB, "simulate", "-q"], os.path.join(tmp, "full")))
        manifest = json.load(open(os.path.join(tmp, "full", "run.json")))
        wall = statistics.median(times)
        out["full"] = {
            "record_s": manifest["duration"],
            "settle_s": manifest["t0"],
            "samples": manifest["samples"],
            "channels": len(manifest["channels"]),
            "method": manifest["config"]["simulation"]["method"],
            "steps_per_sample": {k: (manifest["stats"][k] or {}).get("steps_per_sample")
                                 for k in ("translational", "torsional")},
            "wall_s_median": wall,
            "wall_s_all": times,
            "simulate_only_s": manifest["wall_time_s"],
            "real_time_factor": manifest["duration"] / wall,
        }
        # 1b. The same on one thread (the coupled system): the single-core figure.
        one = []
        for _ in range(args.repeat):
            one.append(timed([HDVIB, "simulate", "-q", "--set", "simulation.threads=1"], os.path.join(tmp, "one")))
        out["full_one_thread"] = {
            "wall_s_median": statistics.median(one),
            "wall_s_all": one,
            "simulate_only_s": json.load(open(os.path.join(tmp, "one", "run.json")))["wall_time_s"],
            "real_time_factor": manifest["duration"] / statistics.median(one),
        }
        # 1b'. Baselines on one thread in the same run: the previous default and the paper's RK4.
        for method in ("abm6", "rk4"):
            base = []
            for _ in range(args.repeat):
                base.append(timed([HDVIB, "simulate", "-q", "--set", "simulation.threads=1", "--set",
                                   f"simulation.method={method}"], os.path.join(tmp, method)))
            out[f"full_one_thread_{method}"] = {
                "wall_s_median": statistics.median(base),
                "real_time_factor": manifest["duration"] / statistics.median(base),
                "default_speedup": statistics.median(base) / out["full_one_thread"]["wall_s_median"],
            }
        # 1c. Integration throughput: one channel (yf.acc: the translational subsystem) on one
        #     thread, from run.json's simulate-only wall time.
        one_ch = []
        for _ in range(args.repeat):
            run([HDVIB, "simulate", "-q", "--force", "--channels", "yf.acc", "--set", "simulation.threads=1",
                 "--out", os.path.join(tmp, "one_channel")])
            one_ch.append(json.load(open(os.path.join(tmp, "one_channel", "run.json")))["wall_time_s"])
        integrated = manifest["duration"] + manifest["t0"]
        out["integration"] = {
            "integrated_s": integrated,
            "one_channel_one_thread_s": statistics.median(one_ch),
            "one_channel_one_thread_rtf": integrated / statistics.median(one_ch),
            "all_channels_one_thread_rtf": integrated / out["full_one_thread"]["simulate_only_s"],
            "all_channels_two_threads_rtf": integrated / out["full"]["simulate_only_s"],
        }
        # 1d. The steady-state option: integrate the settling and one period, repeat it.
        rep, rep1 = [], []
        for _ in range(args.repeat):
            rep.append(timed([HDVIB, "simulate", "-q", "--set", "simulation.repeat_period=true"],
                             os.path.join(tmp, "repeat")))
            rep1.append(timed([HDVIB, "simulate", "-q", "--channels", "yf.acc", "--set", "simulation.threads=1",
                               "--set", "simulation.repeat_period=true"], os.path.join(tmp, "repeat1")))
        rmanifest = json.load(open(os.path.join(tmp, "repeat", "run.json")))
        a = np.load(os.path.join(tmp, "repeat", "response.npy"), mmap_mode="r")
        r = np.load(os.path.join(tmp, "full", "response.npy"), mmap_mode="r")
        names = [c["name"] for c in manifest["channels"]]
        dev = {}
        for j, name in enumerate(names):
            peak = float(np.abs(r[:, j]).max())
            dev[name] = float(np.abs(a[:, j] - r[:, j]).max()) / peak if peak > 0 else 0.0
        state = [n for n in names if n.split(".")[0][0] != "t" and not n.endswith(".acc")]
        out["repeat_period"] = {
            "wall_s_median": statistics.median(rep),
            "real_time_factor": manifest["duration"] / statistics.median(rep),
            "simulate_only_s": rmanifest["wall_time_s"],
            "one_channel_one_thread_wall_s": statistics.median(rep1),
            "one_channel_one_thread_rtf": manifest["duration"] / statistics.median(rep1),
            "periodicity_defect": rmanifest["stats"]["repeated"]["periodicity_defect"],
            "vs_full_translational_state": max(dev[n] for n in state),
            "vs_full_worst": max(dev.values()),
            "vs_full_worst_channel": max(dev, key=dev.get),
        }
        # 2. Accuracy of the default (EABM6), of ABM6 and of RK4 at 12 substeps, all against RK4 at
        #    48, on one steady period.
        def worst_of(*argv, **env):
            text = run([ACCURACY, *argv], env=dict(os.environ, PERIODS="1", **env)).stdout
            return float([l for l in text.splitlines() if l.startswith("worst")][0].split()[1])

        out["accuracy"] = {
            "eabm6_worst_relative_error": worst_of("exp1", "0", "48", METHOD="eabm6"),
            "abm6_worst_relative_error": worst_of("exp1", "0", "48", METHOD="abm6"),
            "rk4_12_worst_relative_error": worst_of("exp1", "12", "48"),
            "against": "RK4 48 substeps, one period",
        }
        # 3. Peer at equal accuracy on a short record.
        chans = ",".join(TRANSLATIONAL)
        ref, fast = os.path.join(tmp, "ref"), os.path.join(tmp, "fast")
        run([HDVIB, "simulate", "-q", "--channels", chans, *SHORT, "--set", "simulation.method=dopri5",
             "--set", "simulation.rtol=1e-12", "--set", "simulation.atol=1e-18", "--out", ref])
        hd_times = []
        for _ in range(args.repeat):
            run([HDVIB, "simulate", "-q", "--force", "--channels", chans, *SHORT, "--out", fast])
            hd_times.append(json.load(open(os.path.join(fast, "run.json")))["wall_time_s"])
        peer = json.loads(run([sys.executable, os.path.join(ROOT, "bench", "peer_scipy.py"), "--run", ref,
                               "--max-step", str(0.5 / 51200), "--json"]).stdout)
        hd = statistics.median(hd_times)
        numba = {}
        for substeps in (12, 32):
            r = json.loads(run([sys.executable, os.path.join(ROOT, "bench", "peer_numba.py"), "--run", ref,
                                "--substeps", str(substeps), "--json"]).stdout)
            numba[str(substeps)] = {
                "wall_s": r["wall_s"],
                "worst_error_vs_ref": r["worst_rel_err_translational"],
                "over_hdvib": r["wall_s"] / hd,
            }
        out["peer"] = {
            "record": "0.5 s settle + 0.1 s, 18 translational channels",
            "hdvib_wall_s": hd,
            "hdvib_worst_error_vs_ref": worst_error(fast, ref),
            "scipy_wall_s": peer["wall_s"],
            "scipy_nfev": peer["nfev"],
            "scipy_worst_error_vs_ref": peer["worst_rel_err_translational"],
            "scipy_over_hdvib": peer["wall_s"] / hd,
            "numba_rk4": numba,
        }
        # 4. Analysis of the full run's yf.acc (1M samples) against numpy reading the column and
        #    taking a Hann-windowed rfft, interleaved so that both see the same machine.
        full = os.path.join(tmp, "full")
        col = [c["name"] for c in manifest["channels"]].index("yf.acc")

        def numpy_rfft():
            a = np.load(os.path.join(full, "response.npy"), mmap_mode="r")
            x = np.ascontiguousarray(a[:, col])
            return np.fft.rfft(x * np.hanning(len(x) + 1)[:-1])

        t_np, t_an, t_sp = [], [], []
        for _ in range(max(args.repeat, 5)):
            start = time.perf_counter()
            numpy_rfft()
            t_np.append(time.perf_counter() - start)
            start = time.perf_counter()
            run([HDVIB, "analyze", full, "--teeth", "200,202", "--rpm", "3000"])
            t_an.append(time.perf_counter() - start)
            start = time.perf_counter()
            run([HDVIB, "spectrum", full, "--force", "--out", os.path.join(tmp, "spectrum")])
            t_sp.append(time.perf_counter() - start)
        out["analysis"] = {
            "samples": manifest["samples"],
            "numpy_read_hann_rfft_s": statistics.median(t_np),
            "analyze_s": statistics.median(t_an),
            "spectrum_s": statistics.median(t_sp),
            "analyze_over_numpy": statistics.median(t_an) / statistics.median(t_np),
            "spectrum_over_numpy": statistics.median(t_sp) / statistics.median(t_np),
        }
    if args.json:
        print(json.dumps(out, indent=2))
        return
    f, o, a, q = out["full"], out["full_one_thread"], out["accuracy"], out["peer"]
    print(f"full exp1 run: {f['samples']} samples x {f['channels']} channels, {f['method']} "
          f"(steps per sample {f['steps_per_sample']}): "
          f"{f['wall_s_median']:.2f} s wall (median of {len(f['wall_s_all'])}; simulate alone {f['simulate_only_s']:.2f} s), "
          f"{f['real_time_factor']:.1f}x real time")
    print(f"  on one thread (simulation.threads = 1): {o['wall_s_median']:.2f} s wall (simulate alone "
          f"{o['simulate_only_s']:.2f} s), {o['real_time_factor']:.1f}x real time")
    for method in ("abm6", "rk4"):
        b = out[f"full_one_thread_{method}"]
        print(f"    baseline, same run, one thread, method = {method}: {b['wall_s_median']:.2f} s wall, "
              f"{b['real_time_factor']:.1f}x real time (the default is {b['default_speedup']:.2f}x faster)")
    i = out["integration"]
    print(f"integration throughput ({i['integrated_s']:.1f} s integrated, simulate alone): one channel "
          f"(yf.acc), one thread {i['one_channel_one_thread_rtf']:.1f}x real time; all channels, one thread "
          f"{i['all_channels_one_thread_rtf']:.1f}x, two threads {i['all_channels_two_threads_rtf']:.1f}x")
    r = out["repeat_period"]
    print(f"steady-state option (simulation.repeat_period = true): {r['wall_s_median']:.2f} s wall, "
          f"{r['real_time_factor']:.1f}x real time (simulate alone {r['simulate_only_s']:.2f} s); one channel, "
          f"one thread {r['one_channel_one_thread_wall_s']:.2f} s, {r['one_channel_one_thread_rtf']:.1f}x; "
          f"periodicity defect {r['periodicity_defect']:.1e}; against the full run: translational "
          f"displacements and velocities {r['vs_full_translational_state']:.1e} of their peaks, worst channel "
          f"{r['vs_full_worst_channel']} {r['vs_full_worst']:.1e} (the full run's own drift, docs/model.md 9.10)")
    print(f"accuracy (worst translational channel, of its peak, vs {a['against']}): default eabm6 "
          f"{a['eabm6_worst_relative_error']:.2e}, abm6 {a['abm6_worst_relative_error']:.2e}, "
          f"rk4 at 12 substeps {a['rk4_12_worst_relative_error']:.2e}")
    print(f"peer ({q['record']}): hdvib {q['hdvib_wall_s']:.3f} s (error {q['hdvib_worst_error_vs_ref']:.1e}), "
          f"scipy DOP853 {q['scipy_wall_s']:.2f} s (error {q['scipy_worst_error_vs_ref']:.1e}, nfev {q['scipy_nfev']}): "
          f"scipy/hdvib = {q['scipy_over_hdvib']:.0f}")
    for substeps, nb in q["numba_rk4"].items():
        print(f"  numba RK4 at {substeps} substeps: {nb['wall_s']:.3f} s (error {nb['worst_error_vs_ref']:.1e}): "
              f"numba/hdvib = {nb['over_hdvib']:.0f}")
    n = out["analysis"]
    print(f"analysis of yf.acc ({n['samples']} samples): numpy read + Hann rfft {n['numpy_read_hann_rfft_s']:.3f} s; "
          f"hdvib analyze {n['analyze_s']:.3f} s ({n['analyze_over_numpy']:.1f}x numpy); "
          f"hdvib spectrum --out {n['spectrum_s']:.3f} s ({n['spectrum_over_numpy']:.1f}x; it also writes "
          f"spectrum.csv/.npy, peaks.csv and four plots)")


if __name__ == "__main__":
    main()
