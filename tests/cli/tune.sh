#!/bin/sh
# drl tune from the command line: the JSON report (read back by Python),
# the .drl snippet used again, repeatable seeds, and the errors.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

# the example with a small budget: report, snippet, JSON
mkdir "$T/o"
expect_exit tune_example_is_0 0 "$DRL" tune examples/tune-7-4.drl --set evals=60 \
    --out "$T/o" --json "$T/o/report.json"
cp "$T/out" "$T/example.out"
if [ -s "$T/o/t74.drl" ]; then ok; else bad "tune writes DIR/t74.drl"; fi
# not a terminal: no progress bar
if [ ! -s "$T/err" ]; then ok; else bad "no progress bar when stderr is not a terminal"; cat "$T/err"; fi
if grep -q "^tune t74: LN_SBPLX, 60 evaluations (60 simulations) in " "$T/example.out"; then ok; else bad "text report names algorithm and evaluations"; fi
if grep -q "^    S17  pass / pass -> pass" "$T/example.out"; then ok; else bad "text report carries the 7.4 scorecard"; fi
if "$PY" - "$T/o/report.json" "$T/o/t74.drl" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert list(d) == ["tunes"] and len(d["tunes"]) == 1, d.keys()
t = d["tunes"][0]
assert t["name"] == "t74" and t["algorithm"] == "LN_SBPLX" and t["seed"] == 1
assert t["evaluations"] == 60 and t["simulations"] == 60, t["evaluations"]
assert t["interrupted"] is False and t["seconds"] > 0
assert set(t["params"]) == {"rn_kp", "rn_ki", "rn_kv", "prot_kp", "prot_ki"}
p = t["params"]["rn_kp"]
assert p["start"] == 4000 and p["lo"] == 10 and p["hi"] == 100000 and p["log"] is True
assert p["lo"] <= p["tuned"] <= p["hi"]
b, a = t["cost"]["before"], t["cost"]["after"]
assert a["total"] < b["total"] and abs(a["iae"] - a["total"]) < 1e-12, (a, b)
for k in ("iae", "ise", "itae", "rn_peak", "prot_over", "time"):
    assert k in a and k + "_weighted" in a
assert t["reference"]["name"] == "tuned", t["reference"]["name"]
assert t["from"] == "untuned", t["from"]
assert t["reference"]["cost"]["total"] > 0
assert [c["id"] for c in t["scorecard"]] == ["S17", "S18", "S19", "S20", "S21", "S22", "E74"]
assert all(isinstance(c["pass"], bool) for c in t["scorecard"])
assert t["limits"]["prot"]["limit"] == 3300 and t["limits"]["feed"]["limit"] == 3000
assert t["snippet"] == open(sys.argv[2]).read()
conv = t["convergence"]  # each new best: evaluation, cost, seconds
assert conv[0][0] == 1 and conv[0][1] == b["total"], conv[0]
assert all(q[0] > p[0] and q[1] < p[1] for p, q in zip(conv, conv[1:]))
assert conv[-1][1] == a["total"], (conv[-1], a["total"])
PYEOF
then ok; else bad "the JSON report reads back with every field"; fi

# limits broken on held-out scenarios are named, with the scenario and the
# amount; a parameter that ends on a bound of its range is flagged
cat >"$T/o/viol.drl" <<'DRL'
use "thesis"
let rocks = [bankston_fork, sandy_shale, anvil_rock, lawson_shale, brereton]
# generated strata: the eighth peaks near 3500 psi whatever the gains
let held = random_strata(rocks, count = 8, seed = 2)
tune tv {
  controller: untuned, reference: tuned
  # the best rn_kp on bench lies above 4500: the search ends on the bound
  vary: { rn_kp: logscale(3000 .. 4500), rn_ki: logscale(10 .. 100000) }
  cost: { iae: 1 }, window: time 2.09 s .. 3600 s
  limits: { prot: 3300 psi, feed: 3000 psi }
  drill: ph120a, strata: bench, rpm: [110 rpm, 130 rpm], from: 0.1 ft,
  until: depth >= 5 ft, held_out: held, evals: 20, seed: 1, scorecard: false
}
# the value's convergence is whole with --json too
assert len(tv.convergence) >= 2
DRL
expect_exit tune_with_violations_is_0 0 "$DRL" tune "$T/o/viol.drl" --out "$T/o" \
    --json "$T/o/viol.json"
cp "$T/out" "$T/viol.out"
if "$PY" - "$T/o/viol.json" "$T/viol.out" >"$T/o/check.drl" <<'PYEOF'
import json, sys
t = json.load(open(sys.argv[1]))["tunes"][0]
text = open(sys.argv[2]).read().splitlines()
v = t["violations"]
assert v, "no violation reported"
for x in v:
    assert x["signal"] == "prot" and x["limit"] == 3300 and x["unit"] == "psi", x
    assert x["value"] > x["limit"] and abs(x["by"] - (x["value"] - 3300)) < 1e-9, x
    assert x["set"] == "held_out" and x["scenario"].startswith("held_out %d (" % x["index"])
    line = ("  limit prot <= 3300 psi violated in scenario %s: %.4g psi (by %.3g psi)"
            % (x["scenario"], x["value"], x["by"]))
    assert line in text, (line, text)
