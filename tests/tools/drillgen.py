#!/usr/bin/python3
"""drillgen - write a time log of a rotary blasthole drill under step
commands, and its truth, from a drill model of its own.

An independent writer for testing drl's explain and compare: nothing of
drl's code, only the thesis' equations (Section 6.4, Tables 6-10), so a
log it writes checks drl against something drl did not make.

The drill, at 400 Hz (2.5 ms steps):
  commands  feed_cmd W_c (psi), rpm_cmd N_c (rpm): steps, held between
            samples (zero-order hold), as a logger records them
  actuators first-order lags with a transport delay, solved exactly
            between samples:  tau y' = K u(t - delay) - y
  rock      R = a1 W^a2 N^a3 (ft/hr), Pdist = a6 W^a7 (psi),
            Prot = Pdist + c0 + c1 N (psi), R/N = R / (5 N) (in/rev);
            depth D' = R / 3600 (ft/s); the layer by the bit's depth
  sensors   reading = g v + b, late by a delay, with white noise

Effects and model errors (--fx KIND:CHANNEL:P=V,...), in drl's vocabulary
so that the truth names what explain should find: gain, offset, delay
(sensors), slew_limit, asymmetric_lag (actuator outputs), deadband and
command_delay (commands), droop (rpm), wear, rock_band (rop); and, out of
it, oscillation (a drive that hunts: a sine on an actuator's output) and
spikes (single-sample outliers on a sensor).  The declared model may be
off (--off feed_tau=0.9: the declared tau is 0.9 of the true one), the
true rocks faster (--rock-factor), c0 other than the declared 325 psi.
Logger artefacts: a slow logger's held samples (--hold 40: 10 Hz at
400 Hz), quantisation, a coarse depth encoder, a log from rest, a log
that starts after a rise, CSV quirks.

Writes LOG.csv, LOG.truth.json and with --drl FILE a script: the declared
drill and model and a data statement `log` that reads the CSV.
Deterministic by --seed.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

DT = 0.0025  # s: the plant's and the log's step (400 Hz)

# Tables 6 and 7 of the thesis (stratdata2.txt): a1 a2 a3 a6 a7
ROCKS = {
    "bankston_fork": (0.001178, 0.9, 1.085, 5.046, 0.791),
    "sandy_shale": (0.49012, 0.4889, 0.6191, 14.525, 0.664),
    "anvil_rock": (0.029, 0.614, 1.028, 11.756, 0.707),
    "lawson_shale": (0.335, 0.5053, 0.6796, 16.418, 0.645),
    "brereton": (0.0004696, 1.08, 0.982, 6.098, 0.779),
}
# Table 10: 1 ft layers from the collar (the last one runs on)
BENCH = [(0.0, "bankston_fork"), (1.0, "sandy_shale"), (2.0, "anvil_rock"),
         (3.0, "lawson_shale"), (4.0, "brereton")]
C0, C1 = 325.0, 1.8443  # prot.m, Appendix B

SENSORS = ("feed", "rpm", "prot", "rop")
NOISE = {"feed": 7.5, "rpm": 0.25, "prot": 8.0, "rop": 1.5}
# the effects drl knows: their channels and parameters, in its units
VOCAB = {
    "gain": (SENSORS, ("g",)),
    "offset": (SENSORS, ("b",)),
    "delay": (SENSORS, ("tau",)),
    "slew_limit": (("feed", "rpm"), ("up", "down")),
    "asymmetric_lag": (("feed", "rpm"), ("tau_up", "tau_down")),
    "deadband": (("feed_cmd", "rpm_cmd"), ("width",)),
    "command_delay": (("feed_cmd", "rpm_cmd"), ("tau",)),
    "droop": (("rpm",), ("k",)),
    "wear": (("rop",), ("rate",)),
    "rock_band": (("rop",), ("top", "bottom", "factor")),
}
# out of drl's vocabulary
OOV = {
    "oscillation": (("feed", "rpm"), ("hz", "amp")),
    "spikes": (SENSORS, ("count", "size")),
}
REFITS = ("feed_gain", "rot_gain", "feed_tau", "rot_tau", "feed_delay", "rot_delay")
MESSY = {"t": "Time (s)", "feed_cmd": "Feed Request (psi)", "rpm_cmd": "RPM Request",
         "depth": "Bit Depth (ft)", "feed": "Pulldown Pressure (psi)", "rpm": "Rotary Speed (rpm)",
         "prot": "Rotary Pressure (psi)", "rop": "ROP (m/h)"}
FT_PER_M = 1 / 0.3048


def kv_list(text, what):
    """'a=1,b=2' -> {'a': 1.0, 'b': 2.0}"""
    out = {}
    for part in filter(None, (p.strip() for p in (text or "").split(","))):
        if "=" not in part:
            raise SystemExit("drillgen: %s: expected NAME=VALUE, got '%s'" % (what, part))
        k, v = part.split("=", 1)
        out[k.strip()] = float(v)
    return out


def parse_fx(text):
    """KIND:CHANNEL:P=V,... -> dict"""
    bits = text.split(":", 2)
    if len(bits) < 2:
        raise SystemExit("drillgen: --fx %s: expected KIND:CHANNEL:P=V,..." % text)
    kind, ch = bits[0], bits[1]
    table = VOCAB if kind in VOCAB else OOV if kind in OOV else None
    if table is None:
        raise SystemExit("drillgen: --fx: unknown effect '%s'" % kind)
    chans, names = table[kind]
    if ch not in chans:
        raise SystemExit("drillgen: --fx %s acts on %s, not %s" % (kind, "/".join(chans), ch))
    p = kv_list(bits[2] if len(bits) > 2 else "", "--fx " + kind)
    if sorted(p) != sorted(names):
        raise SystemExit("drillgen: --fx %s takes %s" % (kind, ", ".join(names)))
    return {"name": kind, "channel": ch, "params": p, "in_vocabulary": kind in VOCAB}


def parse_args(argv):
    p = argparse.ArgumentParser(prog="drillgen.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", help="LOG.csv (the truth goes to LOG.truth.json)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--duration", type=float, default=40.0, help="s logged")
    p.add_argument("--feed", default="1,0.8,0.1", help="true feed actuator: gain,tau s,delay s")
    p.add_argument("--rot", default="1,1.0,0.05", help="true rotary actuator: gain,tau s,delay s")
    p.add_argument("--off", default="", help="the declared model off the truth: feed_tau=0.9 "
                   "(a factor on the true value; a delay's in s added), of " + ", ".join(REFITS))
    p.add_argument("--c0", type=float, default=C0, help="the true c0, psi (declared: 325)")
    p.add_argument("--rock-factor", type=float, default=1.0, help="the true rocks' penetration over the declared")
    p.add_argument("--fx", action="append", default=[], help="an effect the drill has: KIND:CHANNEL:P=V,...")
    p.add_argument("--feed-levels", default="1000,2800", help="feed_cmd steps between these, psi")
    p.add_argument("--rpm-levels", default="55,115", help="rpm_cmd steps between these, rpm")
    p.add_argument("--feed-hold", default="3,7", help="a feed step held this long, s (min,max)")
    p.add_argument("--rpm-hold", default="5,10", help="an rpm step held this long, s (min,max)")
    p.add_argument("--from", dest="d0", type=float, default=0.1, help="start depth, ft")
    p.add_argument("--noise", default="", help="sensor noise sigmas, as feed=7.5,rpm=0.25,prot=8,rop=1.5")
    g = p.add_argument_group("logger artefacts")
    g.add_argument("--hold", type=int, default=1, help="a reading held this many rows (40: 10 Hz at 400 Hz)")
    g.add_argument("--quantise", default="", help="LSB per channel, as feed=0.5,prot=1")
    g.add_argument("--depth-lsb", type=float, default=0.0, help="a depth encoder's resolution, ft")
    g.add_argument("--from-rest", action="store_true", help="the drill at rest at t = 0 (outputs 0)")
    g.add_argument("--prelude", type=float, default=0.0,
                   help="s drilled before the log starts: its first half at --prelude-feed")
    g.add_argument("--prelude-feed", type=float, default=None, help="feed_cmd during the prelude, psi")
    g.add_argument("--backlash-start", type=float, default=0.0,
                   help="where a deadband's play starts, -0.5 .. 0.5 of its width from centred")
    g.add_argument("--names", choices=("drl", "messy"), default="drl")
    g.add_argument("--t0", type=float, default=0.0, help="the first row's time, s")
    g.add_argument("--crlf", action="store_true")
    g.add_argument("--bom", action="store_true")
    g.add_argument("--extra", action="store_true", help="unmapped columns and an unnamed index")
    p.add_argument("--drl", metavar="FILE", help="also write the declared model and a data statement")
    a = p.parse_args(argv)
    a.feed = [float(x) for x in a.feed.split(",")]
    a.rot = [float(x) for x in a.rot.split(",")]
    a.off = kv_list(a.off, "--off")
    for k in a.off:
        if k not in REFITS:
            p.error("--off %s: not one of %s" % (k, ", ".join(REFITS)))
    a.fx = [parse_fx(t) for t in a.fx]
    noise = dict(NOISE)
    noise.update(kv_list(a.noise, "--noise"))
    a.noise = noise
    a.quantise = kv_list(a.quantise, "--quantise")
    if a.hold < 1 or a.duration <= 1:
        p.error("--hold at least 1, --duration over 1 s")
    return a


def schedule(rng, t_end, lo, hi, hold):
    """step times (on the sample grid) and levels"""
    times, levels, t = [0.0], [rng.uniform(lo, hi)], 0.0
    while True:
        t += rng.uniform(*hold)
        if t >= t_end:
            break
        t = round(t / DT) * DT
        while True:  # a step large enough to show: a quarter of the range
            v = rng.uniform(lo, hi)
            if abs(v - levels[-1]) > 0.25 * (hi - lo):
                break
        times.append(t)
        levels.append(v)
    return np.array(times), np.array(levels)


def sampled(times, levels, t):
    """a step schedule sampled at t"""
    return levels[np.maximum(np.searchsorted(times, t + 1e-9, side="right") - 1, 0)]


def lag_exact(u, k, tau, delay, y0, u_before):
    """y at each sample of tau y' = k u(t - delay) - y, u held between its
    samples (u_before before the first): each step is split where the
    delayed input changes, and the lag solved exactly on each piece"""
    m = int(math.floor(delay / DT + 1e-9))
    f = delay - m * DT
    if f < 1e-12:
        f = 0.0
    n = len(u)
    y = np.empty(n)
    y[0] = y0
    e_f = math.exp(-f / tau)
    e_r = math.exp(-(DT - f) / tau)
    cur = y0
    for i in range(n - 1):
        # on [t_i, t_i + f) the input is sample i - m - 1, then sample i - m
        j1, j2 = i - m - 1, i - m
        v1 = u[j1] if j1 >= 0 else u_before
        v2 = u[j2] if j2 >= 0 else u_before
        if f > 0:
            cur = k * v1 + (cur - k * v1) * e_f
        cur = k * v2 + (cur - k * v2) * e_r
        y[i + 1] = cur
    return y


def delayed(x, tau):
    """x late by tau s, linearly between samples; before the log, its first"""
    if tau <= 0:
        return x.copy()
    t = np.arange(len(x)) * DT
    return np.interp(t - tau, t, x, left=x[0])


def backlash(u, width, start):
    """the output moves only once the input has taken up the play"""
    out = np.empty_like(u)
    b = u[0] + start * width
    h = width / 2
    for i, v in enumerate(u):
        if v > b + h:
            b = v - h
        elif v < b - h:
            b = v + h
        out[i] = b
    return out


def slew(x, up, down):
    out = np.empty_like(x)
    y = x[0]
    for i, v in enumerate(x):
        if i:
            d = v - y
            y += min(d, up * DT) if d > 0 else max(d, -down * DT)
        out[i] = y
    return out


def asym_lag(x, tau_up, tau_down):
    au = 1 - math.exp(-DT / tau_up) if tau_up > 0 else 1.0
    ad = 1 - math.exp(-DT / tau_down) if tau_down > 0 else 1.0
    out = np.empty_like(x)
    y = x[0]
    for i, v in enumerate(x):
        if i:
            y += (au if v > y else ad) * (v - y)
        out[i] = y
    return out


def simulate(a, rng):
    pre = int(round(a.prelude / DT))
    n = int(round(a.duration / DT)) + pre
    t = np.arange(n) * DT
    ft, fl = schedule(rng, a.duration, *[float(x) for x in a.feed_levels.split(",")],
                      [float(x) for x in a.feed_hold.split(",")])
    rt, rl = schedule(rng, a.duration, *[float(x) for x in a.rpm_levels.split(",")],
                      [float(x) for x in a.rpm_hold.split(",")])
    feed_cmd = sampled(ft, fl, t - pre * DT)
    rpm_cmd = sampled(rt, rl, t - pre * DT)
    if pre and a.prelude_feed is not None:
        # the first half of the prelude at prelude_feed, then the first
        # step: the log starts after that rise (or fall), settled
        feed_cmd[:pre // 2] = a.prelude_feed
    return plant(a, t, feed_cmd, rpm_cmd, pre), pre, (ft, fl, rt, rl)


def plant(a, t, feed_cmd, rpm_cmd, pre, layer_depth=None):
    """the drill driven by the commands: its true signals; the layers (and
    a band) by layer_depth when given, else by its own depth"""
    n = len(t)
    fx = {(e["name"], e["channel"]): e["params"] for e in a.fx}
    # commands: transport delay, then backlash
    u = {"feed": feed_cmd.copy(), "rpm": rpm_cmd.copy()}
    for ac, cc in (("feed", "feed_cmd"), ("rpm", "rpm_cmd")):
        p = fx.get(("command_delay", cc))
        if p:
            u[ac] = delayed(u[ac], p["tau"])
        p = fx.get(("deadband", cc))
        if p:
            u[ac] = backlash(u[ac], p["width"], a.backlash_start)
    # actuators: the drive's own lag and delay; the output's gain, slew, lag
    out = {}
    for ac, (k, tau, dl) in (("feed", a.feed), ("rpm", a.rot)):
        y0 = 0.0 if a.from_rest else k * u[ac][0]
        ub = 0.0 if a.from_rest else u[ac][0]
        y = lag_exact(u[ac], k, tau, dl, y0, ub)
        p = fx.get(("slew_limit", ac))
        if p:
            y = slew(y, p["up"], p["down"])
        p = fx.get(("asymmetric_lag", ac))
        if p:
            y = asym_lag(y, p["tau_up"], p["tau_down"])
        p = fx.get(("oscillation", ac))
        if p:
            y = y + p["amp"] * np.sin(2 * math.pi * p["hz"] * t)
        out[ac] = np.maximum(y, 0.0)
    w, n_act = out["feed"], out["rpm"]
    # the rock: a first pass for the layers, then depth integrated sample by sample
    droop = fx.get(("droop", "rpm"), {}).get("k", 0.0)
    wear = fx.get(("wear", "rop"), {}).get("rate", 0.0)
    band = fx.get(("rock_band", "rop"))
    depth = np.empty(n)
    rop = np.empty(n)
    pdist = np.empty(n)
    nn = np.empty(n)
    d = a.d0
    tops = [tt for tt, _ in BENCH]
    d_first = None
    for i in range(n):
        dl = d if layer_depth is None else layer_depth[i]
        li = max(j for j, tt in enumerate(tops) if dl >= tt) if dl >= 0 else 0
        a1, a2, a3, a6, a7 = ROCKS[BENCH[li][1]]
        a1 *= a.rock_factor
        wi = w[i]
        pd = a6 * wi ** a7 if wi > 0 else 0.0
        ni = n_act[i]
        if droop and ni > 0:  # N = n_act - k Prot, Prot = Pdist + c0 + c1 N
            ni = max((ni - droop * (pd + a.c0)) / (1 + droop * C1), 0.0)
        r = a1 * wi ** a2 * ni ** a3 if wi > 0 and ni > 0 else 0.0
        if i == pre:
            d_first = d
        if wear and d_first is not None:
            r *= math.exp(-wear * abs(d - d_first))
        if band and band["top"] <= dl < band["bottom"]:
            r *= band["factor"]
        depth[i], rop[i], pdist[i], nn[i] = d, r, pd, ni
        d += r * DT / 3600.0
    prot = pdist + a.c0 + C1 * nn
    true = {"t": t, "feed_cmd": feed_cmd, "rpm_cmd": rpm_cmd, "depth": depth,
            "feed": w, "rpm": nn, "prot": prot, "rop": rop}
    return true


def sensed(a, true):
    """the sensors' readings before noise: gain, offset, delay"""
    fx = {(e["name"], e["channel"]): e["params"] for e in a.fx}
    out = {}
    for c in SENSORS:
        g = fx.get(("gain", c), {}).get("g", 1.0)
        b = fx.get(("offset", c), {}).get("b", 0.0)
        out[c] = delayed(g * true[c] + b, fx.get(("delay", c), {}).get("tau", 0.0))
    return out


