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
assert t["reference"]["name"] == "'tuned'"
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
