#!/usr/bin/env python3
"""SciPy peer of the hdvib simulator: the same 9-DoF harmonic drive equations of motion,
integrated with ``scipy.integrate.solve_ivp(method="DOP853")`` and sampled at the same instants.

Usage::

    python3 bench/peer_scipy.py --run DIR [--rtol R] [--atol A] [--max-step S] [--json]
    python3 bench/peer_scipy.py --config-json FILE --t0 T0 --samples N [--sample-rate FS]
                                [--rtol R] [--atol A] [--max-step S] [--channels LIST]
                                [--out FILE.npy] [--json]

Defaults: rtol 1e-10, atol 1e-16, max_step inf (solve_ivp's default). Requirements:
bench/requirements.txt.

``--run DIR`` reads ``DIR/run.json`` and its data file (written by hdvib), re-simulates the same
config and channels, and reports per channel ``max|peer - hdvib| / max|hdvib|``.
``--config-json FILE`` simulates a config object (or a run.json holding one under ``config``) and
optionally saves the channels (default: all 27, for each DoF in ``xw yw tw xf yf tf xc yc tc``:
disp, vel, acc) as a float64 npy of shape (samples, channels).

The translational (12 states) and torsional (6 states) subsystems are exactly decoupled and are
integrated as two separate solve_ivp calls, each only if one of its channels is requested.
Accelerations are evaluated from the equations of motion at the sampled states. The reported wall
time covers solve_ivp plus channel evaluation only.
"""

import argparse
import json
import math
import os
import sys
import time

DOFS = ("xw", "yw", "tw", "xf", "yf", "tf", "xc", "yc", "tc")
QUANTITIES = ("disp", "vel", "acc")
TRANSLATIONAL = ("xw", "yw", "xf", "yf", "xc", "yc")  # state order of the translational system
TORSIONAL = ("tw", "tf", "tc")  # state order of the torsional system
ALL_CHANNELS = tuple(f"{d}.{q}" for d in DOFS for q in QUANTITIES)


class InputError(Exception):
    """A bad input: reported as one line, exit status 1."""


# ---------------------------------------------------------------------------------------------
# Model
# ---------------------------------------------------------------------------------------------


def _get(obj, *path):
    for key in path:
        if not isinstance(obj, dict) or key not in obj:
            raise InputError(f"config: missing key {'.'.join(path)!r}")
        obj = obj[key]
    return obj


def _num(obj, *path):
    v = _get(obj, *path)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"config: {'.'.join(path)} must be a number, got {v!r}")
    return float(v)


def _nums(obj, *path, length=None):
    v = _get(obj, *path)
    if not isinstance(v, list) or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v):
        raise InputError(f"config: {'.'.join(path)} must be a list of numbers, got {v!r}")
    if length is not None and len(v) != length:
        raise InputError(f"config: {'.'.join(path)} must have {length} entries, got {len(v)}")
    return [float(x) for x in v]


def _harmonics(amplitudes, phases, omega, sign=lambda n: 1.0, extra_phase=0.0):
    """Coefficients of sum_{n>=1} sign(n) A_n cos(n omega t + phi_n + n extra_phase) written as
    sum_n a_n cos(n omega t) + b_n sin(n omega t): a list of (n omega, a_n, b_n) for n = 1, 2, ...
    Missing phases are 0, extra phases are ignored (as in hdvib)."""
    out = []
    for i, amp in enumerate(amplitudes):
        n = i + 1
        ph = (phases[i] if i < len(phases) else 0.0) + n * extra_phase
        out.append((n * omega, sign(n) * amp * math.cos(ph), -sign(n) * amp * math.sin(ph)))
    return out


def _combine(h1, h2, scale2):
    """h1 + scale2 * h2 for two harmonic lists of the same fundamental."""
    out = []
    for i in range(max(len(h1), len(h2))):
        w = (h1[i] if i < len(h1) else h2[i])[0]
        a1, b1 = h1[i][1:] if i < len(h1) else (0.0, 0.0)
        a2, b2 = h2[i][1:] if i < len(h2) else (0.0, 0.0)
        out.append((w, a1 + scale2 * a2, b1 + scale2 * b2))
    return out


