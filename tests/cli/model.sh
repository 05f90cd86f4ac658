#!/bin/sh
# run and tune on a model: a model without effects runs as its drill does
# (the same CSV, byte for byte, with or without the effect engine in the
# loop), one with effects does not; a tune's JSON names its model.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

cat >"$T/m.drl" <<'DRL'
use "thesis"
model declared = model { drill: ph120a, strata: bench, from: 0.1 ft }
# a feed gain of 1 puts the engine in the loop, doing nothing
model unit_gain = model { drill: ph120a, strata: bench, from: 0.1 ft,
                          set: { feed_gain: 1 } }
model slewed = model { drill: ph120a, strata: bench, from: 0.1 ft,
  effects: [effect("slew_limit", "feed", up = 300 psi/s, down = 300 psi/s)] }
run bare { drill: ph120a, strata: bench, from: 0.1 ft, controller: tuned,
           rpm: 130 rpm, until: depth >= 5 ft }
run on_model { model: declared, controller: tuned, rpm: 130 rpm, until: depth >= 5 ft }
run engine_idle { model: unit_gain, controller: tuned, rpm: 130 rpm, until: depth >= 5 ft }
run truth { model: slewed, controller: tuned, rpm: 130 rpm, until: depth >= 5 ft }
run open_bare { drill: ph120a, strata: bench, feed: 1500 psi, rpm: 100 rpm,
                until: time >= 20 s }
run open_model { model: declared, feed: 1500 psi, rpm: 100 rpm, from: 0 ft,
                 until: time >= 20 s }
DRL
mkdir "$T/o"
expect_exit model_runs_are_0 0 "$DRL" run "$T/m.drl" --out "$T/o"
for r in on_model engine_idle; do
    if cmp -s "$T/o/bare.csv" "$T/o/$r.csv"; then ok; else bad "run $r: its CSV is not the drill's"; fi
done
if cmp -s "$T/o/open_bare.csv" "$T/o/open_model.csv"; then ok; else bad "open loop: the model's CSV is not the drill's"; fi
if [ "$(wc -l <"$T/o/bare.csv")" -gt 7000 ]; then ok; else bad "the closed-loop log is too short to say much"; fi
# the effects show: another log
if ! cmp -s "$T/o/bare.csv" "$T/o/truth.csv"; then ok; else bad "a slew-limited truth logs as the drill does"; fi

cat >"$T/t.drl" <<'DRL'
use "thesis"
model slewed = model { drill: ph120a, strata: bench, from: 0.1 ft,
  effects: [effect("slew_limit", "feed", up = 300 psi/s, down = 300 psi/s)] }
tune slow { controller: untuned, vary: { rn_ki: logscale(10 .. 100000) },
            model: slewed, rpm: 130 rpm, until: depth >= 5 ft, evals: 20,
            scorecard: false }
DRL
expect_exit model_tune_is_0 0 "$DRL" tune "$T/t.drl" --json "$T/t.json"
if grep -qx "  on model 'slewed' (slew_limit on feed)" "$T/out"; then ok; else bad "the tune's text names its model"; cat "$T/out"; fi
if "$PY" - "$T/t.json" <<'PYEOF'
import json, sys
t = json.load(open(sys.argv[1]))["tunes"][0]
assert t["models"] == ["slewed"], t["models"]
assert t["scenarios"] == 1
assert "on model 'slewed'" in t["snippet"]
PYEOF
then ok; else bad "the tune's JSON names its model"; fi
echo "cli model: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
