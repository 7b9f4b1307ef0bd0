#!/usr/bin/env python3
"""Numba peer of the hdvib simulator: the translational equations of motion of
bench/peer_scipy.py (the same `Model`, the same numbers), compiled with numba and integrated by
classical RK4 with a fixed number of substeps per sample, as a careful Python user would write it.

Usage::

    python3 bench/peer_numba.py --run DIR [--substeps S] [--json]

``--run DIR`` reads ``DIR/run.json`` and its npy data (written by hdvib, the translational
channels among them), integrates the same config over the same instants, and reports per
translational channel ``max|peer - hdvib| / max|hdvib|``. The wall time excludes numba's
compilation (the kernel is compiled and run once on a short record first). Requirements:
bench/requirements.txt plus numba.
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peer_scipy  # noqa: E402  (the same Model)

TRANSLATIONAL = peer_scipy.TRANSLATIONAL


def _arrays(terms):
    """A term tuple of peer_scipy (w, a, b, wa, wb) as a (k, 3) array of (w, a, b)."""
    return np.array([(w, a, b) for (w, a, b, _, _) in terms], dtype=np.float64).reshape(-1, 3)


@njit(cache=False, fastmath=False)
def _series(terms, t):
    v = 0.0
    for i in range(terms.shape[0]):
        x = terms[i, 0] * t
        v += terms[i, 1] * math.cos(x) + terms[i, 2] * math.sin(x)
    return v


@njit(cache=False, fastmath=False)
def _series_rate(terms, t):
    v = 0.0
    r = 0.0
    for i in range(terms.shape[0]):
        w = terms[i, 0]
        x = w * t
        c = math.cos(x)
        s = math.sin(x)
        v += terms[i, 1] * c + terms[i, 2] * s
        r += w * (terms[i, 2] * c - terms[i, 1] * s)
    return v, r


@njit(cache=False, fastmath=False)
def _rhs(t, y, p, kfc_t, ed_t, kx_t, ky_t, out):
    # p: wn, alpha, cfc, k0, kx0, ky0, cwx, cwy, then (inverse mass, k, c) for cam x, cam y,
    # flexspline x, flexspline y, circular spline x, circular spline y.
    wn, alpha, cfc, k0, kx0, ky0, cwx, cwy = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    psi = wn * t - alpha
    c = math.cos(psi)
    s = math.sin(psi)
    kfc = k0 + _series(kfc_t, t)
    ed, ed_rate = _series_rate(ed_t, t)
    kx = kx0 + _series(kx_t, t)
    ky = ky0 + _series(ky_t, t)
    xw, yw, xf, yf, xc, yc = y[0], y[1], y[2], y[3], y[4], y[5]
    vxw, vyw, vxf, vyf, vxc, vyc = y[6], y[7], y[8], y[9], y[10], y[11]
    dx = xf - xc
    dy = yf - yc
    dm = -2.0 * (dx * c + dy * s) + ed
    dm_rate = -2.0 * ((vxf - vxc) * c + (vyf - vyc) * s + wn * (-dx * s + dy * c)) + ed_rate
    fm = kfc * dm + cfc * dm_rate
    fmx = fm * c
    fmy = fm * s
    fwx = kx * (xw - xf) + cwx * (vxw - vxf)
    fwy = ky * (yw - yf) + cwy * (vyw - vyf)
    for i in range(6):
        out[i] = y[6 + i]
    out[6] = (-fwx - p[10] * vxw - p[9] * xw) * p[8]
    out[7] = (-fwy - p[13] * vyw - p[12] * yw) * p[11]
    out[8] = (fwx + fmx - p[16] * vxf - p[15] * xf) * p[14]
    out[9] = (fwy + fmy - p[19] * vyf - p[18] * yf) * p[17]
    out[10] = (-fmx - p[22] * vxc - p[21] * xc) * p[20]
    out[11] = (-fmy - p[25] * vyc - p[24] * yc) * p[23]


@njit(cache=False, fastmath=False)
def _integrate(first, samples, fs, substeps, p, kfc_t, ed_t, kx_t, ky_t):
    """RK4 from the zero state at t = 0; returns (samples, 18): displacements, velocities and
    accelerations of the six translational DoFs at samples first .. first + samples - 1."""
    out = np.empty((samples, 18))
    y = np.zeros(12)
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    tmp = np.empty(12)
    h = 1.0 / (fs * substeps)
    last = first + samples - 1
    for j in range(last + 1):
        t = j / fs
        if j >= first:
            _rhs(t, y, p, kfc_t, ed_t, kx_t, ky_t, k1)
            k = j - first
            for i in range(6):
                out[k, 3 * i] = y[i]
                out[k, 3 * i + 1] = y[6 + i]
                out[k, 3 * i + 2] = k1[6 + i]
        if j == last:
            break
        for m in range(substeps):
            ts = t + m * h
            _rhs(ts, y, p, kfc_t, ed_t, kx_t, ky_t, k1)
            for i in range(12):
                tmp[i] = y[i] + 0.5 * h * k1[i]
            _rhs(ts + 0.5 * h, tmp, p, kfc_t, ed_t, kx_t, ky_t, k2)
            for i in range(12):
                tmp[i] = y[i] + 0.5 * h * k2[i]
            _rhs(ts + 0.5 * h, tmp, p, kfc_t, ed_t, kx_t, ky_t, k3)
            for i in range(12):
                tmp[i] = y[i] + h * k3[i]
            _rhs(ts + h, tmp, p, kfc_t, ed_t, kx_t, ky_t, k4)
            for i in range(12):
                y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return out


def _parameters(model):
    body = model.body
    p = [model.wn, model.alpha, model.cfc, model.k0, model.kw0[0], model.kw0[1], model.cw[0], model.cw[1]]
    for name in ("cam", "flexspline", "circular_spline"):
        for axis in (0, 1):
            p.extend(body[name][axis])
    return (np.array(p, dtype=np.float64), _arrays(model.kfc_terms), _arrays(model.e_diff_terms),
            _arrays(model.kw_terms[0]), _arrays(model.kw_terms[1]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True)
    ap.add_argument("--substeps", type=int, default=12)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.substeps < 1:
        sys.exit("error: --substeps must be at least 1")
    meta = json.load(open(os.path.join(args.run, "run.json")))
    cfg = peer_scipy.with_resolved(meta)
    fs, t0, samples = float(meta["sample_rate"]), float(meta["t0"]), int(meta["samples"])
    channels = [c["name"] for c in meta["channels"]]
    ref = np.load(os.path.join(args.run, meta["data"]))
    model = peer_scipy.Model(cfg)
    params = _parameters(model)
    first = int(round(t0 * fs))
    _integrate(1, 2, fs, args.substeps, *params)  # compile
    start = time.perf_counter()
    data = _integrate(first, samples, fs, args.substeps, *params)
    wall = time.perf_counter() - start
    names = [f"{d}.{q}" for d in TRANSLATIONAL for q in ("disp", "vel", "acc")]
    errs = {}
    for j, ch in enumerate(channels):
        if ch in names:
            r = ref[:, j]
            errs[ch] = float(np.max(np.abs(data[:, names.index(ch)] - r)) / np.max(np.abs(r)))
    out = {
        "peer": f"numba RK4, {args.substeps} substeps",
        "substeps": args.substeps,
        "wall_s": wall,
        "integrated_s": (first + samples - 1) / fs,
        "worst_rel_err_translational": max(errs.values()) if errs else None,
        "rel_err": errs,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{out['peer']}: {wall:.3f} s for {out['integrated_s']:.2f} s integrated; worst translational "
              f"error {out['worst_rel_err_translational']:.2e}")


if __name__ == "__main__":
    main()
