#!/usr/bin/python3
"""mwdgen - write a realistic MWD log of a drill in a layered hole, and its truth.

An independent writer for testing drl's measured-data statements: it has
its own model of the drill (nothing of drl's code), so a log it writes
checks drl against something drl did not make.

The hole is a stack of layers, each with its own rock laws
    R     = a1 W^a2 N^a3          ft/hr   (W psi of feed pressure, N rpm)
    Pdist = a6 W^a7               psi
    Prot  = Pdist + c0 + c1 N     psi
and the log records WOB = lbf_per_psi * W and torque = ftlbf_per_psi * Prot
(or W and Prot themselves, with --signals).  The driller varies W and N
(steps, ramps, noise) so that the laws can be told apart; ROP carries
lognormal noise.  Quirks of real loggers are switched on one by one.

Writes LOG.csv and LOG.truth.json (layer tops in ft and in the log's unit,
the coefficients, exact counts of the rows of each kind written, units,
column names and scales).  Deterministic by --seed.
"""
import argparse
import datetime as dt
import json
import math
import sys

import numpy as np

FT_PER_M = 1 / 0.3048
LBF_PER_N = 1 / 4.4482216152605
FTLBF_PER_NM = 1 / 1.3558179483314004
G0 = 9.80665

# per unit of the log, in ft, lbf, ft*lbf, ft/hr
SCALES = {
    "depth": {"m": FT_PER_M, "ft": 1.0},
    "wob": {"kN": 1000 * LBF_PER_N, "tf": 1000 * G0 * LBF_PER_N,
            "klbf": 1000.0, "lbf": 1.0},
    "torque": {"kN*m": 1000 * FTLBF_PER_NM, "ft*lbf": 1.0},
    "rop": {"m/h": FT_PER_M, "ft/h": 1.0, "ft/hr": 1.0},
    "rpm": {"rpm": 1.0},
    "feed": {"psi": 1.0},
    "prot": {"psi": 1.0},
}
# how each unit is written in a header and in drl
HEADER_UNIT = {"kN*m": "kN·m", "ft*lbf": "ft·lbf"}
QUANTUM = {  # in the log's units
    "m": 0.01, "ft": 0.01, "kN": 0.1, "tf": 0.01, "klbf": 0.01, "lbf": 1,
    "kN*m": 0.01, "ft*lbf": 1, "m/h": 0.01, "ft/h": 0.01, "ft/hr": 0.01,
    "rpm": 1, "psi": 1,
}
ISO_FORMATS = ("iso", "iso-space", "iso-offset", "epoch", "epoch-ms")


class Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    pass


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="mwdgen.py",
        description=__doc__,
        formatter_class=Formatter)
    p.add_argument("out", help="the log to write (LOG.csv; the truth goes to LOG.truth.json)")
    p.add_argument("--seed", type=int, default=1)
    g = p.add_argument_group("hole and rocks")
    g.add_argument("--units", choices=("metric", "imperial"), default="metric")
    g.add_argument("--wob-unit", choices=("kN", "tf", "klbf"), help="metric WOB unit (default kN; imperial: klbf)")
    g.add_argument("--signals", default="wob,torque",
                   help="logged force signals: wob,torque | feed,prot | wob,torque,feed,prot | wob (no torque)")
    g.add_argument("--names", choices=("plain", "messy", "drl"), default="plain",
                   help="header: plain names, messy (spaces, units in names, unnamed columns), "
                        "or drl's signal names (then in the thesis' units)")
    g.add_argument("--start", type=float, default=0.0, help="first depth, in the log's depth unit")
    g.add_argument("--length", type=float, help="hole length logged, in the log's depth unit (default 100 m or 330 ft)")
    g.add_argument("--layers", type=int, default=5)
    g.add_argument("--min-thick", type=float, help="thinnest layer, in the log's depth unit (default 6 m or 20 ft)")
    g.add_argument("--sigma", type=float, default=0.1, help="noise sigma of ln ROP")
    g.add_argument("--sigma-prot", type=float, default=0.02, help="noise sigma of ln Prot")
    g.add_argument("--lbf-per-psi", type=float, default=37.5)
    g.add_argument("--ftlbf-per-psi", type=float, default=6.25)
    g.add_argument("--c0", type=float, default=325.0)
    g.add_argument("--c1", type=float, default=1.8443)
    g = p.add_argument_group("index and sampling")
    g.add_argument("--index", choices=("depth", "time"), default="depth")
    g.add_argument("--step", type=float, help="depth step in the log's unit (default 0.05 m or 0.5 ft)")
    g.add_argument("--time-step", type=float, default=5.0, help="time step, s (time index)")
    g.add_argument("--jitter", type=float, default=0.1, help="relative jitter of the step")
    g.add_argument("--timestamp", choices=ISO_FORMATS + ("none",), default="none",
                   help="a timestamp column (depth index) or the time index's format (time index: default iso)")
    g.add_argument("--quantise", action="store_true", help="round values to a logger's resolution")
    g = p.add_argument_group("quirks")
    g.add_argument("--bom", action="store_true")
    g.add_argument("--crlf", action="store_true")
    g.add_argument("--preamble", type=int, default=0, help="lines before the header")
    g.add_argument("--pandas-index", action="store_true", help="an unnamed first index column (messy implies it)")
    g.add_argument("--blank-columns", type=int, help="blank trailing columns (messy: 3)")
    g.add_argument("--pullbacks", type=int, default=0, help="pull-backs: the bit goes back and re-drills")
    g.add_argument("--offbottom", type=int, default=0, help="connections with off-bottom rows (rpm 0, wob 0)")
    g.add_argument("--missing", type=float, default=0.0, help="fraction of missing cells (not in the index)")
    g = p.add_argument_group("model-off")
    g.add_argument("--transition", type=float, default=0.0,
                   help="gradual transition between layers over this length (log's depth unit)")
    g.add_argument("--trend", type=float, default=0.0, help="change of ln a1 from a layer's top to its base")
    g.add_argument("--a3-drift", type=float, default=0.0, help="change of a3 from the top of the log to its bottom")
    g.add_argument("--drl", metavar="FILE",
                   help="also write drl for the log: the true rocks (mwd_l1..), strata mwd_truth "
                        "and a data statement mwd_log reading the log by its columns and units")
    g.add_argument("--drl-extra", metavar="TEXT", default="",
                   help="fields added to that data statement, as 'where: rpm > 10 rpm'")
    a = p.parse_args(argv)
    if a.names == "drl":
        a.units = "imperial"
    imperial = a.units == "imperial"
    a.depth_unit = "ft" if imperial else "m"
    if a.names == "drl":
        a.wob_unit, a.torque_unit, a.rop_unit = "lbf", "ft*lbf", "ft/hr"
    else:
        a.wob_unit = a.wob_unit or ("klbf" if imperial else "kN")
        a.torque_unit = "ft*lbf" if imperial else "kN*m"
        a.rop_unit = "ft/h" if imperial else "m/h"
    a.length = a.length if a.length is not None else (330.0 if imperial else 100.0)
    a.min_thick = a.min_thick if a.min_thick is not None else (20.0 if imperial else 6.0)
    a.step = a.step if a.step is not None else (0.5 if imperial else 0.05)
    a.signals = [s.strip() for s in a.signals.split(",") if s.strip()]
    for s in a.signals:
        if s not in ("wob", "torque", "feed", "prot"):
            p.error("unknown signal '%s' in --signals" % s)
    if a.blank_columns is None:
        a.blank_columns = 3 if a.names == "messy" else 0
    a.pandas_index = a.pandas_index or a.names == "messy"
    if a.index == "time" and a.timestamp == "none":
        a.timestamp = "iso"
    if a.names == "drl" and a.index == "time":
        a.timestamp = "seconds"  # drl's own logs: t in s
    if a.layers < 1 or a.length <= 0 or a.step <= 0 or a.min_thick <= 0:
        p.error("--layers, --length, --step and --min-thick must be positive")
    if a.layers * a.min_thick > a.length / 1.2:
        p.error("%d layers of at least %g do not fit in %g" % (a.layers, a.min_thick, a.length))
    return a


