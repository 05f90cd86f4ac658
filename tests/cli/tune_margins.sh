#!/bin/sh
# tune with bounds on the margins of the loop in control at each layer's
# tail (constraints: { ms, pm, gm }), and the control-effort cost term:
# the bound holds in every layer of the result, the same tune without it
# ends beyond it, effort is the feed command's travel, and bad bounds are
# refused where they are written.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

mkdir "$T/o"
# R/N gains over four decades on the bench: the unbounded search ends
# near Ms 1.75 in Anvil Rock at 40 evaluations (seed 1), a fast tune
tune_script() { # NAME CONSTRAINTS COST
    cat >"$T/$1.drl" <<DRL
use "thesis"
tune $1 {
  controller: untuned
  vary: { rn_kp: logscale(10 .. 100000), rn_ki: logscale(10 .. 100000) }
  cost: $3
  window: time 2.09 s .. 3600 s
  $2
  drill: ph120a, strata: bench, rpm: 130 rpm, from: 0.1 ft, until: depth >= 3 ft
  evals: 40, seed: 1, scorecard: false
}
print "margins", $1.ms, $1.pm, $1.gm
DRL
}
tune_script bounded "constraints: { ms: 1.6 }" "{ iae: 1 }"
tune_script free "" "{ iae: 1 }"
expect_exit tune_with_an_ms_bound_is_0 0 "$DRL" tune "$T/bounded.drl" --json "$T/o/bounded.json"
cp "$T/out" "$T/bounded.out"
expect_exit tune_without_it_is_0 0 "$DRL" tune "$T/free.drl" --json "$T/o/free.json"
cp "$T/out" "$T/free.out"
if grep -q "^  Ms  .* (at most 1.6 in every layer, penalty)$" "$T/bounded.out"; then ok; else
    bad "the text report gives the worst Ms, start and tuned, and the bound met"; cat "$T/bounded.out"; fi
if ! grep -q "^  Ms " "$T/free.out"; then ok; else bad "no Ms line without a bound"; fi
if "$PY" - "$T/o/bounded.json" "$T/o/free.json" "$T/bounded.out" "$T/free.out" <<'PYEOF'
import json, sys
b = json.load(open(sys.argv[1]))["tunes"][0]
f = json.load(open(sys.argv[2]))["tunes"][0]
mb, mf = b["margins"], f["margins"]
assert mb["by"] == "penalty" and mb["ms"]["bound"] == 1.6 and mb["ms"]["met"] is True, mb
assert mb["pm"]["bound"] is None and mb["pm"]["met"] is None, mb["pm"]
# every layer of the result: linearised, stable, within the bound; the
# worst is the report's
lay = mb["layers"]
assert [l["layer"] for l in lay] == [1, 2, 3], lay
assert all(l["linearised"] and l["stable"] for l in lay), lay
assert all(l["ms"] <= 1.6 for l in lay), [l["ms"] for l in lay]
assert max(l["ms"] for l in lay) == mb["ms"]["tuned"]
assert min(l["pm"] for l in lay) == mb["pm"]["tuned"]
assert {l["mode"] for l in lay} == {"rn", "prot"}, lay
for l in lay:  # the tail's operating point: the feed up, the speed held
    assert 500 < l["w0"] < 3000 and 100 < l["n0"] < 130, l
# without the bound the same search ends beyond it: the bound moved it
assert mf["ms"]["bound"] is None and mf["ms"]["met"] is None
assert mf["ms"]["tuned"] > 1.6 > mb["ms"]["tuned"], (mf["ms"], mb["ms"])
# the start is the same controller in both: the same margins
assert mf["ms"]["start"] == mb["ms"]["start"]
# the result's value carries the worst margins
for out, m in ((sys.argv[3], mb), (sys.argv[4], mf)):
    line = [l for l in open(out) if l.startswith("margins ")][0].split()
    assert abs(float(line[1]) - m["ms"]["tuned"]) <= 1e-5 * m["ms"]["tuned"], line
    assert abs(float(line[2]) - m["pm"]["tuned"]) <= 1e-5 * m["pm"]["tuned"], line