def hold(a, v):
    """the logger reads every a.hold rows and repeats the reading"""
    return np.repeat(v[::a.hold], a.hold)[:len(v)] if a.hold > 1 else v


def sense(a, rng, true, pre):
    """the readings: sensor effects, noise, the logger's hold and quantisation"""
    n = len(true["t"])
    fx = {(e["name"], e["channel"]): e["params"] for e in a.fx}
    rows = {}
    ideal = sensed(a, true)
    for c in ("feed_cmd", "rpm_cmd", "depth") + SENSORS:
        v = true[c].copy()
        if c in SENSORS:
            v = ideal[c] + rng.normal(0.0, a.noise[c], n)
        rows[c] = v
    spikes = {}
    for (kind, c), p in fx.items():
        if kind == "spikes":
            at = np.sort(rng.choice(np.arange(pre + 400, n - 400), int(p["count"]), replace=False))
            sign = rng.choice([-1.0, 1.0], len(at))
            rows[c][at] += sign * p["size"] * a.noise[c]
            spikes[c] = ((at - pre) * DT + a.t0).tolist()
    for c in rows:
        v = hold(a, rows[c][pre:])
        lsb = a.depth_lsb if c == "depth" else a.quantise.get(c, 0.0)
        if lsb > 0:
            v = np.round(v / lsb) * lsb
        rows[c] = v
    rows["t"] = true["t"][pre:] - pre * DT + a.t0
    # the error a perfect model leaves, replayed on the logged commands:
    # the noise, and what the logger's hold and quantisation and the spikes
    # add to it.  Held, the commands are late as the readings are: the
    # drill driven by the held commands is the model's best
    # (and the layers by the logged depth, as a replay takes them)
    if a.hold > 1 or a.depth_lsb > 0:
        fc, rc, dep = true["feed_cmd"].copy(), true["rpm_cmd"].copy(), true["depth"].copy()
        fc[pre:], rc[pre:] = hold(a, fc[pre:]), hold(a, rc[pre:])
        dep[pre:] = rows["depth"]
        ideal = sensed(a, plant(a, true["t"], fc, rc, pre, dep))
    floor = {c: float(np.sqrt(np.mean((rows[c] - ideal[c][pre:]) ** 2))) for c in SENSORS}
    return rows, spikes, floor