class Hole:
    """The layers and their laws by depth (ft)."""

    def __init__(self, a, rng):
        sc = SCALES["depth"][a.depth_unit]
        self.start = a.start * sc
        self.end = (a.start + a.length) * sc
        k, tmin = a.layers, a.min_thick * sc
        spare = (self.end - self.start) - k * tmin
        th = tmin + spare * rng.dirichlet(np.full(k, 2.0))
        self.tops = self.start + np.concatenate(([0.0], np.cumsum(th)[:-1]))
        self.rocks = []
        prev = None
        for _ in range(k):
            while True:
                a2 = rng.uniform(0.45, 1.1)
                a3 = rng.uniform(0.6, 1.1)
                lnr = rng.uniform(math.log(25), math.log(250))  # R at 2000 psi, 80 rpm
                # neighbours differ enough that the change is in the data
                if prev is None or abs(lnr - prev[0]) > 0.4 or abs(a2 - prev[1]) > 0.25:
                    break
            a1 = math.exp(lnr - a2 * math.log(2000) - a3 * math.log(80))
            a7 = rng.uniform(0.62, 0.8)
            a6 = rng.uniform(900, 2400) / 2000 ** a7
            self.rocks.append({"a1": a1, "a2": a2, "a3": a3, "a6": a6, "a7": a7})
            prev = (lnr, a2)
        self.transition = a.transition * sc
        self.trend = a.trend
        self.a3_drift = a.a3_drift

    def layer(self, d):
        return int(np.searchsorted(self.tops, d, side="right") - 1)

    def laws(self, d):
        """ln a1, a2, a3, ln a6, a7 at depth d (ft), model-off effects included."""
        i = max(self.layer(d), 0)
        v = self._vec(i)
        if self.transition > 0:
            # blend with the neighbour across each top, over the transition length
            h = self.transition / 2
            if i + 1 < len(self.tops) and d > self.tops[i + 1] - h:
                f = (d - (self.tops[i + 1] - h)) / self.transition
                v = (1 - f) * v + f * self._vec(i + 1)
            elif i > 0 and d < self.tops[i] + h:
                f = ((self.tops[i] + h) - d) / self.transition
                v = (1 - f) * v + f * self._vec(i - 1)
        if self.trend:
            base = self.tops[i + 1] if i + 1 < len(self.tops) else self.end
            v[0] += self.trend * ((d - self.tops[i]) / (base - self.tops[i]) - 0.5)
        if self.a3_drift:
            v[2] += self.a3_drift * ((d - self.start) / (self.end - self.start) - 0.5)
        return v

    def _vec(self, i):
        r = self.rocks[i]
        return np.array([math.log(r["a1"]), r["a2"], r["a3"], math.log(r["a6"]), r["a7"]])


class Driller:
    """W (psi) and N (rpm) the driller holds, by drilled footage: steps and
    ramps, W and N moved apart, with a little noise."""

    def __init__(self, rng, start, end):
        self.rng = rng
        knots, levels = [start], [(2000.0, 80.0)]
        d = start
        while d < end + 10:
            d += rng.uniform(1.5, 7.0)
            w, n = levels[-1]
            move = rng.integers(3)
            if move != 1:
                w = rng.uniform(900, 3200)
            if move != 0:
                n = rng.uniform(45, 130)
            if rng.random() < 0.6:  # a step: the level holds, then jumps
                knots.append(d - 1e-3)
                levels.append(levels[-1])
            knots.append(d)
            levels.append((w, n))
        self.knots = np.array(knots)
        self.w = np.array([l[0] for l in levels])
        self.n = np.array([l[1] for l in levels])
        self.ew = 0.0
        self.en = 0.0

    def at(self, d):
        # AR(1) wander, so neighbouring samples are alike as real ones are
        self.ew = 0.8 * self.ew + self.rng.normal(0, 0.02)
        self.en = 0.8 * self.en + self.rng.normal(0, 0.01)
        w = np.interp(d, self.knots, self.w) * math.exp(self.ew)
        n = np.interp(d, self.knots, self.n) * math.exp(self.en)
        return w, n


def drilling_row(hole, a, rng, d, w, n):
    la1, a2, a3, la6, a7 = hole.laws(d)
    r = math.exp(la1 + a2 * math.log(w) + a3 * math.log(n) + rng.normal(0, a.sigma))
    prot = (math.exp(la6 + a7 * math.log(w)) + a.c0 + a.c1 * n) * math.exp(rng.normal(0, a.sigma_prot))
    return {"depth": d, "feed": w, "rpm": n, "rop": r, "prot": prot,
            "wob": a.lbf_per_psi * w, "torque": a.ftlbf_per_psi * prot, "kind": "drill"}


