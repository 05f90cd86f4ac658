#!/usr/bin/python3
"""bench_explain - drl explain on about twenty logs of tests/tools/drillgen.py
(seeds the suite tests/cli/explain_gen.sh does not use): in-vocabulary
effects, model errors, combinations, out-of-vocabulary structure, logger
artefacts and clean logs.  Prints a table (case, truth, what explain said,
RMSE/sigma before and after per channel, time) and the score issue 15
asks: the right effect or "model off" named in at least 90 % of the cases
that have one, no effect claimed on a clean or mis-specified log, every
channel's RMSE after within 1.2 of the noise.  Exits 1 when a target is
missed.  Run: bench_explain.py [--drl build/drl] [--out DIR] [--only NAME]"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import drillgen  # noqa: E402

GEN = os.path.join(HERE, "..", "tools", "drillgen.py")
CHANNELS = ("feed", "rpm", "prot", "rop")

# name, generator arguments (seeds from 201: the suite's are 101..)
CASES = [
    ("clean", "--seed 201"),
    ("clean_held", "--seed 202 --hold 40"),
    ("gain_rpm", "--seed 203 --fx gain:rpm:g=0.87"),
    ("offset_feed", "--seed 204 --fx offset:feed:b=40"),
    ("delay_prot", "--seed 205 --fx delay:prot:tau=0.15"),
    ("slew_rpm", "--seed 206 --fx slew_limit:rpm:up=12,down=8"),
    ("asym_feed", "--seed 207 --fx asymmetric_lag:feed:tau_up=0.3,tau_down=0.6"),
    ("deadband_rpm", "--seed 208 --fx deadband:rpm_cmd:width=6"),
    ("droop", "--seed 209 --fx droop:rpm:k=0.002"),
    ("wear", "--seed 210 --fx wear:rop:rate=0.3"),
    ("rock_band", "--seed 211 --fx rock_band:rop:top=0.4,bottom=0.7,factor=1.4"),
    ("cmd_delay_rpm", "--seed 212 --fx command_delay:rpm_cmd:tau=0.25"),
    # the play off-centre where the log starts, not after a rise
    ("backlash_start", "--seed 225 --fx deadband:feed_cmd:width=120 --backlash-start 0.4"),
    ("off_feed_tau", "--seed 213 --off feed_tau=0.88"),
    ("off_rot_tau", "--seed 214 --off rot_tau=1.12"),
    ("off_feed_gain", "--seed 215 --off feed_gain=0.93"),
    ("off_rock", "--seed 216 --rock-factor 0.9"),
    ("off_c0", "--seed 217 --c0 280"),
    ("cmd_delay_gain", "--seed 218 --fx command_delay:feed_cmd:tau=0.2 --fx gain:rpm:g=0.92"),
    ("tau_off_slew", "--seed 219 --off feed_tau=0.9 --fx slew_limit:feed:up=350,down=250"),
    ("oscillation_rpm", "--seed 220 --fx oscillation:rpm:hz=0.45,amp=2"),
    ("spikes_feed", "--seed 221 --fx spikes:feed:count=4,size=30"),
    ("quantised_gain", "--seed 222 --quantise feed=0.5,rpm=0.1,prot=1,rop=0.1 --fx gain:prot:g=1.1"),
    ("rest_offset", "--seed 223 --from-rest --fx offset:rpm:b=3"),
    ("encoder_wear", "--seed 224 --depth-lsb 0.01 --fx wear:rop:rate=0.4"),
]


def said(rep):
    """what explain said, short"""
    out = []
    fs = rep["findings"] if "findings" in rep else [dict(kind="effect", **e) for e in rep.get("effects", [])]
    for f in fs:
        if f.get("kind") == "refit":
            out.append("off: %s %.3g->%.3g" % (f.get("parameter"), f.get("declared", float("nan")),
                                                f.get("fitted", float("nan"))))
        else:
            ps = ",".join("%s=%.3g" % kv for kv in f.get("params", {}).items())
            out.append("%s %s %s" % (f.get("name"), f.get("channel"), ps))
        if f.get("not_identifiable_with"):
            out[-1] += " (or %s)" % drillgen._desc(f["not_identifiable_with"])
    for u in rep.get("unexplained", []):
        if u.get("periodic", u.get("kind") == "periodic"):
            out.append("line %s %.3g Hz" % (u["channel"], u.get("freq", u.get("frequency")) or 0))
        elif u.get("outliers"):
            out.append("%d spikes %s" % (u["outliers"], u["channel"]))
        else:
            out.append("unexpl. %s" % u["channel"])
    return "; ".join(out) or "nothing"


def truth_text(t):
    out = []
    for f in t["expect"]["findings"]:
        if f["kind"] == "refit":
            out.append("off: %s x%.3g" % (f["parameter"], f["fitted"]) if f["parameter"] != "c0"
                       else "off: c0 %g" % f["fitted"])
        else:
            out.append("%s %s %s" % (f["name"], f["channel"], ",".join("%s=%g" % kv for kv in f["params"].items())))
    for u in t["expect"]["unexplained"]:
        out.append("line %s %g Hz" % (u["channel"], u["freq"]) if u["periodic"] else
                   "%d spikes %s" % (u["outliers"], u["channel"]))
    lg = t["logger"]
    art = [a for a, on in (("held %d" % lg["hold"], lg["hold"] > 1), ("quantised", bool(lg["quantise"])),
                           ("enc %g ft" % lg["depth_lsb"], lg["depth_lsb"] > 0), ("from rest", lg["from_rest"]))
           if on]
    return "; ".join(out + art) or "clean"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--drl", default=os.environ.get("DRL", "build/drl"))
    p.add_argument("--out", help="keep the logs, scripts and reports here")
    p.add_argument("--only", help="one case")
    a = p.parse_args()
    d = a.out or tempfile.mkdtemp(prefix="bench_explain.")
    os.makedirs(d, exist_ok=True)
    rows, score = [], {"named": [0, 0], "noclaim": [0, 0], "rmse": [0, 0]}
    total = 0.0
    for name, args in CASES:
        if a.only and name != a.only:
            continue
        csv = os.path.join(d, name + ".csv")
        subprocess.run([sys.executable, GEN, csv, "--drl", os.path.join(d, name + ".drl")] + args.split(),
                       check=True)
        script = os.path.join(d, name + ".x.drl")
        with open(script, "w") as f:
            f.write(open(os.path.join(d, name + ".drl")).read())
            f.write("explain why { model: declared, data: log }\n")
        js = os.path.join(d, name + ".json")
        t0 = time.monotonic()
        r = subprocess.run([a.drl, "explain", script, "--json", js], capture_output=True, text=True)
        el = time.monotonic() - t0
        total += el
        truth = json.load(open(os.path.join(d, name + ".truth.json")))
        if r.returncode:
            rows.append((name, truth_text(truth), "exit %d: %s" % (r.returncode, r.stderr.strip()[:60]), "", "", el))
            for k in score:
                score[k][1] += 1
            continue
        rep = drillgen.report_of(js, "explain")
        res = drillgen.judge(truth, rep)
        named = [ok for n, ok, _ in res if n.startswith(("names ", "periodic line", "says not"))
                 or n.endswith("counted")]
        if named:
            score["named"][1] += 1
            score["named"][0] += all(named)
        if truth["class"] in ("clean", "misspecified"):
            score["noclaim"][1] += 1
            score["noclaim"][0] += all(ok for n, ok, _ in res if n.startswith(("nothing claimed", "no effect claimed")))
        for n, ok, _ in res:
            if "rmse after" in n:  # against the truth's floor: the noise and the logger's artefacts
                score["rmse"][1] += 1
                score["rmse"][0] += ok
        ch = rep.get("channels", {})
        ratio = lambda k: " ".join("%.2f" % (ch[c][k] / truth["floor"][c]) if c in ch else "-" for c in CHANNELS)
        rows.append((name, truth_text(truth), said(rep), ratio("rmse_before"), ratio("rmse_after"), el))
    print("| case | truth | explain said | RMSE/σ before (feed rpm prot rop) | after | time s |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %s | %s | %s | %s | %.2f |" % r)
    pct = lambda k: 100.0 * score[k][0] / score[k][1] if score[k][1] else 100.0
    print("\nnamed: %d of %d (%.0f %%, target 90 %%); no claim on clean or mis-specified: %d of %d; "
          "channels with RMSE after <= 1.2 sigma: %d of %d; explain's time %.1f s"
          % (score["named"][0], score["named"][1], pct("named"), score["noclaim"][0], score["noclaim"][1],
             score["rmse"][0], score["rmse"][1], total))
    met = pct("named") >= 90 and score["noclaim"][0] == score["noclaim"][1] and score["rmse"][0] == score["rmse"][1]
    print("bench_explain: targets %s" % ("met" if met else "MISSED"))
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