def expectations(a):
    """what explain should say: the effects in its vocabulary, the refits
    of the declared model, and the out-of-vocabulary structure"""
    find, unexpl = [], []
    for e in a.fx:
        if e["in_vocabulary"]:
            find.append({"kind": "effect", "name": e["name"], "channel": e["channel"],
                         "params": e["params"]})
        elif e["name"] == "oscillation":
            unexpl.append({"channel": e["channel"], "periodic": True, "freq": e["params"]["hz"]})
        else:
            unexpl.append({"channel": e["channel"], "periodic": False, "outliers": int(e["params"]["count"])})
    for k, f in a.off.items():
        if k.endswith("_delay"):
            # the declared delay is the truth's plus f: a refit of a delay is
            # no refit drl has; it is a command delay (f < 0) or nothing
            if f < 0:
                find.append({"kind": "effect", "name": "command_delay",
                             "channel": "feed_cmd" if k.startswith("feed") else "rpm_cmd",
                             "params": {"tau": -f}})
            continue
        # the declared value is f times the truth: the refit's factor is 1 / f
        find.append({"kind": "refit", "parameter": k, "declared": 1.0, "fitted": 1.0 / f})
    if a.rock_factor != 1.0:
        find.append({"kind": "refit", "parameter": "rock_factor", "declared": 1.0,
                     "fitted": a.rock_factor})
    if a.c0 != C0:
        find.append({"kind": "refit", "parameter": "c0", "declared": C0, "fitted": a.c0,
                     "not_identifiable_with": {"kind": "effect", "name": "offset", "channel": "prot",
                                               "params": {"b": a.c0 - C0}}})
    return find, unexpl