def _terms(*harmonic_lists):
    """The nonzero harmonics of one or more lists as (w, a, b, w a, w b): each term is
    a cos(w t) + b sin(w t), with derivative (w b) cos(w t) - (w a) sin(w t). Harmonics that
    cancel exactly (e.g. the even orders of efc1 - efc2 for a centrosymmetric drive) are dropped."""
    return tuple((w, a, b, w * a, w * b) for h in harmonic_lists for (w, a, b) in h if a != 0.0 or b != 0.0)


def _series_fns(cos, sin):
    """Evaluators of a term tuple from _terms at time t, for math.cos/sin (floats) or np.cos/sin
    (arrays of times)."""

    def value(terms, t):
        val = 0.0
        for w, a, b, _, _ in terms:
            x = w * t
            val += a * cos(x) + b * sin(x)
        return val

    def value_rate(terms, t):
        val = 0.0
        rate = 0.0
        for w, a, b, wa, wb in terms:
            x = w * t
            c = cos(x)
            s = sin(x)
            val += a * c + b * s
            rate += wb * c - wa * s
        return val, rate

    return value, value_rate


class Model:
    """Constants of the equations of motion, precomputed from a config object."""

    def __init__(self, cfg):
        if not isinstance(cfg, dict):
            raise InputError("config: expected a JSON object")
        fixed = cfg.get("drive", {}).get("fixed", "flexspline")
        if fixed != "flexspline":
            raise InputError(f"config: drive.fixed = {fixed!r} is not supported (only 'flexspline')")
        initial = cfg.get("simulation", {}).get("initial", "zero")
        if initial != "zero":
            raise InputError(f"config: simulation.initial = {initial!r} is not supported (only 'zero')")
        for key, allowed in (("mesh", "given"), ("rollers", "series")):
            src = cfg.get(key, {}).get("source", allowed)
            if src != allowed:
                raise InputError(f"config: {key}.source = {src!r} is not supported (only {allowed!r})")

        nf = _num(cfg, "drive", "flexspline_teeth")
        nc = _num(cfg, "drive", "circular_spline_teeth")
        if not nc > nf > 0:
            raise InputError("config: need circular_spline_teeth > flexspline_teeth > 0")
        fn = _num(cfg, "operation", "input_speed_rpm") / 60.0
        fc = fn / (nc / (nc - nf))  # = fn (nc - nf)/nc, written as hdvib computes it
        fd = fn - fc
        self.wn = 2.0 * math.pi * fn
        self.wc = 2.0 * math.pi * fc
        self.wd = 2.0 * math.pi * fd

        op = cfg["operation"]
        load = _get(cfg, "operation", "load")
        torque = _num(cfg, "operation", "load_torque")
        if load == "cyclic":
            self.tout_cos, self.tout_const = torque, 0.0
        elif load == "constant":
            self.tout_cos, self.tout_const = 0.0, torque
        elif load == "none":
            self.tout_cos, self.tout_const = 0.0, 0.0
        else:
            raise InputError(f"config: operation.load = {load!r} (expected cyclic, constant or none)")
        self.tin = float(op.get("input_torque", 0.0))

        # body constants: inverse mass/inertia, support stiffness, support damping per direction
        self.body = {}
        for name in ("cam", "flexspline", "circular_spline"):
            m = _num(cfg, name, "mass")
            inertia = _num(cfg, name, "inertia")
            k = _nums(cfg, name, "support_stiffness", length=3)
            c = _nums(cfg, name, "support_damping", length=3)
            if m <= 0 or inertia <= 0:
                raise InputError(f"config: {name}.mass and {name}.inertia must be positive")
            self.body[name] = [(1.0 / (inertia if i == 2 else m), k[i], c[i]) for i in range(3)]

        mesh = cfg["mesh"]
        kfc = _num(cfg, "mesh", "stiffness")
        series = _nums(cfg, "mesh", "series")
        series_phase = _nums(cfg, "mesh", "series_phase")
        self.alpha = _num(cfg, "mesh", "angle")
        self.rfc = _num(cfg, "mesh", "radius")
        self.k0 = kfc * (series[0] if series else 1.0)
        self.kfc_terms = _terms(_harmonics([kfc * s for s in series[1:]], series_phase, self.wc))
        model = _get(cfg, "mesh", "damping_model")
        damping = _num(cfg, "mesh", "damping")
        if model == "coefficient":
            self.cfc = damping
        elif model == "ratio":
            mf, mc = cfg["flexspline"]["mass"], cfg["circular_spline"]["mass"]
            self.cfc = 2.0 * damping * math.sqrt(self.k0 * (mf * mc / (mf + mc)))
        else:
            raise InputError(f"config: mesh.damping_model = {model!r} (expected coefficient or ratio)")

        rol = cfg["rollers"]
        self.rwf = _num(cfg, "rollers", "effective_radius")
        self.cw = _nums(cfg, "rollers", "damping", length=3)
        self.kw0 = []
        self.kw_terms = []
        for axis in ("x", "y", "tau"):
            self.kw0.append(_num(rol, axis, "mean"))
            amps = _nums(rol, axis, "even_orders")
            phases = _nums(rol, axis, "phases")
            # fundamental 2 fn: harmonic j+1 is cos(2 (j+1) th_n + p_j)
            self.kw_terms.append(_terms(_harmonics(amps, phases, 2.0 * self.wn)))

        ie = cfg["installation_error"]
        delta = float(ie.get("asymmetry", 0.0))
        odd = lambda n: -1.0 if n % 2 else 1.0  # (-1)^n
        diff, total = [], []
        self.e_sum0 = 0.0
        for amps_key, ph_key, omega in (
            ("flexspline", "flexspline_phase", self.wn),
            ("circular_spline", "circular_spline_phase", self.wd),
        ):
            amps = _nums(ie, amps_key)
            phases = _nums(ie, ph_key) if ph_key in ie else []
            e0 = amps[0] if amps else 0.0
            zone1 = _harmonics(amps[1:], phases, omega)
            zone2 = _harmonics(amps[1:], phases, omega, sign=odd, extra_phase=delta)
            # e_diff = (E0 + z1) - (E0 + z2): the means cancel; e_sum = 2 E0 + z1 + z2
            diff.append(_combine(zone1, zone2, -1.0))
            total.append(_combine(zone1, zone2, 1.0))
            self.e_sum0 += 2.0 * e0
        # efc = ef + ec: flexspline terms (fundamental fn) and CS terms (fn - fc) in one tuple
        self.e_diff_terms = _terms(*diff)
        self.e_sum_terms = _terms(*total)

    # -- accelerations from time and state: floats with math.cos/sin (RHS), arrays with np ------

    def translational_acc(self, cos, sin):
        alpha = self.alpha
        wn, cfc, k0, kfc_terms, ed_terms = self.wn, self.cfc, self.k0, self.kfc_terms, self.e_diff_terms
        kx0, ky0, _ = self.kw0
        kx_terms, ky_terms, _ = self.kw_terms
        cwx, cwy, _ = self.cw
        (iw_x, kw_x, cw_x), (iw_y, kw_y, cw_y), _ = self.body["cam"]
        (if_x, kf_x, cf_x), (if_y, kf_y, cf_y), _ = self.body["flexspline"]
        (ic_x, kc_x, cc_x), (ic_y, kc_y, cc_y), _ = self.body["circular_spline"]
        v, vr = _series_fns(cos, sin)

        def acc(t, xw, yw, xf, yf, xc, yc, vxw, vyw, vxf, vyf, vxc, vyc):
            psi = wn * t - alpha
            c = cos(psi)
            s = sin(psi)
            kfc = k0 + v(kfc_terms, t)
            ed, ed_rate = vr(ed_terms, t)
            kx = kx0 + v(kx_terms, t)
            ky = ky0 + v(ky_terms, t)
            dx = xf - xc
            dy = yf - yc
            dvx = vxf - vxc
            dvy = vyf - vyc
            dm = -2.0 * (dx * c + dy * s) + ed
            dm_rate = -2.0 * (dvx * c + dvy * s + wn * (-dx * s + dy * c)) + ed_rate
            fm = kfc * dm + cfc * dm_rate
            fmx = fm * c
            fmy = fm * s
            fwx = kx * (xw - xf) + cwx * (vxw - vxf)
            fwy = ky * (yw - yf) + cwy * (vyw - vyf)
            return (
                (-fwx - cw_x * vxw - kw_x * xw) * iw_x,
                (-fwy - cw_y * vyw - kw_y * yw) * iw_y,
                (fwx + fmx - cf_x * vxf - kf_x * xf) * if_x,
                (fwy + fmy - cf_y * vyf - kf_y * yf) * if_y,
                (-fmx - cc_x * vxc - kc_x * xc) * ic_x,
                (-fmy - cc_y * vyc - kc_y * yc) * ic_y,
            )

        return acc

    def torsional_acc(self, cos, sin):
        r = self.rfc
        two_r = 2.0 * r
        cfc, k0, kfc_terms, es_terms, es0 = self.cfc, self.k0, self.kfc_terms, self.e_sum_terms, self.e_sum0
        kt0, kt_terms = self.kw0[2], self.kw_terms[2]
        rw2 = self.rwf * self.rwf
        cwt = self.cw[2]
        wc, tin, tout_cos, tout_const = self.wc, self.tin, self.tout_cos, self.tout_const
        iw, kw, cw = self.body["cam"][2]
        i_f, kf, cf = self.body["flexspline"][2]
        ic, kc, cc = self.body["circular_spline"][2]
        v, vr = _series_fns(cos, sin)

        def acc(t, tw, tf, tc, ww, wf, wc_):
            kfc = k0 + v(kfc_terms, t)
            es, es_rate = vr(es_terms, t)
            kt = kt0 + v(kt_terms, t)
            dp = two_r * (tf - tc) + (es0 + es)
            dp_rate = two_r * (wf - wc_) + es_rate
            tm = r * (kfc * dp + cfc * dp_rate)
            twr = rw2 * (kt * (tw - tf) + cwt * (ww - wf))
            tout = tout_cos * cos(wc * t) + tout_const if tout_cos else tout_const
            return (
                (tin - twr - cw * ww - kw * tw) * iw,
                (twr - tm - cf * wf - kf * tf) * i_f,
                (tout + tm - cc * wc_ - kc * tc) * ic,
            )

        return acc

    # -- right-hand sides for solve_ivp: plain Python floats --------------------------------------

    def translational_rhs(self):
        acc = self.translational_acc(math.cos, math.sin)

        def rhs(t, y):
            y = y.tolist()
            return y[6:] + list(acc(t, *y))

        return rhs

    def torsional_rhs(self):
        acc = self.torsional_acc(math.cos, math.sin)

        def rhs(t, y):
            y = y.tolist()
            return y[3:] + list(acc(t, *y))

        return rhs