def off_row(d, kind, rng, a):
    """An off-bottom row (connection) or a pull-back/reaming row: light or no
    weight, so `wob > 2 klbf` fails on every one of them."""
    if kind == "offbottom":
        return {"depth": d, "feed": 0.0, "rpm": 0.0, "rop": 0.0, "prot": 0.0,
                "wob": 0.0, "torque": 0.0, "kind": kind}
    n = 0.0 if rng.random() < 0.3 else rng.uniform(30, 90)
    wob = rng.uniform(0, 1500)
    prot = a.c0 * rng.uniform(0.3, 1.0) + a.c1 * n if n > 0 else 0.0
    rop = rng.uniform(60, 300) if n > 0 else 0.0
    return {"depth": d, "feed": wob / a.lbf_per_psi, "rpm": n, "rop": rop, "prot": prot,
            "wob": wob, "torque": a.ftlbf_per_psi * prot, "kind": kind}


def depth_rows(a, hole, rng):
    """Rows by depth: one a sample of new footage, with pull-backs (the bit
    goes up, then re-drills down to the deepest point) and connections."""
    sc = SCALES["depth"][a.depth_unit]
    step = a.step * sc
    drill = Driller(rng, hole.start, hole.end)
    n_est = int((hole.end - hole.start) / step)
    lo, hi = int(0.05 * n_est), int(0.95 * n_est)
    pb_at = set(rng.choice(np.arange(lo, hi), size=a.pullbacks, replace=False)) if a.pullbacks else set()
    ob_at = set(rng.choice(np.arange(lo, hi), size=a.offbottom, replace=False)) if a.offbottom else set()
    rows, d, i, ob_left = [], hole.start, 0, 0
    while d <= hole.end:
        if ob_left > 0:
            rows.append(off_row(d, "offbottom", rng, a))
            ob_left -= 1
        else:
            w, n = drill.at(d)
            rows.append(drilling_row(hole, a, rng, d, w, n))
        if i in ob_at:
            ob_left = int(rng.integers(1, 6))
        if i in pb_at:
            deepest = d
            back = min(rng.uniform(1.0, 6.0), d - hole.start - step)
            s = step * rng.uniform(1, 3)
            up = deepest - s
            while up > deepest - back:
                rows.append(off_row(up, "pullback", rng, a))
                up -= s
            down = up + s
            while down < deepest - 1e-6:
                rows.append(off_row(down, "pullback", rng, a))
                down += s
            rows.append(off_row(deepest, "pullback", rng, a))  # back on bottom: the deepest again
        d += step * (1 + a.jitter * rng.uniform(-1, 1))
        i += 1
    return rows


def time_rows(a, hole, rng):
    """Rows by time: the bit drills, stops at connections (off bottom, the
    depth held), and pulls back and reams down again."""
    drill = Driller(rng, hole.start, hole.end)
    rows, d, t = [], hole.start, 0.0
    span = hole.end - hole.start
    pb = sorted(rng.uniform(hole.start + 0.05 * span, hole.start + 0.95 * span, a.pullbacks))
    ob = sorted(rng.uniform(hole.start + 0.05 * span, hole.start + 0.95 * span, a.offbottom))
    state, left, deepest, target, speed = "drill", 0, hole.start, 0.0, 0.0
    while d <= hole.end:
        dt_s = a.time_step * (1 + a.jitter * rng.uniform(-1, 1))
        if state == "drill":
            w, n = drill.at(d)
            row = drilling_row(hole, a, rng, d, w, n)
            row["t"] = t
            rows.append(row)
            d += row["rop"] * dt_s / 3600
            deepest = max(deepest, d)
            if ob and d >= ob[0]:
                ob.pop(0)
                state, left = "offbottom", int(rng.integers(1, 6))
            elif pb and d >= pb[0]:
                pb.pop(0)
                state, target = "up", d - rng.uniform(1.0, 6.0)
                speed = rng.uniform(0.5, 1.5)  # ft per row
                deepest = d
        elif state == "offbottom":
            row = off_row(d, "offbottom", rng, a)
            row["t"] = t
            rows.append(row)
            left -= 1
            if left == 0:
                state = "drill"
        else:
            d = d - speed if state == "up" else min(d + speed, deepest)
            row = off_row(d, "pullback", rng, a)
            row["t"] = t
            rows.append(row)
            if state == "up" and d <= target:
                state = "down"
            elif state == "down" and d >= deepest:
                state = "drill"
                d = deepest + 0.01
        t += dt_s
    return rows


