#!/bin/sh
# drl compare, identify and explain from the command line: the JSON report
# (read back by Python), the .drl written back, --data, a generated log
# read by pandas, and the errors.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

expect_exit explain_example_is_0 0 "$DRL" explain examples/explain-plc-gain-and-slew.drl \
    --out "$T" --json "$T/explain.json"
if "$PY" - "$T/explain.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["statement"] == "explain" and d["name"] == "why"
for ch in ("feed", "rpm", "prot", "rop"):
    c = d["channels"][ch]
    assert set(c) >= {"rmse_before", "rmse_after", "fit_before", "fit_after"}, c
    assert c["rmse_after"] <= 1.2 * c["noise"], (ch, c)
names = sorted((e["name"], e["channel"]) for e in d["effects"])
assert names == [("gain", "rpm"), ("slew_limit", "feed")], names
for e in d["effects"]:
    assert e["delta_bic"] < -10
    if e["name"] == "gain":
        assert abs(e["params"]["g"] - 0.85) < 0.085
    else:
        assert abs(e["params"]["up"] - 400) < 40 and abs(e["params"]["down"] - 300) < 30
assert d["unexplained"] == []
assert "effect(\"gain\", \"rpm\"" in d["model"]
PYEOF
then ok; else bad "the explain JSON report reads back with the effects"; fi
# the generated log is a CSV pandas reads
if "$PY" -c 'import pandas' 2>/dev/null; then
    if "$PY" - "$T/plc-gain-and-slew.csv" <<'PYEOF'
import sys, pandas as pd
d = pd.read_csv(sys.argv[1])
assert list(d.columns) == ["t", "feed_cmd", "rpm_cmd", "depth", "feed", "rpm", "prot", "rop"], d.columns
assert len(d) == 19200 and abs(d["t"].iloc[1] - 0.0025) < 1e-9
PYEOF
    then ok; else bad "pandas reads the generated log"; fi
fi
# the model written back is .drl that checks
sed -n '1,/^# the drill as it really is/p' examples/explain-plc-gain-and-slew.drl >"$T/use.drl"
printf 'use "./why.drl"\nprint why\n' >>"$T/use.drl"
expect_exit written_model_checks_is_0 0 "$DRL" check "$T/use.drl"
# --data: the script's data statement reads another file
cat >"$T/cmp.drl" <<'DRL'
use "thesis"
drill rig = drill { feed: single(lag1(gain = 1, tau = 0.8 s, delay = 0.1 s)),
                    rotary: single(lag1(gain = 1, tau = 1 s, delay = 0.05 s)) }
model declared = model { drill: rig, strata: bench, from: 0.1 ft }
data log { file: "placeholder.csv", time: "t",
           columns: { feed_cmd: "feed_cmd", rpm_cmd: "rpm_cmd", depth: "depth",
                      feed: "feed", rpm: "rpm", prot: "prot", rop: "rop" } }
compare c { model: declared, data: log }
DRL
expect_exit compare_with_data_is_0 0 "$DRL" compare "$T/cmp.drl" --data "$T/plc-gain-and-slew.csv" --json "$T/c.json"
if grep -q "^  rpm " "$T/out" && "$PY" -c "
import json,sys; d=json.load(open('$T/c.json')); assert d['statement']=='compare'; assert d['channels']['rpm']['fit'] < 50, d['channels']['rpm']"; then ok; else bad "compare reports the unexplained rpm gain"; cat "$T/out"; fi
expect_exit compare_missing_data_is_66 66 "$DRL" compare "$T/cmp.drl"
expect_err compare_missing_data_names_it "placeholder.csv': No such file or directory"
expect_exit identify_example_is_0 0 "$DRL" identify examples/identify-d75k-feed.drl --out "$T" --json "$T/i.json"
if [ -s "$T/feed_act.drl" ] && "$PY" -c "
import json; d=json.load(open('$T/i.json')); assert abs(d['up']['tr']/4.394-1) < 0.05 and d['up']['order'] == 1"; then ok; else bad "identify writes the .drl and the JSON"; fi
expect_exit explain_without_explain_is_65 65 "$DRL" explain examples/identify-d75k-feed.drl
expect_err explain_without_explain_says_so "has no explain statement"
# (a missing folder is made, as for --out: a full disk cannot be written)
expect_exit explain_json_unwritable_is_74 74 "$DRL" identify examples/identify-d75k-feed.drl --json /dev/full

echo "cli measure: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