# ---------------------------------------------------------------------------------------------
# Simulation
# ---------------------------------------------------------------------------------------------


def simulate(model, channels, t0, samples, sample_rate, rtol, atol, max_step=math.inf):
    """Returns (data (samples, len(channels)), stats dict). stats['wall_s'] times solve_ivp and
    channel evaluation only."""
    import numpy as np
    from scipy.integrate import solve_ivp

    for ch in channels:
        if ch not in ALL_CHANNELS:
            raise InputError(f"unknown channel {ch!r} (expected DOF.QUANTITY, DOF in {' '.join(DOFS)}, "
                             f"QUANTITY in {' '.join(QUANTITIES)})")
    if samples < 1 or sample_rate <= 0 or t0 < 0:
        raise InputError("need samples >= 1, sample_rate > 0, t0 >= 0")
    t_eval = t0 + np.arange(samples, dtype=np.float64) / sample_rate
    t_end = float(t_eval[-1])
    dofs = {ch.split(".")[0] for ch in channels}
    need_tr = any(d in TRANSLATIONAL for d in dofs)
    need_to = any(d in TORSIONAL for d in dofs)
    data = np.empty((samples, len(channels)))
    stats = {"nfev": 0}

    # set up outside the timed region
    systems = []
    if need_tr:
        systems.append(("translational", TRANSLATIONAL, model.translational_rhs(),
                        model.translational_acc(np.cos, np.sin)))
    if need_to:
        systems.append(("torsional", TORSIONAL, model.torsional_rhs(), model.torsional_acc(np.cos, np.sin)))

    wall = 0.0
    for name, names, rhs, core in systems:
        n = len(names)
        start = time.perf_counter()
        if t_end > 0.0:
            sol = solve_ivp(rhs, (0.0, t_end), np.zeros(2 * n), method="DOP853",
                            t_eval=t_eval, rtol=rtol, atol=atol, max_step=max_step)
            if sol.status != 0:
                raise InputError(f"{name}: solve_ivp failed: {sol.message}")
            y = sol.y
            nfev = sol.nfev
        else:  # single sample at t = 0: the zero initial state
            y = np.zeros((2 * n, samples))
            nfev = 0
        wanted = [(j, ch) for j, ch in enumerate(channels) if ch.split(".")[0] in names]
        acc = None
        if any(ch.endswith(".acc") for _, ch in wanted):
            acc = core(t_eval, *y)
        for j, ch in wanted:
            dof, q = ch.split(".")
            i = names.index(dof)
            data[:, j] = y[i] if q == "disp" else (y[n + i] if q == "vel" else acc[i])
        elapsed = time.perf_counter() - start
        wall += elapsed
        stats["nfev"] += nfev
        stats[name] = {"wall_s": elapsed, "nfev": nfev}
    stats["wall_s"] = wall
    return data, stats