PYEOF
then ok; else bad "the Ms bound holds in every layer, and without it the result breaks it"; fi

# by: nlopt hands the bound to NLopt (AUGLAG around SBPLX)
tune_script nl "constraints: { ms: 1.6, by: nlopt }" "{ iae: 1 }"
expect_exit tune_with_nlopt_margin_constraints_is_0 0 "$DRL" tune "$T/nl.drl" --json "$T/o/nl.json"
if grep -q "^tune nl: AUGLAG around LN_SBPLX" "$T/out" &&
   grep -q "^  Ms  .* (at most 1.6 in every layer, NLopt constraint)" "$T/out"; then ok; else
    bad "by: nlopt names NLopt's constraint handling"; cat "$T/out"; fi

# effort: the feed command's travel over the logged rows, in strokes of
# the start's command limit (4600 psi): recomputed from the start's own
# run log, and a weight on it buys a quieter result
tune_script calm "" "{ iae: 1, effort: 5 }"
expect_exit tune_with_effort_is_0 0 "$DRL" tune "$T/calm.drl" --json "$T/o/calm.json"
cat >"$T/start.drl" <<'DRL'
use "thesis"
run start { drill: ph120a, strata: bench, controller: untuned, rpm: 130 rpm,
            from: 0.1 ft, until: depth >= 3 ft }
DRL
expect_exit start_run_is_0 0 "$DRL" run "$T/start.drl" --out "$T/o"
if "$PY" - "$T/o/calm.json" "$T/o/free.json" "$T/o/start.csv" <<'PYEOF'
import csv, json, sys
c = json.load(open(sys.argv[1]))["tunes"][0]["cost"]
f = json.load(open(sys.argv[2]))["tunes"][0]["cost"]
u = [float(r["feed_cmd"]) for r in csv.DictReader(open(sys.argv[3]))]
travel = sum(abs(b - a) for a, b in zip(u, u[1:])) / 4600
# the CSV's feed_cmd has 3 decimals: 0.0005 psi a row
tol = 0.0005 * 2 * len(u) / 4600
assert abs(c["before"]["effort"] - travel) <= tol, (c["before"]["effort"], travel)
assert c["before"]["effort"] == f["before"]["effort"]
assert abs(c["after"]["effort_weighted"] - 5 * c["after"]["effort"]) < 1e-9
assert abs(c["after"]["total"] - c["after"]["iae"] - 5 * c["after"]["effort"]) < 1e-9
assert f["after"]["effort_weighted"] == 0
assert c["after"]["effort"] < f["after"]["effort"], (c["after"]["effort"], f["after"]["effort"])
PYEOF
then ok; else bad "effort is the feed command's travel, and its weight lowers it"; fi

# robustness: feed_gain runs every scenario again with the feed actuator's
# gain times each factor; a factor of 1 is the drill as written
tune_script robust "constraints: { ms: 1.6 }, feed_gain: [0.8, 1.25]" "{ iae: 1 }"
expect_exit tune_with_feed_gains_is_0 0 "$DRL" tune "$T/robust.drl" --json "$T/o/robust.json"
cp "$T/out" "$T/robust.out"
tune_script one "constraints: { ms: 1.6 }, feed_gain: 1" "{ iae: 1 }"
expect_exit tune_with_feed_gain_1_is_0 0 "$DRL" tune "$T/one.drl" --json "$T/o/one.json"
if "$PY" - "$T/o/robust.json" "$T/o/one.json" "$T/o/bounded.json" <<'PYEOF'
import json, sys
r, one, b = (json.load(open(a))["tunes"][0] for a in sys.argv[1:4])
assert r["scenarios"] == 2 and one["scenarios"] == 1, (r["scenarios"], one["scenarios"])
assert one["cost"] == b["cost"] and one["params"] == b["params"]
lay = r["margins"]["layers"]
names = sorted({l["scenario"] for l in lay})
assert names == ["training 1 (ph120a feed x0.8, bench, 130 rpm)",
                 "training 2 (ph120a feed x1.25, bench, 130 rpm)"], names