def declared(a):
    """the declared actuators: the truth with --off applied"""
    fk, ft, fd = a.feed
    rk, rt, rd = a.rot
    o = a.off
    fk *= o.get("feed_gain", 1.0)
    rk *= o.get("rot_gain", 1.0)
    ft *= o.get("feed_tau", 1.0)
    rt *= o.get("rot_tau", 1.0)
    fd = max(fd + o.get("feed_delay", 0.0), 0.0)
    rd = max(rd + o.get("rot_delay", 0.0), 0.0)
    return (fk, ft, fd), (rk, rt, rd)


def fmt(v):
    return "%.7g" % v


def write_csv(a, rows):
    cols = ["t", "feed_cmd", "rpm_cmd", "depth", "feed", "rpm", "prot", "rop"]
    if a.names == "messy":
        cols = ["t", "depth", "rop", "feed", "rpm", "prot", "feed_cmd", "rpm_cmd"]
    names = {c: (MESSY[c] if a.names == "messy" else c) for c in cols}
    scale = {c: 1.0 for c in cols}
    if a.names == "messy":
        scale["rop"] = 1 / FT_PER_M  # written in m/h
    head = ([""] if a.extra else []) + [names[c] for c in cols] + (["Bit Air (psi)", "Hoist V"] if a.extra else [])
    lines = [",".join('"%s"' % h if "," in h else h for h in head)]
    n = len(rows["t"])
    data = [rows[c] * scale[c] for c in cols]
    for i in range(n):
        cells = ["%.6f" % data[0][i]] + [fmt(x[i]) for x in data[1:]]
        if a.extra:
            cells = [str(i)] + cells + ["%.1f" % (40 + (i % 7)), "%.2f" % (3.1 + 0.01 * (i % 5))]
        lines.append(",".join(cells))
    eol = "\r\n" if a.crlf else "\n"
    with open(a.out, "w", encoding="utf-8-sig" if a.bom else "utf-8", newline="") as f:
        f.write(eol.join(lines) + eol)
    return names, scale