# ---------------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one-line usage errors
        sys.stderr.write(f"peer_scipy: error: {message}\n")
        sys.exit(2)


def _load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: invalid JSON: {e}")


def _rel_errors(peer, ref, channels):
    import numpy as np

    errs = {}
    for j, ch in enumerate(channels):
        denom = float(np.max(np.abs(ref[:, j])))
        num = float(np.max(np.abs(peer[:, j] - ref[:, j])))
        errs[ch] = num / denom if denom > 0 else (0.0 if num == 0 else math.inf)
    return errs


def with_resolved(meta):
    """The config of a run.json with hdvib's resolved coefficients in place: the derived mesh
    values and the fitted roller series that the run used (hdvib records them under
    ``resolved``), so the peer integrates the same equations with the same numbers."""
    cfg = json.loads(json.dumps(meta["config"]))
    resolved = meta.get("resolved")
    if resolved:
        mesh, rollers = resolved.get("mesh", {}), resolved.get("rollers", {})
        for key in ("stiffness", "angle", "radius"):
            if key in mesh:
                cfg["mesh"][key] = mesh[key]
        cfg["mesh"]["source"] = "given"
        for key in ("x", "y", "tau"):
            if key in rollers:
                cfg["rollers"][key] = rollers[key]
        cfg["rollers"]["source"] = "series"
    return cfg


