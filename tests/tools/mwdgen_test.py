#!/usr/bin/python3
"""mwdgen_test - the generator's own check: what its truth says it wrote is
what pandas reads back from the log.  Run: mwdgen_test.py SCRATCH_DIR."""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "mwdgen.py")
D = sys.argv[1]
fails = 0
passes = 0


def check(name, cond, detail=""):
    global fails, passes
    if cond:
        passes += 1
    else:
        fails += 1
        print("FAIL: mwdgen %s %s" % (name, detail))


def gen(name, *args):
    out = os.path.join(D, name + ".csv")
    subprocess.run([sys.executable, GEN, out] + list(args), check=True)
    return out, json.load(open(os.path.join(D, name + ".truth.json")))


def read(path, truth):
    q = truth["quirks"]
    raw = open(path, "rb").read()
    check("bom", raw.startswith(b"\xef\xbb\xbf") == q["bom"], path)
    check("crlf", (b"\r\n" in raw) == q["crlf"], path)
    return pd.read_csv(path, skiprows=q["preamble"], encoding="utf-8-sig")


def canon(df, truth, s):
    return df[truth["columns"][s]].to_numpy(float) * truth["scale"][s]


cases = {
    "messy": ["--names", "messy", "--pullbacks", "5", "--offbottom", "6", "--preamble", "3", "--bom",
              "--crlf", "--timestamp", "iso", "--quantise", "--seed", "3"],
    "tf": ["--wob-unit", "tf", "--pullbacks", "2", "--offbottom", "2", "--missing", "0.01", "--step", "0.02"],
    "imperial": ["--units", "imperial", "--signals", "wob,torque,feed,prot", "--timestamp", "epoch-ms",
                 "--transition", "3", "--trend", "0.3", "--a3-drift", "0.2", "--seed", "5"],
    "time": ["--index", "time", "--pullbacks", "3", "--offbottom", "4", "--timestamp", "iso-offset", "--seed", "7"],
    "drl": ["--names", "drl", "--pullbacks", "1", "--length", "200", "--layers", "4", "--seed", "9"],
}
for name, args in cases.items():
    path, t = gen(name, *args)
    df = read(path, t)
    c = t["counts"]
    check(name + " rows", len(df) == c["rows"], "%d vs %d" % (len(df), c["rows"]))
    unnamed = [k for k in df.columns if str(k).startswith("Unnamed:")]
    check(name + " unnamed columns", len(unnamed) == c["unnamed_columns"], str(df.columns.tolist()))
    for s, col in t["columns"].items():
        check(name + " column " + s, col in df.columns, col)
    depth = canon(df, t, "depth")
    rpm = canon(df, t, "rpm")
    force = canon(df, t, "wob") if "wob" in t["columns"] else canon(df, t, "feed") * t["lbf_per_psi"]
    if t["index"] == "depth":
        deepest = np.maximum.accumulate(depth)
        rep = np.concatenate(([False], depth[1:] <= deepest[:-1]))
        check(name + " pull-back rows", rep.sum() == c["pullback_rows"], "%d vs %d" % (rep.sum(), c["pullback_rows"]))
        off = ~rep & (rpm == 0) & (force == 0)
        check(name + " off-bottom rows", off.sum() == c["offbottom_rows"], "%d vs %d" % (off.sum(), c["offbottom_rows"]))
        # the where filter fails on every repeat and off-bottom row, and no other
        # (a missing cell aside: it is neither)
        fails_where = ~((rpm > 10) & (force > 2000))
        miss = df[[t["columns"][s] for s in ("rpm", "wob") if s in t["columns"]]].isna().any(axis=1).to_numpy()
        check(name + " where", np.array_equal(fails_where & ~miss, (rep | off) & ~miss))
        kept = ~rep & ~off
    else:
        ts = pd.to_datetime(df[t["columns"]["time"]], utc=True)
        check(name + " time goes forward", bool((ts.diff().dropna() > pd.Timedelta(0)).all()))
        off = (rpm == 0) & (force == 0) & (np.concatenate(([False], np.diff(depth) == 0)))
        check(name + " off-bottom rows", off.sum() >= c["offbottom_rows"] - c["connections"], str(off.sum()))
        kept = np.ones(len(df), bool)
        kept[:] = (force > 2000)
        check(name + " drilling rows", kept.sum() == c["kept_rows"], "%d vs %d" % (kept.sum(), c["kept_rows"]))
    check(name + " layer counts", sum(l["n"] for l in t["layers"]) == c["kept_rows"])
    for s, st in t["stats"].items():
        v = canon(df, t, s)[kept]
        v = v[~np.isnan(v)]
        check(name + " stats " + s, abs(v.mean() - st["mean"]) <= 1e-9 * max(1, abs(st["mean"])),
              "%g vs %g" % (v.mean(), st["mean"]))
    miss = {s: int(df[t["columns"][s]].isna().sum()) for s in t["columns"] if s != "time"}
    check(name + " missing cells", {s: n for s, n in miss.items() if n} == c["missing_cells"], str(miss))
    tops = [l["top_ft"] for l in t["layers"]]
    check(name + " layers thick enough",
          all(b - a >= t["min_thick_ft"] - 1e-9 for a, b in zip(tops, tops[1:] + [t["end_ft"]])))
    if t["timestamp"] and t["index"] == "depth":
        if t["timestamp"].startswith("epoch"):
            ts = pd.to_datetime(df[t["columns"]["time"]], unit="ms" if t["timestamp"] == "epoch-ms" else "s")
        else:
            ts = pd.to_datetime(df[t["columns"]["time"]], utc=True)
        check(name + " timestamps go forward", bool((ts.diff().dropna() > pd.Timedelta(0)).all()))

# the rop law holds on the kept rows of one layer: fit it by least squares
path, t = gen("law", "--layers", "1", "--sigma", "0.05", "--length", "50", "--min-thick", "10")
df = read(path, t)
r, w, n = canon(df, t, "rop"), canon(df, t, "wob") / t["lbf_per_psi"], canon(df, t, "rpm")
A = np.column_stack([np.ones(len(r)), np.log(w), np.log(n)])
coef = np.linalg.lstsq(A, np.log(r), rcond=None)[0]
L = t["layers"][0]
check("law a2", abs(coef[1] - L["a2"]) < 0.05, "%g vs %g" % (coef[1], L["a2"]))
check("law a3", abs(coef[2] - L["a3"]) < 0.05, "%g vs %g" % (coef[2], L["a3"]))
res = np.log(r) - A @ coef
check("law noise", abs(res.std() / 0.05 - 1) < 0.1, str(res.std()))
# deterministic by seed
a1 = open(gen("s1", "--seed", "11", "--pullbacks", "2")[0], "rb").read()
a2 = open(gen("s2", "--seed", "11", "--pullbacks", "2")[0], "rb").read()
a3 = open(gen("s3", "--seed", "12", "--pullbacks", "2")[0], "rb").read()
check("deterministic", a1 == a2 and a1 != a3)
print("mwdgen: %d passed, %d failed" % (passes, fails))
sys.exit(1 if fails else 0)