def drl_text(a, names, scale, dec):
    (fk, ft, fd), (rk, rt, rd) = dec
    q = lambda s: '"%s"' % s
    cols = []
    for c in ("feed_cmd", "rpm_cmd", "depth", "feed", "rpm", "prot", "rop"):
        if scale[c] != 1.0:
            cols.append("%s: column(%s, scale = 1 m/h)" % (c, q(names[c])))
        else:
            cols.append("%s: %s" % (c, q(names[c])))
    return ("# the declared model of %s (drillgen.py, seed %d); its truth: %s\n"
            'use "thesis"\n'
            "drill rig = drill { feed: single(lag1(gain = %r, tau = %r s, delay = %r s)),\n"
            "                    rotary: single(lag1(gain = %r, tau = %r s, delay = %r s)) }\n"
            "model declared = model { drill: rig, strata: bench, from: %r ft }\n"
            "data log { file: %s, time: %s,\n  columns: { %s } }\n"
            % (os.path.basename(a.out), a.seed, os.path.basename(stem(a.out)) + ".truth.json",
               fk, ft, fd, rk, rt, rd, a.d0, q(os.path.basename(a.out)), q(names["t"]),
               ",\n    ".join(cols)))


def stem(path):
    return path[:-4] if path.endswith(".csv") else path