def run_mode(args):
    import numpy as np

    meta = _load_json(os.path.join(args.run, "run.json"))
    try:
        cfg = with_resolved(meta)
        fs = float(meta["sample_rate"])
        t0 = float(meta["t0"])
        samples = int(meta["samples"])
        channels = [c["name"] for c in meta["channels"]]
        fmt = meta.get("format", "npy")
        data_name = meta["data"]
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(f"{args.run}/run.json: missing or bad key {e}")
    if fmt != "npy":
        raise InputError(f"{args.run}/run.json: format {fmt!r} is not supported (only npy)")
    data_path = os.path.join(args.run, data_name)
    try:
        ref = np.load(data_path, allow_pickle=False)
    except OSError as e:
        raise InputError(f"cannot read {data_path}: {e}")
    except ValueError as e:
        raise InputError(f"{data_path}: not a valid npy file: {e}")
    if ref.shape != (samples, len(channels)):
        raise InputError(f"{data_path}: shape {ref.shape}, run.json says ({samples}, {len(channels)})")
    model = Model(cfg)
    peer, stats = simulate(model, channels, t0, samples, fs, args.rtol, args.atol, args.max_step)
    errs = _rel_errors(peer, ref.astype(np.float64), channels)
    tr = [e for ch, e in errs.items() if ch.split(".")[0] in TRANSLATIONAL]
    worst = max(tr) if tr else None
    out = {
        "peer": "scipy.solve_ivp DOP853",
        "rtol": args.rtol,
        "atol": args.atol,
        "max_step": args.max_step if math.isfinite(args.max_step) else None,
        "t0": t0,
        "samples": samples,
        "sample_rate": fs,
        "wall_s": stats["wall_s"],
        "nfev": stats["nfev"],
        "subsystems": {k: stats[k] for k in ("translational", "torsional") if k in stats},
        "worst_rel_err_translational": worst,
        "rel_err": errs,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"scipy DOP853 rtol={args.rtol:g} atol={args.atol:g} max_step={args.max_step:g}: {samples} samples from t0={t0:g} s")
        print(f"wall {stats['wall_s']:.3f} s (integration + channels), nfev {stats['nfev']}")
        for k in ("translational", "torsional"):
            if k in stats:
                print(f"  {k}: wall {stats[k]['wall_s']:.3f} s, nfev {stats[k]['nfev']}")
        print("worst rel err (translational): " + ("n/a" if worst is None else f"{worst:.3e}"))
        for ch, e in errs.items():
            print(f"  {ch:8s} {e:.3e}")


