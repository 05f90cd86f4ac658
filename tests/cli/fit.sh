#!/bin/sh
# drl fit from the command line: the layers of a log of known laws
# (tests/golden/ok/inc/fit_layers.py wrote it: tops 200 and 420 ft), the
# JSON report read back, the written strata loaded again by 'use' and run,
# and the errors.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
LOG=$(pwd)/tests/golden/ok/inc/fit_layers.csv

mkdir "$T/o"
cat >"$T/fit.drl" <<DRL
use "thesis"
data log { file: "$LOG", depth: "depth",
           columns: { feed: "feed", rpm: "rpm", rop: "rop", prot: "prot" } }
fit layered { data: log, drill: d75k }
fit by_holdout { data: log, drill: d75k, criterion: "holdout", min_thickness: 20 ft }
DRL
expect_exit fit_is_0 0 "$DRL" fit "$T/fit.drl" --out "$T/o" --json "$T/o/fit.json"
if [ -s "$T/o/layered.drl" ] && [ -s "$T/o/by_holdout.drl" ]; then ok; else bad "fit writes DIR/<fit>.drl"; fi
if grep -q "^  ln ROP rmse: one law 0.3593, layers 0.0975 (-72.9 %); held out " "$T/out"; then ok; else bad "the summary gives the ln-ROP RMSE before and after"; cat "$T/out"; fi
if "$PY" - "$T/o/fit.json" "$T/o/layered.drl" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert [r["name"] for r in d["reports"]] == ["layered", "by_holdout"], d.keys()
f, b = d["reports"]
assert f["statement"] == "fit" and f["criterion"] == "bic" and b["criterion"] == "holdout"
# one law's in-sample figure is the log's, whatever the criterion; its
# held-out one is scored on the layers' held-out samples, so it matches
# where both criteria find the same tops (as here)
assert f["rmse_before"] == b["rmse_before"] and f["holdout_before"] == b["holdout_before"]
assert f["neff"] <= f["usable"] and f["buffer"] > 0 and f["stretch"] > 0
assert f["mode"] == "discover" and f["samples"] == 600 and f["usable"] == 600
tops = [l["top"] for l in f["layers"]]
assert len(tops) == 3 and abs(tops[1] - 200) <= 10 and abs(tops[2] - 420) <= 10, tops
inside = 0  # six 95 % intervals: five at least
for l, a2, a3 in zip(f["layers"], (0.9, 0.7, 1.0), (0.8, 0.8, 0.9)):
    inside += (l["lo"]["a2"] < a2 < l["hi"]["a2"]) + (l["lo"]["a3"] < a3 < l["hi"]["a3"])
    assert abs(l["a"]["a8"] - l["a"]["a1"] / 5) < 1e-12 and l["a"]["a9"] == l["a"]["a2"]
assert inside >= 5, inside
assert f["rmse_after"] < 0.5 * f["rmse_before"]
assert f["holdout_after"] < 1.3 * f["rmse_after"] and f["holdout_before"] > 2 * f["holdout_after"]
assert f["seconds"] > 0 and f["held_out"] > 0
assert f["strata"] == open(sys.argv[2]).read()
assert all(l["bottom"] - l["top"] >= 20 for l in b["layers"])
PYEOF
then ok; else bad "the JSON report reads back with the layers, intervals and figures"; fi

# the strata written is a script's to use: loaded, run across its tops
cat >"$T/o/use.drl" <<'DRL'
use "thesis"
use "./layered.drl"
run r { drill: d75k, strata: layered, from: 415 ft, feed: 1000 psi, rpm: 60 rpm,
        until: depth >= 425 ft }
DRL
expect_exit fitted_strata_runs 0 "$DRL" run "$T/o/use.drl"
if grep -q "^run r: 425.000 ft at " "$T/out"; then ok; else bad "the run crosses the fitted top"; cat "$T/out"; fi

expect_exit check_fit_is_0 0 "$DRL" check "$T/fit.drl"
expect_exit help_is_0 0 "$DRL" fit --help
if grep -q "^usage: drl fit FILE" "$T/out"; then ok; else bad "fit --help gives its usage"; fi
expect_exit bad_option_64 64 "$DRL" fit "$T/fit.drl" --jsn x
expect_err bad_option_suggests "did you mean '--json'"
printf 'use "thesis"\nprint 1\n' >"$T/none.drl"
expect_exit no_fit_65 65 "$DRL" fit "$T/none.drl"
expect_err no_fit_named "has no fit statement"

echo "fit: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