def main(argv):
    a = parse_args(argv)
    rng = np.random.default_rng(a.seed)
    true, pre, sched = simulate(a, rng)
    rows, spikes, floor = sense(a, rng, true, pre)
    names, scale = write_csv(a, rows)
    dec = declared(a)
    find, unexpl = expectations(a)
    oov = [e for e in a.fx if not e["in_vocabulary"]]
    kind = ("clean" if not find and not unexpl else
            "oov" if oov and not any(f["kind"] == "effect" for f in find) else
            "misspecified" if all(f["kind"] == "refit" for f in find) and not unexpl else "effect")
    truth = {
        "generator": "drillgen.py", "seed": a.seed, "argv": argv, "step": DT,
        "rows": len(rows["t"]), "duration": a.duration, "t0": a.t0,
        "class": kind,
        "actuators": {"feed": dict(zip(("gain", "tau", "delay"), a.feed)),
                      "rpm": dict(zip(("gain", "tau", "delay"), a.rot))},
        "declared": {"feed": dict(zip(("gain", "tau", "delay"), dec[0])),
                     "rpm": dict(zip(("gain", "tau", "delay"), dec[1]))},
        "off": a.off, "c0": a.c0, "c0_declared": C0, "c1": C1, "rock_factor": a.rock_factor,
        "effects": a.fx,
        "expect": {"findings": find, "unexplained": unexpl},
        "noise": {c: a.noise[c] for c in SENSORS},
        "floor": floor,
        "spikes_at": spikes,
        "schedule": {"feed_times": sched[0].tolist(), "feed_levels": sched[1].tolist(),
                     "rpm_times": sched[2].tolist(), "rpm_levels": sched[3].tolist()},
        "logger": {"hold": a.hold, "quantise": a.quantise, "depth_lsb": a.depth_lsb,
                   "from_rest": a.from_rest, "prelude": a.prelude, "prelude_feed": a.prelude_feed,
                   "backlash_start": a.backlash_start},
        "csv": {"names": a.names, "columns": names, "scale": scale, "crlf": a.crlf, "bom": a.bom,
                "extra": a.extra},
        "depth": {"first": float(rows["depth"][0]), "last": float(rows["depth"][-1])},
    }
    with open(stem(a.out) + ".truth.json", "w") as f:
        json.dump(truth, f, indent=1)
        f.write("\n")
    if a.drl:
        with open(a.drl, "w") as f:
            f.write(drl_text(a, names, scale, dec))
    return 0


# ------------------------------------------------------------- judging
# what the issue demands of explain on a log, against its truth; read from
# drl's JSON report as issue 15's contract writes it.  A field the report
# lacks fails the assertion, marked "(no field ...)".
DOWNSTREAM = {"feed": ("feed", "prot", "rop"), "rpm": ("rpm", "prot", "rop"),
              "prot": ("prot",), "rop": ("rop",)}


def _close(name, want, got):
    if name in ("top", "bottom"):
        return abs(got - want) <= 0.03
    if name == "b":
        return abs(got - want) <= 0.05 * abs(want) + 2.0
    if name == "rate":
        return abs(got - want) <= 0.1 * abs(want)
    return abs(got - want) <= 0.05 * abs(want) + 1e-9


def _same(f, e):
    if f.get("kind", "effect") != e["kind"]:
        return False
    if e["kind"] == "effect":
        return f.get("name") == e["name"] and f.get("channel") == e["channel"]
    return f.get("parameter") == e["parameter"]


def _desc(e):
    if e.get("kind", "effect") == "effect":
        return "%s on %s" % (e["name"], e["channel"])
    return "model off: %s" % e["parameter"]


def _refit_ok(e, f):
    """a refit's fitted value: a factor, or c0 in psi"""
    if "fitted" not in f:
        return False, "no field fitted"
    if e["parameter"] == "c0":
        return abs(f["fitted"] - e["fitted"]) <= 10.0, "c0 %g, truth %g psi" % (f["fitted"], e["fitted"])
    fac = f["fitted"] / f.get("declared", 1.0) if f.get("declared") else f["fitted"]
    return abs(fac / e["fitted"] - 1) <= 0.03, "factor %g, truth %g" % (fac, e["fitted"])