assert t["limits"]["prot"]["peak_held_out"] == max(x["value"] for x in v)
assert t["limits"]["prot"]["met"] is True  # the training set meets it
# a script that reruns the first violating scenario with the tuned
# controller, for the shell to check its peak
x = v[0]
drill, strata, rpm = x["scenario"].split("(")[1].rstrip(")").split(", ")
print('use "thesis"\nuse "./tv.drl"')
print("let rocks = [bankston_fork, sandy_shale, anvil_rock, lawson_shale, brereton]")
print("let held = random_strata(rocks, count = 8, seed = 2)")
print("run r { drill: %s, strata: %s, controller: tv, rpm: %s, from: 0.1 ft, "
      "until: depth >= 5 ft }" % (drill, strata, rpm))
print("assert abs(peak(r.prot) - %r psi) < 0.01 psi" % x["value"])
p = t["params"]
assert p["rn_kp"]["at_bound"] == "upper" and p["rn_kp"]["tuned"] == p["rn_kp"]["hi"], p
assert p["rn_ki"]["at_bound"] is None and p["rn_ki"]["lo"] < p["rn_ki"]["tuned"] < p["rn_ki"]["hi"], p
assert "  rn_kp = %g (at its upper bound %g: widen the range?)" % (
    p["rn_kp"]["tuned"], p["rn_kp"]["hi"]) in text, text
assert not any(l.startswith("  rn_ki = ") for l in text), text
PYEOF
then ok; else bad "the report names each violation and each parameter on a bound"; fi
expect_exit violating_scenario_reruns_to_the_reported_peak 0 "$DRL" run "$T/o/check.drl"
# every string of the JSON report is escaped: a script path with a quote,
# a backslash and a tab reads back as it is
q="$T/o/we\"ird\\na	me.drl"
cp "$T/o/viol.drl" "$q"
expect_exit tune_odd_file_name_is_0 0 "$DRL" tune "$q" --json "$T/o/q.json"
if "$PY" - "$T/o/q.json" "$q" <<'PYEOF'
import json, sys
t = json.load(open(sys.argv[1]))["tunes"][0]
assert t["file"] == sys.argv[2], (t["file"], sys.argv[2])
assert t["reference"]["name"] == "tuned" and t["from"] == "untuned"
PYEOF
then ok; else bad "the JSON report escapes the script's path"; fi

# the snippet is ready to use: the same controller runs the same run
cat >"$T/o/again.drl" <<'DRL'
use "thesis"
use "./t74.drl"
run r { drill: ph120a, strata: bench, controller: t74, rpm: 130 rpm, from: 0.1 ft,
        until: depth >= 5 ft }
DRL
sed '/^print/,$d' examples/tune-7-4.drl >"$T/o/same.drl"
cat >>"$T/o/same.drl" <<'DRL'
run r { drill: ph120a, strata: bench, controller: t74.controller, rpm: 130 rpm,
        from: 0.1 ft, until: depth >= 5 ft }
DRL
expect_exit snippet_runs_is_0 0 "$DRL" run "$T/o/again.drl"
grep '^run r:' "$T/out" >"$T/r1"
expect_exit tuned_value_runs_is_0 0 "$DRL" run "$T/o/same.drl" --set evals=60
grep '^run r:' "$T/out" >"$T/r2"
if [ -s "$T/r1" ] && cmp -s "$T/r1" "$T/r2"; then ok; else bad "the snippet reproduces the tuned controller's run"; cat "$T/r1" "$T/r2"; fi

# the same seed repeats a randomised search exactly, across processes
sed 's/evals: evals, seed: 1/global: "GN_CRS2_LM", global_evals: 30, evals: 10, seed: 5/' \
    examples/tune-7-4.drl >"$T/crs.drl"
grep -q GN_CRS2_LM "$T/crs.drl" || bad "the seeded variant of the example"
for k in 1 2; do
    expect_exit seeded_tune_$k 0 "$DRL" tune "$T/crs.drl" --json "$T/s$k.json"
done
if "$PY" - "$T/s1.json" "$T/s2.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(f))["tunes"][0] for f in sys.argv[1:])
assert a["global"] == "GN_CRS2_LM" and a["evaluations"] == 40
for t in (a, b):  # the wall times differ, nothing else
    t.pop("seconds")
    t["convergence"] = [c[:2] for c in t["convergence"]]
assert a == b
PYEOF
then ok; else bad "the same seed gives the same report"; fi

# errors
printf 'use "thesis"\nprint 1\n' >"$T/none.drl"
expect_exit tune_without_tune_is_65 65 "$DRL" tune "$T/none.drl"
expect_err tune_without_tune_says_so "has no tune statement"
# (a missing folder is made, as for --out: a full disk cannot be written)
expect_exit tune_json_unwritable_is_74 74 "$DRL" tune examples/tune-7-4.drl --set evals=5 --json /dev/full
expect_err tune_json_unwritable_names_it "cannot write the JSON report '/dev/full'"
expect_exit tune_json_without_value_is_64 64 "$DRL" tune examples/tune-7-4.drl --json
expect_exit tune_without_file_is_64 64 "$DRL" tune
expect_exit run_rejects_json_is_64 64 "$DRL" run examples/tune-7-4.drl --json "$T/x.json"
expect_exit check_tune_example_is_0 0 "$DRL" check examples/tune-7-4.drl

echo "cli tune: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