def config_mode(args):
    import numpy as np

    cfg = _load_json(args.config_json)
    if isinstance(cfg, dict) and "config" in cfg and "drive" not in cfg:
        cfg = with_resolved(cfg)  # a run.json
    model = Model(cfg)
    if args.t0 is None or args.samples is None:
        raise InputError("--config-json needs --t0 and --samples")
    fs = args.sample_rate
    if fs is None:
        fs = cfg.get("simulation", {}).get("sample_rate")
        if fs is None:
            raise InputError("no --sample-rate and no simulation.sample_rate in the config")
    channels = [c.strip() for c in args.channels.split(",")] if args.channels else list(ALL_CHANNELS)
    data, stats = simulate(model, channels, args.t0, args.samples, float(fs), args.rtol, args.atol, args.max_step)
    if args.out:
        try:
            np.save(args.out, data)
        except OSError as e:
            raise InputError(f"cannot write {args.out}: {e.strerror}")
    out = {
        "peer": "scipy.solve_ivp DOP853",
        "rtol": args.rtol,
        "atol": args.atol,
        "max_step": args.max_step if math.isfinite(args.max_step) else None,
        "t0": args.t0,
        "samples": args.samples,
        "sample_rate": float(fs),
        "wall_s": stats["wall_s"],
        "nfev": stats["nfev"],
        "subsystems": {k: stats[k] for k in ("translational", "torsional") if k in stats},
        "channels": channels,
        "out": args.out,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"scipy DOP853 rtol={args.rtol:g} atol={args.atol:g} max_step={args.max_step:g}: {args.samples} samples from t0={args.t0:g} s"
              f" at {float(fs):g} Hz")
        print(f"wall {stats['wall_s']:.3f} s (integration + channels), nfev {stats['nfev']}")
        for k in ("translational", "torsional"):
            if k in stats:
                print(f"  {k}: wall {stats[k]['wall_s']:.3f} s, nfev {stats[k]['nfev']}")
        if args.out:
            print(f"saved {data.shape} to {args.out}")


def main(argv=None):
    p = _Parser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--run", metavar="DIR", help="hdvib run directory (run.json + data)")
    src.add_argument("--config-json", metavar="FILE", help="config object as JSON")
    p.add_argument("--t0", type=float, help="time of the first sample, s (--config-json)")
    p.add_argument("--samples", type=int, help="number of samples (--config-json)")
    p.add_argument("--sample-rate", type=float, help="Hz (--config-json; default simulation.sample_rate)")
    p.add_argument("--channels", help="comma-separated channels (--config-json; default all 27)")
    p.add_argument("--out", metavar="FILE.npy", help="save the channels (--config-json)")
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--atol", type=float, default=1e-16)
    p.add_argument("--max-step", type=float, default=math.inf, metavar="S",
                   help="solve_ivp max_step, s (default inf). DOP853's dense output is not error "
                        "controlled: with steps near a sample interval it limits the sampled accuracy "
                        "(~5e-6 on translational accelerations for exp1); 1/(2 sample_rate) removes that floor")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)
    if not (args.rtol > 0 and args.atol >= 0 and args.max_step > 0):
        p.error("need --rtol > 0, --atol >= 0 and --max-step > 0")
    try:
        if args.run:
            run_mode(args)
        else:
            config_mode(args)
    except InputError as e:
        sys.stderr.write(f"peer_scipy: error: {e}\n")
        return 1
    except ImportError as e:
        sys.stderr.write(f"peer_scipy: error: {e} (pip install -r bench/requirements.txt)\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