def _intervals(e, f):
    """a finding's 95 % intervals: there, around its value, and the truth
    within three half-widths of it (the intervals come from the cost's
    curvature: a model slightly off may make them narrow, not wild)"""
    out = []
    if e["kind"] == "refit":
        want = {"factor": e["fitted"]} if e["parameter"] != "c0" else {"c0": e["fitted"]}
        got = {k: f.get("fitted") for k in want}
        lo = {k: f.get("lo") for k in want}
        hi = {k: f.get("hi") for k in want}
        if e["parameter"] != "c0" and f.get("declared"):
            d = f["declared"]
            got = {k: v / d if v is not None else None for k, v in got.items()}
            lo = {k: v / d if isinstance(v, (int, float)) else None for k, v in lo.items()}
            hi = {k: v / d if isinstance(v, (int, float)) else None for k, v in hi.items()}
    else:
        want, got = e["params"], f.get("params", {})
        lo, hi = f.get("lo") or {}, f.get("hi") or {}
    for k, v in want.items():
        name = "95 %% interval of %s's %s" % (_desc(e), k)
        a, b, x = lo.get(k), hi.get(k), got.get(k)
        if not isinstance(a, (int, float)) or not isinstance(b, (int, float)) or x is None:
            out.append((name, False, "(no field lo/hi)"))
            continue
        half = (b - a) / 2
        ok = a <= x <= b and abs(v - (a + b) / 2) <= 3 * half
        out.append((name, ok, "%g .. %g around %g, truth %g" % (a, b, x, v)))
    return out


def judge(truth, rep, sigma_tol=1.2):
    """[(assertion, passed, detail)] for one explain report"""
    out = []
    exp = truth["expect"]
    has_find = "findings" in rep
    found = rep["findings"] if has_find else [dict(kind="effect", **x) for x in rep.get("effects", [])]
    allowed = []
    for e in exp["findings"]:
        alt = e.get("not_identifiable_with")
        cands = [e] + ([alt] if alt else [])
        allowed += cands
        name = "names " + _desc(e) + (" or " + _desc(alt) if alt else "")
        if not has_find and e["kind"] == "refit":
            out.append((name, False, "(no field findings)"))
            continue
        hit = [f for f in found if any(_same(f, c) for c in cands)]
        if not hit:
            out.append((name, False, "found %s" % [_desc(f) for f in found]))
            continue
        f = hit[0]
        which = [c for c in cands if _same(f, c)][0]
        if which["kind"] == "refit":
            ok, det = _refit_ok(which, f)
        else:
            bad = [(k, v, f.get("params", {}).get(k)) for k, v in which["params"].items()
                   if f.get("params", {}).get(k) is None or not _close(k, v, f["params"][k])]
            ok, det = not bad, "params %s" % f.get("params") if bad else ""
        out.append((name, ok, det))
        out += _intervals(which, f)
        if alt:
            other = [c for c in cands if c is not which][0]
            na = f.get("not_identifiable_with")
            out.append(("says not identifiable: %s and %s" % (_desc(e), _desc(alt)),
                        bool(na) and _same(na, other),
                        "(no field not_identifiable_with)" if "not_identifiable_with" not in f else str(na)))
    if found:
        pars, cor = rep.get("parameters"), rep.get("correlations")
        out.append(("fitted parameters with intervals and their correlations",
                    isinstance(pars, list) and len(pars) >= len(found) and isinstance(cor, list)
                    and len(cor) == len(pars) and all(len(r) == len(pars) for r in cor),
                    "(no field parameters/correlations)" if pars is None or cor is None else
                    "%d parameters, %d correlation rows" % (len(pars), len(cor))))
    extra = [f for f in found if not any(_same(f, c) for c in allowed)]
    what = {"clean": "nothing claimed on a clean log", "misspecified": "no effect claimed on a mis-specified log"}
    out.append((what.get(truth["class"], "claims nothing it should not"), not extra,
                "claimed %s" % [_desc(f) for f in extra] if extra else ""))
    # every channel's error after: at the noise, but where structure out of
    # the vocabulary stays (an oscillation downstream of its drive)
    spared = set()
    for u in exp["unexplained"]:
        if u["periodic"]:
            spared |= set(DOWNSTREAM[u["channel"]])
    for c, ch in sorted(rep.get("channels", {}).items()):
        if c in spared or c not in truth["noise"]:
            continue
        s = truth["floor"][c]
        r = ch.get("rmse_after")
        out.append(("%s rmse after <= %.1f x the noise" % (c, sigma_tol), r is not None and r <= sigma_tol * s,
                    "%.4g vs noise %.4g (%.2f)" % (r, s, r / s) if r is not None else "(no field rmse_after)"))
    un = rep.get("unexplained", [])
    lg = truth["logger"]
    if truth["class"] == "clean" and lg["hold"] == 1 and not lg["depth_lsb"]:
        out.append(("nothing left unexplained on a clean log", not un, str(un)))
    periodic = lambda u: u.get("periodic", u.get("kind") == "periodic")
    want_p = [u for u in exp["unexplained"] if u["periodic"]]
    if not want_p:
        lines = [u for u in un if periodic(u)]
        out.append(("no false periodic line", not lines, str(lines) if lines else ""))
    for u in want_p:
        hit = [x for x in un if periodic(x) and x.get("channel") in DOWNSTREAM[u["channel"]]
               and abs((x.get("freq", x.get("frequency")) or 0) / u["freq"] - 1) <= 0.05]
        out.append(("periodic line at %g Hz on %s" % (u["freq"], u["channel"]), bool(hit), str(un)))
        if hit:
            out.append(("its p-value below 1 %", "p" in hit[0] and hit[0]["p"] < 0.01,
                        "(no field p)" if "p" not in hit[0] else "p %g" % hit[0]["p"]))
    for u in exp["unexplained"]:
        if u["periodic"]:
            continue
        hit = [x for x in un if x.get("channel") == u["channel"]]
        ok = bool(hit) and "outliers" in hit[0] and abs(hit[0]["outliers"] - u["outliers"]) <= 1
        out.append(("%d spikes on %s counted" % (u["outliers"], u["channel"]), ok,
                    "(no field outliers)" if hit and "outliers" not in hit[0] else str(un)))
    if lg["hold"] == 1:
        for c, ch in sorted(rep.get("channels", {}).items()):
            if c in truth["noise"]:
                out.append(("%s not taken as held" % c, ch.get("held") is False,
                            "(no field held)" if "held" not in ch else "held %s" % ch.get("held")))
    if lg["hold"] > 1 or lg["quantise"]:
        for c, ch in sorted(rep.get("channels", {}).items()):
            if c not in truth["noise"]:
                continue
            s = truth["noise"][c]
            nz = ch.get("noise")
            out.append(("%s noise floor within 20 %% of sigma" % c, nz is not None and abs(nz / s - 1) <= 0.2,
                        "%.4g vs %.4g" % (nz, s) if nz is not None else "(no field noise)"))
            if lg["hold"] > 1:
                rpr = ch.get("rows_per_reading")
                out.append(("%s held, %d rows a reading" % (c, lg["hold"]),
                            ch.get("held") is True and rpr is not None and abs(rpr / lg["hold"] - 1) <= 0.1,
                            "(no field held)" if "held" not in ch else "held %s, %s" % (ch.get("held"), rpr)))
                nr = ch.get("neff_ratio")
                out.append(("%s effective count about 1/%d a row" % (c, lg["hold"]),
                            nr is not None and 0.5 / lg["hold"] <= nr <= 1.5 / lg["hold"],
                            "(no field neff_ratio)" if nr is None else "neff_ratio %g" % nr))
            if c in lg["quantise"]:
                lsb = ch.get("lsb")
                out.append(("%s quantised to %g" % (c, lg["quantise"][c]),
                            lsb is not None and abs(lsb / lg["quantise"][c] - 1) <= 0.01,
                            "(no field lsb)" if lsb is None else "lsb %g" % lsb))
    return out


