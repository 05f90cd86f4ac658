#!/usr/bin/python3
"""drillgen_test - the generator's own check: its physics, read back from
the logs it writes with pandas, against the thesis' equations worked by
hand (a lag's 63 % point, the rock laws' values, the depth's integral),
and its effects and artefacts, each against the same log without it.
Run: drillgen_test.py SCRATCH_DIR."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "drillgen.py")
D = sys.argv[1]
DT = 0.0025
fails = passes = 0
QUIET = "feed=0,rpm=0,prot=0,rop=0"


def check(name, cond, detail=""):
    global fails, passes
    if cond:
        passes += 1
    else:
        fails += 1
        print("FAIL: drillgen %s %s" % (name, detail))


def gen(name, *args):
    out = os.path.join(D, name + ".csv")
    subprocess.run([sys.executable, GEN, out] + list(args), check=True)
    t = json.load(open(os.path.join(D, name + ".truth.json")))
    df = pd.read_csv(out, encoding="utf-8-sig")
    return df, t


# --- one feed step, no noise: the lag's delay and 63 % point -------------
# levels pinned: a long first hold, so one step at a known time
df, t = gen("lag", "--seed", "1", "--noise", QUIET, "--duration", "12", "--feed-hold", "6,6.001",
            "--rpm-hold", "20,21", "--feed", "0.9,0.8,0.1")
ts = t["schedule"]["feed_times"][1]
u0, u1 = t["schedule"]["feed_levels"][:2]
f = df["feed"].to_numpy()
tt = df["t"].to_numpy()
check("lag starts at steady state", abs(f[0] - 0.9 * u0) < 1e-6 * u0, "%g vs %g" % (f[0], 0.9 * u0))
moved = tt[np.argmax(np.abs(f - f[0]) > 1e-6)]
check("lag's delay", abs(moved - (ts + 0.1)) <= DT + 1e-9, "moves at %g, step at %g + 0.1" % (moved, ts))
# the move's share done, from 0 to 1 whichever way it goes
m = tt > ts
x = (f[m] - 0.9 * u0) / (0.9 * (u1 - u0))
cross = np.interp(1 - math.exp(-1), x, tt[m])
check("lag's 63 % point is tau after the delay", abs(cross - (ts + 0.1 + 0.8)) < 2e-4,
      "%g vs %g" % (cross, ts + 0.9))
check("lag's gain", abs(f[-1] - 0.9 * u1) < 1e-3 * abs(0.9 * (u1 - u0)), "%g vs %g" % (f[-1], 0.9 * u1))
# the lag solved exactly: y(t) = K u0 + K (u1 - u0)(1 - exp(-(t - ts - delay)/tau))
m = tt > ts + 0.1
want = 0.9 * (u0 + (u1 - u0) * (1 - np.exp(-(tt[m] - ts - 0.1) / 0.8)))
check("lag's step response exact", np.max(np.abs(f[m] - want)) < 1e-3, str(np.max(np.abs(f[m] - want))))

# --- the rock laws and the depth -----------------------------------------
ROCKS = {"bankston_fork": (0.001178, 0.9, 1.085, 5.046, 0.791),
         "sandy_shale": (0.49012, 0.4889, 0.6191, 14.525, 0.664),
         "anvil_rock": (0.029, 0.614, 1.028, 11.756, 0.707)}
df, t = gen("rock", "--seed", "2", "--noise", QUIET, "--duration", "30")
w, n, r, p, d = (df[c].to_numpy() for c in ("feed", "rpm", "rop", "prot", "depth"))
layer = np.where(d < 1, "bankston_fork", np.where(d < 2, "sandy_shale", "anvil_rock"))
check("rock: the log crosses a layer top", (d[0] < 1) and (d[-1] > 1), "%g .. %g" % (d[0], d[-1]))
ok = True
for name, (a1, a2, a3, a6, a7) in ROCKS.items():
    k = layer == name
    if not k.any():
        continue
    ok &= np.allclose(r[k], a1 * w[k] ** a2 * n[k] ** a3, rtol=1e-5)
    ok &= np.allclose(p[k], a6 * w[k] ** a7 + 325 + 1.8443 * n[k], rtol=1e-5)
check("rock laws R = a1 W^a2 N^a3, Prot = a6 W^a7 + 325 + 1.8443 N", ok)
# a hand value: Sandy Shale at 2000 psi and 80 rpm
check("rock law's value", abs(0.49012 * 2000 ** 0.4889 * 80 ** 0.6191 - 303.654) < 0.001)
check("depth is the integral of rop", abs((d[-1] - d[0]) - r[:-1].sum() * DT / 3600) < 1e-5,
      "%g vs %g" % (d[-1] - d[0], r[:-1].sum() * DT / 3600))
check("depth starts at --from", abs(d[0] - 0.1) < 1e-9)

# --- noise: the same log with and without it ----------------------------
dn, _ = gen("noisy", "--seed", "2", "--duration", "30")
for c, s in (("feed", 7.5), ("rpm", 0.25), ("prot", 8.0), ("rop", 1.5)):
    e = dn[c].to_numpy() - df[c].to_numpy()
    check("noise on " + c, abs(e.std() / s - 1) < 0.03 and abs(e.mean()) < 0.05 * s, "%g vs %g" % (e.std(), s))
check("commands carry no noise", np.array_equal(dn["feed_cmd"], df["feed_cmd"]))

# --- effects, each against the log without it ----------------------------
def against(name, fx, *more):
    e, t = gen(name, "--seed", "2", "--noise", QUIET, "--duration", "30", "--fx", fx, *more)
    return e, t


e, _ = against("cdelay", "command_delay:feed_cmd:tau=0.3")
k = 120  # 0.3 s
check("command delay moves feed late", np.max(np.abs(e["feed"].to_numpy()[k:] - df["feed"].to_numpy()[:-k])) < 1e-3)
# Pdist = Prot - c0 - c1 N, through W: late too, within the first layer
# (the depth is not)
one = df["depth"].to_numpy()[:-k] < 0.99
pd_e = (e["prot"] - 1.8443 * e["rpm"]).to_numpy()
pd_d = (df["prot"] - 1.8443 * df["rpm"]).to_numpy()
check("command delay moves Pdist late", one.sum() > 1000 and np.max(np.abs(pd_e[k:][one] - pd_d[:-k][one])) < 1e-2)
check("command delay keeps the logged command", np.array_equal(e["feed_cmd"], df["feed_cmd"]))
e, _ = against("sdelay", "delay:prot:tau=0.2")
check("sensor delay moves one reading", np.max(np.abs(e["prot"].to_numpy()[80:] - df["prot"].to_numpy()[:-80])) < 1e-3
      and np.array_equal(e["feed"], df["feed"]))
e, _ = against("sgain", "gain:rpm:g=0.85")
check("sensor gain on rpm", np.allclose(e["rpm"], 0.85 * df["rpm"], rtol=1e-6) and np.array_equal(e["rop"], df["rop"]))
e, _ = against("soff", "offset:prot:b=60")
check("sensor offset on prot", np.allclose(e["prot"], df["prot"] + 60, rtol=1e-6))
e, _ = against("slew", "slew_limit:feed:up=300,down=200")
rate = np.diff(e["feed"].to_numpy()) / DT
check("slew limit's rates", rate.max() <= 300 * 1.0001 and rate.min() >= -200 * 1.0001 and rate.max() > 290,
      "%g %g" % (rate.max(), rate.min()))
e, _ = against("droop", "droop:rpm:k=0.003")
check("droop: N = n_act - k Prot", np.allclose(e["rpm"], df["rpm"] - 0.003 * e["prot"], rtol=1e-5))
e, _ = against("band", "rock_band:rop:top=0.3,bottom=0.5,factor=1.5")
dd = e["depth"].to_numpy()
inb = (dd >= 0.3) & (dd < 0.5)
check("rock band's factor", inb.any() and abs(np.median(e["rop"].to_numpy()[inb] /
      (0.001178 * e["feed"].to_numpy()[inb] ** 0.9 * e["rpm"].to_numpy()[inb] ** 1.085)) - 1.5) < 1e-4)
e, _ = against("wear", "wear:rop:rate=0.5")
dd = e["depth"].to_numpy()
base = 0.001178 * e["feed"].to_numpy() ** 0.9 * e["rpm"].to_numpy() ** 1.085
sel = dd < 1
check("wear: R falls as exp(-rate footage)", np.allclose(e["rop"].to_numpy()[sel], base[sel] * np.exp(-0.5 * (dd[sel] - 0.1)), rtol=1e-5))
e, _ = against("osc", "oscillation:feed:hz=1.3,amp=40")
x = e["feed"].to_numpy() - df["feed"].to_numpy()
spec = np.abs(np.fft.rfft(x))
fr = np.fft.rfftfreq(len(x), DT)
check("oscillation's line", abs(fr[np.argmax(spec[1:]) + 1] - 1.3) < 0.05 and abs(x.std() * math.sqrt(2) - 40) < 2)
e, t = against("spk", "spikes:prot:count=6,size=20", "--noise", "feed=0,rpm=0,prot=1,rop=0")
big = np.abs(e["prot"].to_numpy() - df["prot"].to_numpy()) > 10
check("spikes: count and times", big.sum() == 6 and np.allclose(e["t"].to_numpy()[big], t["spikes_at"]["prot"]))
# deadband after a rise: the play taken up from below, the output K (u - w/2)
e, t = gen("db", "--seed", "2", "--noise", QUIET, "--duration", "30", "--fx", "deadband:feed_cmd:width=150",
           "--prelude", "16", "--prelude-feed", "500", "--feed", "1,0.8,0.1")
u0 = t["schedule"]["feed_levels"][0]
check("deadband after a rise starts at the play's top", abs(e["feed"].iloc[0] - (u0 - 75)) < 0.5,
      "%g vs %g" % (e["feed"].iloc[0], u0 - 75))
check("prelude: the log's time starts at 0", e["t"].iloc[0] == 0 and len(e) == 12000)

# --- logger artefacts ---------------------------------------------------
e, t = gen("held", "--seed", "2", "--duration", "30", "--hold", "40", "--quantise", "feed=0.5,prot=1")
fv = e["feed"].to_numpy()
runs = np.diff(np.flatnonzero(np.diff(fv) != 0))
check("held: a reading every 40 rows", np.median(runs) == 40, str(np.median(runs)))
check("quantised to 0.5 psi", np.allclose(fv * 2, np.round(fv * 2)))
check("held noise is the reading's", abs((fv - df["feed"].to_numpy())[::40].std() / 7.5 - 1) < 0.1)
e, _ = gen("enc", "--seed", "2", "--duration", "30", "--depth-lsb", "0.01")
check("depth encoder on 0.01 ft", np.allclose(e["depth"] * 100, np.round(e["depth"] * 100)) and e["depth"].nunique() > 20)
e, _ = gen("rest", "--seed", "2", "--noise", QUIET, "--duration", "30", "--from-rest")
check("from rest: outputs start at 0", e["feed"].iloc[0] == 0 and e["rpm"].iloc[0] == 0 and e["rop"].iloc[0] == 0
      and e["feed"].iloc[-1] > 500)
# CSV quirks: what pandas reads is the plain log's
path = os.path.join(D, "messy.csv")
subprocess.run([sys.executable, GEN, path, "--seed", "2", "--duration", "30", "--noise", QUIET, "--names", "messy",
                "--crlf", "--bom", "--extra", "--t0", "1000"], check=True)
raw = open(path, "rb").read()
check("bom and crlf", raw.startswith(b"\xef\xbb\xbf") and b"\r\n" in raw)
mq = pd.read_csv(path, encoding="utf-8-sig")
check("messy: rop in m/h", np.allclose(mq["ROP (m/h)"] / 0.3048, df["rop"], rtol=1e-5))
check("messy: time offset", abs(mq["Time (s)"].iloc[0] - 1000) < 1e-9)
check("messy: an unnamed index column", str(mq.columns[0]).startswith("Unnamed"))

# --- truth: what explain should say --------------------------------------
_, t = gen("exp", "--seed", "2", "--off", "feed_tau=0.9", "--fx", "gain:rpm:g=0.9")
fnd = t["expect"]["findings"]
check("truth: a refit of feed_tau by 1/0.9", any(f["kind"] == "refit" and f["parameter"] == "feed_tau" and
      abs(f["fitted"] - 1 / 0.9) < 1e-12 for f in fnd))
check("truth: the declared tau", abs(t["declared"]["feed"]["tau"] - 0.72) < 1e-12)
_, t = gen("cl", "--seed", "2")
check("truth: a clean log expects nothing", t["class"] == "clean" and not t["expect"]["findings"])

# --- the judge: a report as issue 15's JSON contract writes it passes, the
# failures the issue names fail
sys.path.insert(0, HERE)
import drillgen  # noqa: E402
_, t = gen("jt", "--seed", "2", "--off", "feed_tau=0.9")
fl = t["floor"]
chans = {c: {"rmse_after": fl[c] * 1.01, "noise": t["noise"][c], "held": False, "rows_per_reading": 1,
             "lsb": 0, "neff_ratio": 1} for c in fl}
good = {"findings": [{"kind": "refit", "parameter": "feed_tau", "declared": 1, "fitted": 1.112,
                      "lo": 1.105, "hi": 1.118, "delta_bic": -900, "tau_declared": 0.72, "tau_fitted": 0.8}],
        "effects": [], "channels": chans, "unexplained": [],
        "parameters": [{"name": "feed_tau", "value": 1.112, "lo": 1.105, "hi": 1.118}], "correlations": [[1.0]]}
res = drillgen.judge(t, good)
check("judge passes a report that meets the contract", all(ok for _, ok, _ in res), str([r for r in res if not r[1]]))
bad = json.loads(json.dumps(good))
bad["findings"] = [{"kind": "effect", "name": "asymmetric_lag", "channel": "feed",
                    "params": {"tau_up": 0.04, "tau_down": 0.04}, "lo": {}, "hi": {}, "delta_bic": -9e4}]
bad["channels"]["feed"]["rmse_after"] = 1.86 * fl["feed"]
bad["unexplained"] = [{"channel": "rop", "periodic": True, "freq": 0.0977, "p": 0.2}]
res = {n: ok for n, ok, _ in drillgen.judge(t, bad)}
check("judge fails the issue's tau-short report",
      not res["names model off: feed_tau"] and not res["no effect claimed on a mis-specified log"]
      and not res["feed rmse after <= 1.2 x the noise"] and not res["no false periodic line"], str(res))
old = {"effects": [], "channels": chans, "unexplained": []}
res = drillgen.judge(t, old)
check("judge fails a report without the contract's fields", any("(no field" in d for _, ok, d in res if not ok))

# deterministic by seed
a1 = open(os.path.join(D, "noisy.csv"), "rb").read()
gen("noisy2", "--seed", "2", "--duration", "30")
a2 = open(os.path.join(D, "noisy2.csv"), "rb").read()
gen("noisy3", "--seed", "3", "--duration", "30")
a3 = open(os.path.join(D, "noisy3.csv"), "rb").read()
check("deterministic", a1 == a2 and a1 != a3)
print("drillgen: %d passed, %d failed" % (passes, fails))
sys.exit(1 if fails else 0)