assert all(l["ms"] <= 1.6 for l in lay), [l["ms"] for l in lay]
assert r["margins"]["ms"]["met"] is True
# the same controller, more loop gain: a larger Ms in each R/N layer
lo = {l["layer"]: l for l in lay if l["index"] == 1}
hi = {l["layer"]: l for l in lay if l["index"] == 2}
rn = [k for k in lo if lo[k]["mode"] == "rn" and hi[k]["mode"] == "rn"]
assert rn and all(hi[k]["ms"] > lo[k]["ms"] for k in rn), (lo, hi)
PYEOF
then ok; else bad "feed_gain scenarios: named, bounded, and the hotter actuator has the larger Ms"; fi
# feed_tau: the feed actuator's time constants stretched; the loop
# crosses over above the actuator's corner, where a slower actuator has
# less gain, so the same controller crosses over lower
tune_script slow "constraints: { ms: 1.6 }, feed_tau: [0.8, 1.25]" "{ iae: 1 }"
expect_exit tune_with_feed_taus_is_0 0 "$DRL" tune "$T/slow.drl" --json "$T/o/slow.json"
tune_script both "feed_gain: [0.9, 1.1], feed_tau: [0.8, 1.25]" "{ iae: 1 }"
expect_exit tune_with_gains_and_taus_is_0 0 "$DRL" tune "$T/both.drl" --json "$T/o/both.json"
if "$PY" - "$T/o/slow.json" "$T/o/both.json" <<'PYEOF'
import json, sys
s, b = (json.load(open(a))["tunes"][0] for a in sys.argv[1:3])
assert s["scenarios"] == 2 and b["scenarios"] == 4, (s["scenarios"], b["scenarios"])
lay = s["margins"]["layers"]
names = sorted({l["scenario"] for l in lay})
assert names == ["training 1 (ph120a feed tau x0.8, bench, 130 rpm)",
                 "training 2 (ph120a feed tau x1.25, bench, 130 rpm)"], names
assert all(l["ms"] <= 1.6 for l in lay), [l["ms"] for l in lay]
fast = {l["layer"]: l for l in lay if l["index"] == 1}
slow = {l["layer"]: l for l in lay if l["index"] == 2}
rn = [k for k in fast if fast[k]["mode"] == "rn" and slow[k]["mode"] == "rn"]
assert rn and all(slow[k]["fc"] < fast[k]["fc"] for k in rn), (fast, slow)
bn = sorted({l["scenario"] for l in b["margins"]["layers"]})
assert bn[0] == "training 1 (ph120a feed x0.9, tau x0.8, bench, 130 rpm)", bn
PYEOF
then ok; else bad "feed_tau scenarios: named, bounded, and the slower actuator crosses over lower"; fi
tune_script bad "feed_tau: [1, 0.05]" "{ iae: 1 }"
expect_exit bad_feed_tau 65 "$DRL" tune "$T/bad.drl"
expect_err bad_feed_tau "tune: 'feed_tau': a factor on the feed actuator's time constants, from 0.1 to 10; found 0.05"
tune_script bad "feed_gain: [1, 0]" "{ iae: 1 }"
expect_exit bad_feed_gain 65 "$DRL" tune "$T/bad.drl"
expect_err bad_feed_gain "tune: 'feed_gain': a factor on the feed actuator's gain, above 0 and at most 10; found 0"

# bad bounds, refused where they are written (exit 65)
for case in "ms: 0.9|tune: constraint 'ms': expected a number above 1" \
            "pm: 120|tune: constraint 'pm' (degrees): expected degrees between 0 and 90" \
            "ms: 1.6 psi|tune: constraint 'ms': expected a plain number, found a pressure (psi)" \
            "mss: 1.6|tune: no constraint 'mss' (ms: the peak of |S| at most" \
            "ms: 1.6, by: worst|tune: 'constraints' is penalty"; do
    c=${case%%|*} msg=${case#*|}
    tune_script bad "constraints: { $c }" "{ iae: 1 }"
    expect_exit "bad_constraint_$c" 65 "$DRL" tune "$T/bad.drl"
    expect_err "bad_constraint_$c" "bad.drl:7:"
    expect_err "bad_constraint_$c" "$msg"
done

echo "cli/tune_margins: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