def judge_compare(truth, rep, sigma_tol=1.2, samples=None):
    out = []
    chans = rep.get("channels", {})
    out.append(("compare: the report has channels", bool(chans), "channels %s" % sorted(chans)))
    for c, ch in sorted(chans.items()):
        if c not in truth["noise"]:
            continue
        s = truth["floor"][c]
        r = ch.get("rmse")
        out.append(("compare: %s rmse <= %.1f x the noise" % (c, sigma_tol), r is not None and r <= sigma_tol * s,
                    "%.4g vs noise %.4g (%.2f)" % (r, s, r / s) if r is not None else "(no field rmse)"))
    if samples is not None:
        out.append(("compare: %d samples in the window" % samples, abs(rep.get("samples", -1) - samples) <= 1,
                    "samples %s" % rep.get("samples")))
    return out


def report_of(path, statement, name=None):
    j = json.load(open(path))
    reps = j.get("reports", [j])
    reps = [r for r in reps if r.get("statement") == statement and (name is None or r.get("name") == name)]
    if not reps:
        raise SystemExit("drillgen: %s: no %s report" % (path, statement))
    return reps[0]


def judge_main(argv):
    """drillgen.py judge TRUTH.json REPORT.json [explain|compare [SAMPLES]]:
    one line per assertion, FAIL first; exit 1 when any fails"""
    truth = json.load(open(argv[0]))
    kind = argv[2] if len(argv) > 2 else "explain"
    rep = report_of(argv[1], kind)
    res = judge(truth, rep) if kind == "explain" else \
        judge_compare(truth, rep, samples=int(argv[3]) if len(argv) > 3 else None)
    for name, ok, det in res:
        print("%s %s%s" % ("ok:  " if ok else "FAIL:", name, (": " + det) if det and not ok else ""))
    return 0 if all(ok for _, ok, _ in res) else 1


if __name__ == "__main__":
    if sys.argv[1:2] == ["judge"]:
        sys.exit(judge_main(sys.argv[2:]))
    sys.exit(main(sys.argv[1:]))
