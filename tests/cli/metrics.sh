#!/bin/sh
# layer_metrics against the run's own CSV log: Python reads the log drl
# writes and recomputes, layer by layer, the loop in control over the
# layer's tail, the overshoot past its set-point, the settling time into
# 2 % and the IAE; they must agree with drl's within the log's sampling
# (and the CSV's printed digits).
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

mkdir "$T/o"
cat >"$T/m.drl" <<'DRL'
use "thesis"
run cl { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,
         from: 0.1 ft, until: depth >= 4.5 ft or time >= 300 s }
for x in layer_metrics(cl) {
  print "M", x.layer, x.mode, x.from / 1 ft, x.start / 1 s, x.overshoot_pct,
        x.iae_rel / 1 s, x.settling
}
for x in layer_metrics(cl.rn, band = 0.05) {
  print "R", x.layer, x.mode, x.overshoot / 1 in/rev,
        x.iae / (1 in/rev * 1 s), x.settling
}
DRL
expect_exit metrics_run_is_0 0 "$DRL" run "$T/m.drl" --out "$T/o"
cp "$T/out" "$T/m.out"
if [ -s "$T/o/cl.csv" ]; then ok; else bad "the run writes its CSV log"; fi
if grep -q "^M 1 prot " "$T/m.out" && grep -q "^M 2 rn " "$T/m.out"; then ok; else
    bad "the loop in control: Prot in Bankston Fork, R/N in Sandy Shale"; cat "$T/m.out"; fi
if "$PY" - "$T/o/cl.csv" "$T/m.out" <<'PYEOF'
import csv, math, sys
rows = [dict((k, float(v)) for k, v in r.items()) for r in csv.DictReader(open(sys.argv[1]))]
out = [l.split() for l in open(sys.argv[2]) if l[:2] in ("M ", "R ")]
RN_SET, PR_SET = 0.5, 2800.0
# bench: 1 ft layers from 0 ft (the run ends just inside the fifth)
layers = {}
for i, r in enumerate(rows):
    layers.setdefault(int(math.floor(r["depth"])), []).append(i)
layers = [v for k, v in sorted(layers.items()) if len(v) >= 2]

def tail_mode(ix):
    t0, t1 = rows[ix[0]]["t"], rows[ix[-1]]["t"]
    frm = t1 - 0.4 * (t1 - t0)
    held = [0.0, 0.0]
    for a, b in zip(ix, ix[1:] + [None]):
        if rows[a]["t"] < frm: continue
        dt = rows[b]["t"] - rows[a]["t"] if b is not None else 0.0
        held[rows[a]["mode"] > 0.5] += dt
    return "prot" if held[1] > held[0] else "rn"

def figures(ix, col, sp, band):
    y = [rows[i][col] for i in ix]
    over = max(0.0, max(y) - sp)
    # the log's sampling: between rows the signal may peak by up to the
    # largest step between two rows (drl reads the envelope)
    slack = max(abs(a - b) for a, b in zip(y, y[1:]))
    out = [k for k, v in enumerate(y) if abs(v - sp) > band * sp]
    if not out: settle = 0.0
    elif out[-1] == len(y) - 1: settle = math.inf
    else: settle = rows[ix[out[-1] + 1]]["t"] - rows[ix[0]]["t"]
    iae = 0.0
    for a in ix:
        if a == 0: continue
        iae += 0.5 * (abs(rows[a - 1][col] - sp) + abs(rows[a][col] - sp)) * \
            (rows[a]["t"] - rows[a - 1]["t"])
    return over, slack, settle, iae

M = [l for l in out if l[0] == "M"]
R = [l for l in out if l[0] == "R"]
assert len(M) == len(layers) == len(R) == 5, (len(M), len(layers), len(R))
digits = {"rn": 5e-6, "prot": 5e-4}   # the CSV's printed digits
for ix, m, r in zip(layers, M, R):
    mode = tail_mode(ix)
    assert m[2] == mode, (m, mode)
    col, sp = (mode, PR_SET if mode == "prot" else RN_SET)
    over, slack, settle, iae = figures(ix, col, sp, 0.02)
    got_over = float(m[5]) / 100 * sp
    pr = 1e-5 * over   # print's 6 digits
    assert over - digits[col] - pr <= got_over <= over + slack + digits[col] + pr, (m, over, slack)
    assert abs(float(m[4]) - rows[ix[0]]["t"]) < 1e-9, m
    assert m[8] == "s", m
    s = float(m[7])
    assert (math.isinf(s) and math.isinf(settle)) or abs(s - settle) < 1e-6, (m, settle)
    got_iae = float(m[6]) * sp
    assert abs(got_iae - iae) <= 1e-4 * iae + digits[col] * (rows[ix[-1]]["t"] - rows[ix[0]]["t"]), (m, iae)
    # R/N throughout, 5 % band
    over, slack, settle, iae = figures(ix, "rn", RN_SET, 0.05)
    pr = 1e-5 * over
    assert over - 5e-6 - pr <= float(r[3]) <= over + slack + 5e-6 + pr, (r, over, slack)
    s = float(r[5])
    assert (math.isinf(s) and math.isinf(settle)) or abs(s - settle) < 1e-6, (r, settle)
    assert abs(float(r[4]) - iae) <= 1e-4 * iae + 5e-6 * (rows[ix[-1]]["t"] - rows[ix[0]]["t"]), (r, iae)
# something to judge: a layer that settles and one that overshoots
assert any(math.isfinite(float(m[7])) and float(m[7]) > 0 for m in M), M
assert any(math.isinf(float(r[5])) for r in R), R   # R/N under Prot control
assert any(float(m[5]) > 1 for m in M), M
PYEOF
then ok; else bad "layer_metrics agrees with Python's figures from the CSV log"; cat "$T/m.out"; fi

echo "cli/metrics: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