def fmt_time(t0, t, how):
    ts = t0 + dt.timedelta(seconds=t)
    if how == "seconds":
        return "%.3f" % t
    if how == "epoch":
        return "%.3f" % ts.timestamp()
    if how == "epoch-ms":
        return "%d" % round(ts.timestamp() * 1000)
    if how == "iso":
        return ts.strftime("%Y-%m-%dT%H:%M:%S.") + "%03dZ" % (ts.microsecond // 1000)
    if how == "iso-space":
        return ts.strftime("%Y-%m-%d %H:%M:%S")
    local = ts.astimezone(dt.timezone(dt.timedelta(hours=1)))
    return local.strftime("%Y-%m-%dT%H:%M:%S") + "+01:00"


def column_names(a):
    u = {"depth": a.depth_unit, "wob": a.wob_unit, "torque": a.torque_unit,
         "rop": a.rop_unit, "rpm": "rpm", "feed": "psi", "prot": "psi"}
    if a.names == "drl":
        names = {s: s for s in u}
        names["time"] = "t"
    elif a.names == "plain":
        names = {"depth": "Depth", "wob": "WOB", "torque": "Torque", "rop": "ROP", "rpm": "RPM",
                 "feed": "Feed", "prot": "Prot", "time": "Time"}
    else:
        hu = lambda s: HEADER_UNIT.get(u[s], u[s])
        names = {"depth": " Bit Depth (%s)" % hu("depth"), "wob": "WOB [%s]" % hu("wob"),
                 "torque": "Surface Torque (%s)" % hu("torque"), "rop": "ROP - avg (%s)" % hu("rop"),
                 "rpm": "Surface RPM (rpm)", "feed": "Pulldown Pressure (psi)",
                 "prot": "Rotary Pressure (psi)", "time": "Time Stamp"}
    return names, u


DRL_UNIT = {"kN*m": "kN*m", "ft/h": "ft/h", "ft/hr": "ft/hr"}


def data_statement(a, truth):
    """A drl data statement that reads the log as the truth describes it."""
    col, cu = truth["columns"], truth["column_units"]
    q = lambda s: '"%s"' % s.strip().replace("\\", "\\\\").replace('"', '\\"')
    fields = ['file: %s' % q(a.out.split("/")[-1])]
    if truth["index"] == "depth":
        fields.append("depth: %s, depth_unit: 1 %s" % (q(col["depth"]), cu["depth"]))
    else:
        fields.append("time: %s" % q(col["time"]))
    if truth["quirks"]["preamble"]:
        fields.append("skip: %d" % truth["quirks"]["preamble"])
    maps = []
    for s in col:
        if s == "time" or (s == "depth" and truth["index"] == "depth"):
            continue
        if s == "depth":
            maps.append("depth: column(%s, scale = 1 %s)" % (q(col[s]), cu[s]))
        else:
            maps.append("%s: column(%s, scale = 1 %s)" % (s, q(col[s]), DRL_UNIT.get(cu[s], cu[s])))
    fields.append("columns: { %s }" % ",\n    ".join(maps))
    if a.drl_extra:
        fields.append(a.drl_extra)
    return "data mwd_log { %s }\n" % ",\n  ".join(fields)


def main(argv):
    a = parse_args(argv)
    rng = np.random.default_rng(a.seed)
    hole = Hole(a, rng)
    rows = depth_rows(a, hole, rng) if a.index == "depth" else time_rows(a, hole, rng)
    if a.index == "depth":
        # time on the bit: each sample's footage at its rate, and a pause off bottom
        t = 0.0
        for i, r in enumerate(rows):
            r["t"] = t
            if r["kind"] == "drill":
                nxt = rows[i + 1]["depth"] if i + 1 < len(rows) else r["depth"] + a.step
                t += max(nxt - r["depth"], 0.01) / r["rop"] * 3600
            else:
                t += rng.uniform(5, 30)
    names, units = column_names(a)
    sigs = ["depth"] + [s for s in ("rop", "wob", "rpm", "torque", "feed", "prot")
                        if s in ("rop", "rpm") or s in a.signals]
    if a.index == "time":
        sigs = ["time"] + sigs
    elif a.timestamp != "none":
        sigs = sigs[:1] + ["time"] + sigs[1:]
    t0 = dt.datetime(2021, 3, 4, 12, 0, 0, tzinfo=dt.timezone.utc) + dt.timedelta(seconds=int(rng.integers(0, 86400)))

    # the cells as written, then the same values read back in canonical units
    cells = {s: [] for s in sigs}
    back = {s: [] for s in sigs if s != "time"}
    missing = {s: 0 for s in sigs}
    n_drill = sum(r["kind"] == "drill" for r in rows)
    miss_rows = set()
    if a.missing > 0:
        cand = [i for i, r in enumerate(rows) if r["kind"] == "drill"][1:-1]
        k = int(round(a.missing * len(cand)))
        picked = sorted(rng.choice(len(cand), size=min(k, len(cand)), replace=False))
        # isolated: a missing cell never beside another row's
        last = -10
        for j in picked:
            if cand[j] - last > 2:
                miss_rows.add(cand[j])
                last = cand[j]
    miss_col = {i: rng.choice([s for s in sigs if s not in ("depth", "time")]) for i in sorted(miss_rows)}
    for i, r in enumerate(rows):
        for s in sigs:
            if s == "time":
                cells[s].append(fmt_time(t0, r["t"], a.timestamp))
                continue
            v = r[s] / SCALES[s][units[s]]
            if a.quantise or s == "depth":
                q = QUANTUM[units[s]] if a.quantise else 1e-6
                v = round(v / q) * q
            if miss_col.get(i) == s:
                cells[s].append("")
                back[s].append(float("nan"))
                missing[s] += 1
                continue
            txt = ("%.6g" if s != "depth" else "%.6f") % v
            cells[s].append(txt.rstrip("0").rstrip(".") if "." in txt and "e" not in txt else txt)
            back[s].append(float(cells[s][-1]) * SCALES[s][units[s]])

    # the counts from what was written: a repeat is a row not below every row before it
    depth = np.array(back["depth"])
    deepest = np.maximum.accumulate(depth)
    repeat = np.concatenate(([False], depth[1:] <= deepest[:-1]))
    kinds = np.array([r["kind"] for r in rows])
    if a.index == "depth" and not np.array_equal(repeat, kinds == "pullback"):
        sys.exit("mwdgen: internal: pull-back rows and repeated depths disagree")
    # by time, a connection holds the depth: the kinds are what counts
    repeat = kinds == "pullback"
    offb = kinds == "offbottom"
    kept = ~repeat & ~offb

    sep = ","
    header = ([""] if a.pandas_index else []) + [names[s] for s in sigs] + [""] * a.blank_columns
    eol = "\r\n" if a.crlf else "\n"
    out = []
    for k in range(a.preamble):
        out.append(["# mwdgen log, seed %d" % a.seed, "Well: GEN-%d" % a.seed, "Units: %s" % a.units,
                    "Rig: rotary blasthole drill"][k % 4] if k < 4 else "# note %d" % k)
    out.append(sep.join('"%s"' % h if ("," in h) else h for h in header))
    for i in range(len(rows)):
        line = ([str(i)] if a.pandas_index else []) + [cells[s][i] for s in sigs] + [""] * a.blank_columns
        out.append(sep.join(line))
    text = eol.join(out) + eol
    stem = a.out[:-4] if a.out.endswith(".csv") else a.out
    with open(a.out, "w", encoding="utf-8-sig" if a.bom else "utf-8", newline="") as f:
        f.write(text)

    sd = SCALES["depth"][a.depth_unit]
    layers = []
    for i, rk in enumerate(hole.rocks):
        top = hole.tops[i]
        base = hole.tops[i + 1] if i + 1 < len(hole.tops) else hole.end
        inl = (depth >= top) & (depth < base) if i + 1 < len(hole.tops) else (depth >= top)
        layers.append(dict(top_ft=top, base_ft=base, top=top / sd, base=base / sd,
                           a1=rk["a1"], a2=rk["a2"], a3=rk["a3"], a6=rk["a6"], a7=rk["a7"],
                           a8=rk["a1"] / 5, a9=rk["a2"], a10=rk["a3"] - 1,
                           n=int(np.sum(inl & kept))))
    stats = {}
    for s in back:
        v = np.array(back[s])[kept]
        v = v[~np.isnan(v)]
        stats[s] = {"min": float(v.min()), "mean": float(v.mean()), "max": float(v.max())}
    canon = {"depth": "ft", "wob": "lbf", "torque": "ft*lbf", "rop": "ft/hr", "rpm": "rpm",
             "feed": "psi", "prot": "psi"}
    truth = {
        "generator": "mwdgen.py", "seed": a.seed, "argv": argv,
        "index": a.index, "units": a.units,
        "columns": {s: names[s] for s in sigs},
        "column_units": {s: units[s] for s in sigs if s != "time"},
        "scale": {s: SCALES[s][units[s]] for s in sigs if s != "time"},
        "canonical_units": {s: canon[s] for s in sigs if s != "time"},
        "timestamp": a.timestamp if "time" in sigs else None,
        "t0": t0.isoformat() if "time" in sigs else None,
        "c0": a.c0, "c1": a.c1, "lbf_per_psi": a.lbf_per_psi, "ftlbf_per_psi": a.ftlbf_per_psi,
        "sigma_ln_rop": a.sigma, "sigma_ln_prot": a.sigma_prot,
        "step": a.step if a.index == "depth" else a.time_step, "jitter": a.jitter,
        "quantised": a.quantise,
        "start_ft": hole.start, "end_ft": hole.end, "min_thick": a.min_thick, "min_thick_ft": a.min_thick * sd,
        "layers": layers,
        "model_off": {"transition": a.transition, "transition_ft": a.transition * sd,
                      "trend": a.trend, "a3_drift": a.a3_drift},
        "quirks": {"bom": a.bom, "crlf": a.crlf, "preamble": a.preamble, "pandas_index": a.pandas_index,
                   "blank_columns": a.blank_columns, "names": a.names},
        "counts": {
            "rows": len(rows),
            "pullback_rows": int(repeat.sum()),          # depth not below the deepest before it
            "pullbacks": a.pullbacks,
            "offbottom_rows": int(offb.sum()),           # new footage, rpm 0 and wob 0
            "connections": a.offbottom,
            "kept_rows": int(kept.sum()),
            # the file's line (from 1, preamble and header counted) of the first repeat
            "first_repeat_line": int(a.preamble + 2 + np.argmax(repeat)) if repeat.any() else None,                # on bottom, new footage
            "drilling_rows": int(n_drill),
            "unnamed_columns": int(a.pandas_index) + a.blank_columns,
            # the columns the data statement of --drl leaves unread: the unnamed
            # ones, and a depth log's timestamps
            "ignored_columns": int(a.pandas_index) + a.blank_columns + int(a.index == "depth" and "time" in sigs),
            "missing_cells": {s: missing[s] for s in sigs if missing[s]},
        },
        "where": "rpm > 10 rpm and wob > 2 klbf" if "wob" in a.signals else "rpm > 10 rpm and feed > 50 psi",
        "stats": stats,
    }
    with open(stem + ".truth.json", "w") as f:
        json.dump(truth, f, indent=1)
        f.write("\n")
    if a.drl:
        with open(a.drl, "w") as f:
            f.write("# the true rocks and strata of %s (mwdgen.py, seed %d)\n" % (a.out.split("/")[-1], a.seed))
            for i, l in enumerate(layers):
                f.write('rock mwd_l%d = rock { name: "layer %d", a1: %r, a2: %r, a3: %r, a6: %r, a7: %r,\n'
                        '  a8: %r, a9: %r, a10: %r }\n'
                        % (i + 1, i + 1, l["a1"], l["a2"], l["a3"], l["a6"], l["a7"],
                           l["a8"], l["a9"], l["a10"]))
            f.write("strata mwd_truth = table { %s }\n"
                    % ", ".join("%r ft: mwd_l%d" % (round(l["top_ft"], 6), i + 1) for i, l in enumerate(layers)))
            f.write(data_statement(a, truth))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
