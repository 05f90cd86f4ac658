#!/bin/sh
# Real field logs end to end, on MWD logs written by tests/tools/mwdgen.py
# (its own drill in a layered hole, nothing of drl's code): the units a
# log is written in, the reader's quirks counted against the generator's
# truth, compare by depth on the true strata, fit finding the layers and
# the coefficients, explain after fit.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
GEN=tests/tools/mwdgen.py

# gen NAME ARGS...: $T/NAME.csv, its truth and $T/NAME.drl (the true rocks,
# strata mwd_truth and data mwd_log)
gen() {
    gn=$1
    shift
    "$PY" "$GEN" "$T/$gn.csv" --drl "$T/$gn.drl" "$@" || bad "mwdgen $gn $*"
}
# script NAME BODY: $T/NAME.x.drl, the log's drl with BODY after it
script() {
    { echo 'use "thesis"'; cat "$T/$1.drl"; printf '%s\n' "$2"; } >"$T/$1.x.drl"
}
# val KEY: the figure printed on the line 'KEY value' of the last output
val() { awk -v k="$1" '$1 == k { print $2; exit }' "$T/out"; }
# truth NAME EXPR: a figure of NAME's truth (t is the truth's JSON)
truth() { "$PY" -c "import json; t = json.load(open('$T/$1.truth.json')); print($2)"; }
# near A B TOL: |A - B| <= TOL
near() { "$PY" -c "import sys; sys.exit(0 if abs(float('$1') - float('$2')) <= float('$3') else 1)" 2>/dev/null; }

# --- the generator itself ------------------------------------------------
expect_exit mwdgen_help_is_0 0 "$PY" "$GEN" --help
mkdir -p "$T/self"
if "$PY" tests/tools/mwdgen_test.py "$T/self" >"$T/self.out" 2>&1; then ok; else
    bad "mwdgen's truth matches what pandas reads back"; cat "$T/self.out"; fi

# --- units: drl's factors are the generator's (both exact, kept apart) ---
"$PY" -c "
import sys; sys.path.insert(0, 'tests/tools'); import mwdgen
for s, us in mwdgen.SCALES.items():
    canon = {'depth': 'ft', 'wob': 'lbf', 'torque': 'ft*lbf', 'rop': 'ft/hr', 'rpm': 'rpm', 'feed': 'psi', 'prot': 'psi'}[s]
    for u, f in us.items():
        print('print \"%s\", 1 %s / 1 %s, %r' % (u, u, canon, f))
" >"$T/factors.drl"
expect_exit unit_factors_run 0 "$DRL" run "$T/factors.drl"
if awk '{ r = $2 / $3; if (r < 0.999999 || r > 1.000001) { print "FAIL: 1 " $1 " is " $2 " in drl, " $3 " in mwdgen"; bad = 1 } }
        END { exit bad }' "$T/out" && [ "$(wc -l <"$T/out")" -ge 12 ]; then ok; else bad "unit factors"; cat "$T/out" "$T/err"; fi

# --- units: one hole logged in kN, tf and klbf, kN*m, m/h, and imperial --
# compare on the true strata gives the truth's noise whatever the units; a
# unit read wrong would move ln R by a2 ln(scale ratio), several sigma.
# The rows fall on the grid (no jitter; the step rounded in the log's own
# unit, so it does not drift off them): the noise is the truth's
M='model m = model { drill: ph120a, strata: mwd_truth }
compare c { model: m, data: mwd_log }
print "RMSE_LN", c.rop.rmse_ln
print "PROT_RMSE", c.prot.rmse / 1 psi'
prev=
for u in kN tf klbf; do
    gen "u_$u" --seed 21 --wob-unit "$u" --quantise --jitter 0
    script "u_$u" "$M"
    expect_exit "compare_in_$u" 0 "$DRL" run "$T/u_$u.x.drl"
    r=$(val RMSE_LN)
    if near "${r:-9}" 0.1 0.008; then ok; else bad "ln-ROP RMSE with WOB in $u: $r, truth 0.1"; cat "$T/out"; fi
    [ -n "$prev" ] && { if near "$r" "$prev" 0.002; then ok; else bad "kN, tf, klbf disagree: $prev, $r"; fi; }
    # the depth in m read as ft: the span compare names is the truth's, within a step
    span=$(sed -n 's/^compare c: .* by depth, [0-9.]* to \([0-9.]*\) ft.*/\1/p' "$T/out")
    if near "${span:-0}" "$(truth "u_$u" "t['stats']['depth']['max']")" 0.17; then ok; else
        bad "compare's depth span ends at $span ft, truth $(truth "u_$u" "t['stats']['depth']['max']") ft"; fi
    prev=$r
    # Prot from torque in kN*m: the truth's 2 % of about 2500 psi
    p=$(val PROT_RMSE)
    if near "${p:-999}" 50 25; then ok; else bad "Prot RMSE from kN*m torque with WOB in $u: $p psi"; fi
done
gen u_imp --seed 21 --units imperial --jitter 0
script u_imp "$M"
expect_exit compare_imperial 0 "$DRL" run "$T/u_imp.x.drl"
if near "$(val RMSE_LN)" 0.1 0.008; then ok; else bad "ln-ROP RMSE, imperial: $(val RMSE_LN)"; cat "$T/out"; fi
# the same log with its WOB taken as klbf when it is kN: far off
sed 's/scale = 1 kN)/scale = 1 klbf)/' "$T/u_kN.x.drl" >"$T/u_wrong.x.drl"
expect_exit compare_wrong_unit 0 "$DRL" run "$T/u_wrong.x.drl"
if "$PY" -c "import sys; sys.exit(0 if float('$(val RMSE_LN)') > 0.3 else 1)"; then ok; else
    bad "WOB read in the wrong unit still fits: $(val RMSE_LN)"; fi

# --- the reader's quirks, counted against the truth ----------------------
gen q --seed 4 --names messy --bom --crlf --preamble 3 --timestamp iso \
    --pullbacks 5 --offbottom 6 --quantise --drl-extra 'where: rpm > 10 rpm and wob > 2 klbf'
script q 'print "ROWS", mwd_log.rows
print "REPEAT", mwd_log.dropped_repeat
print "WHERE", mwd_log.dropped_where
print "IGNORED", mwd_log.ignored_columns'
expect_exit messy_log_reads 0 "$DRL" run "$T/q.x.drl"
for k in "ROWS t['counts']['rows']" "REPEAT t['counts']['pullback_rows']" \
         "WHERE t['counts']['offbottom_rows']" "IGNORED t['counts']['ignored_columns']"; do
    key=${k%% *}
    want=$(truth q "${k#* }")
    got=$(val "$key")
    if [ "$got" = "$want" ]; then ok; else bad "messy log: $key $got, truth $want"; cat "$T/out"; fi
done
# repeats: "error" stops at the first repeated depth, by its line
sed 's/where: rpm/repeats: "error", where: rpm/' "$T/q.x.drl" >"$T/q_err.x.drl"
expect_exit repeats_error_is_65 65 "$DRL" run "$T/q_err.x.drl"
expect_err repeats_error_names_the_line "q.csv:$(truth q "t['counts']['first_repeat_line']"):"

# a time log with ISO timestamps and jittered steps: the median step
gen ts --seed 6 --index time --time-step 5 --jitter 0.2 --timestamp iso-offset --length 30 --layers 2 --min-thick 8
script ts 'print "STEP", mwd_log.step / 1 s'
expect_exit iso_time_log_reads 0 "$DRL" run "$T/ts.x.drl"
if near "$(val STEP)" 5 0.25; then ok; else bad "jittered ISO log: step $(val STEP), truth 5 s"; cat "$T/out" "$T/err"; fi
gen te --seed 6 --index time --time-step 5 --timestamp epoch-ms --length 30 --layers 2 --min-thick 8 \
    --drl-extra 'time_unit: 1 ms'
script te 'print "STEP", mwd_log.step / 1 s'
expect_exit epoch_ms_log_reads 0 "$DRL" run "$T/te.x.drl"
if near "$(val STEP)" 5 0.25; then ok; else bad "epoch-ms log: step $(val STEP), truth 5 s"; cat "$T/out" "$T/err"; fi

# missing cells: counted, and bridged
gen m --seed 3 --missing 0.01
script m 'print "ok"'
expect_exit missing_cells_read 0 "$DRL" run "$T/m.x.drl"
if grep -q " $(truth m "sum(t['counts']['missing_cells'].values())") cells missing" "$T/out"; then ok; else
    bad "missing cells: truth $(truth m "t['counts']['missing_cells']")"; cat "$T/out"; fi

# load_log of a depth-indexed drl-named log, BOM and CRLF: by depth (rows
# without jitter: the grid is the rows, so the mean is the rows' mean)
gen ll --seed 8 --names drl --bom --crlf --length 100 --layers 3 --jitter 0
printf 'let r = load_log("ll.csv")\nprint "ROP", mean(r.rop, depth 0 ft .. 400 ft) / 1 ft/hr\n' >"$T/ll.x.drl"
expect_exit load_log_depth_log 0 "$DRL" run "$T/ll.x.drl"
if near "$(val ROP)" "$(truth ll "t['stats']['rop']['mean']")" 0.01; then ok; else
    bad "load_log's mean rop $(val ROP), truth $(truth ll "t['stats']['rop']['mean']")"; cat "$T/out" "$T/err"; fi

# --- compare by depth: the true strata against a wrong rock --------------
# jittered rows interpolated onto the grid average their neighbours' noise:
# sqrt(E[w^2 + (1-w)^2]) = 0.82 of it for w uniform, so 0.7 to 1.05 sigma
gen d --seed 5 --names messy --pullbacks 3 --offbottom 4 --sigma 0.12 \
    --drl-extra 'where: rpm > 10 rpm and wob > 2 klbf'
script d "$M"
expect_exit depth_compare_true_strata 0 "$DRL" run "$T/d.x.drl"
rt=$(val RMSE_LN)
if near "${rt:-9}" 0.105 0.021; then ok; else bad "compare on the true strata: rmse_ln $rt, truth 0.12"; cat "$T/out" "$T/err"; fi
script d "$(echo "$M" | sed 's/strata: mwd_truth/strata: layers(1000 ft, [mwd_l1])/')"
expect_exit depth_compare_one_rock 0 "$DRL" run "$T/d.x.drl"
if "$PY" -c "import sys; sys.exit(0 if float('$(val RMSE_LN)') > 3 * float('$rt') else 1)"; then ok; else
    bad "compare with one rock for all: $(val RMSE_LN), true strata $rt"; fi

# a time log (ISO stamps, the depth held at connections, pull-backs) by depth
gen tl --seed 12 --index time --pullbacks 3 --offbottom 4 --timestamp iso --length 40 --layers 3 --min-thick 8 \
    --drl-extra 'where: rpm > 10 rpm and wob > 2 klbf'
script tl "$(echo "$M" | sed 's/data: mwd_log }/data: mwd_log, domain: "depth" }/')
fit f { data: mwd_log, drill: ph120a, min_thickness: 8 m, criterion: \"bic\" }"
expect_exit time_log_by_depth 0 "$DRL" fit "$T/tl.x.drl" --json "$T/tl.fit.json"
if near "$(val RMSE_LN)" 0.09 0.016; then ok; else bad "compare by depth on a time log: $(val RMSE_LN)"; cat "$T/out"; fi
"$PY" - "$T/tl.truth.json" "$T/tl.fit.json" <<'PYEOF' && ok || bad "fit by depth on a time log: tops"
import json, sys
t = json.load(open(sys.argv[1]))
f = json.load(open(sys.argv[2]))
f = [r for r in f.get("reports", [f]) if r["statement"] == "fit"][0]
tt, ft = [l["top_ft"] for l in t["layers"]], [l["top"] for l in f["layers"]]
assert len(ft) == len(tt) and all(abs(a - b) <= t["min_thick_ft"] for a, b in zip(ft, tt)), (ft, tt)
PYEOF

# --- fit: tops within min_thickness, coefficients within intervals -------
# over four seeds.  The intervals are 95 % for independent errors; the
# interpolation onto the grid makes neighbours' errors alike, so they are
# narrower than 95 % would be (193 of 200 hold the truth here at fit's
# e376b85, 176 of 200 before it widened them): at least 80 %, and none off
# by more than 3 half-widths
fitcheck() { # NAME: $T/NAME.fit.json against the truth
    "$PY" - "$T/$1.truth.json" "$T/$1.fit.json" "$2" <<'PYEOF'
import json, sys
t = json.load(open(sys.argv[1]))
f = json.load(open(sys.argv[2]))
f = f["reports"][0] if "reports" in f else f
slack = float(sys.argv[3]) if sys.argv[3] else 0.0
layers = f["layers"]
tt = [l["top_ft"] for l in t["layers"]]
ft = [l["top"] for l in layers]
if slack:
    # off the model, a trend may split a layer: every true top is near a found one
    ok = len(ft) <= 4 * len(tt) and all(min(abs(a - b) for a in ft) <= t["min_thick_ft"] + slack for b in tt)
else:
    ok = len(ft) == len(tt) and all(abs(a - b) <= t["min_thick_ft"] for a, b in zip(ft, tt))
import math
cov = tot = 0
far = []
if ok and not slack:
    for lf, lt in zip(layers, t["layers"]):
        for k in ("a1", "a2", "a3", "a6", "a7"):
            lo, hi, a, v = lf["lo"][k], lf["hi"][k], lf["a"][k], lt[k]
            tot += 1
            cov += lo <= v <= hi
            # how many half-widths off (a1, a6 in logs, where they are fitted)
            g = math.log if k in ("a1", "a6") else (lambda x: x)
            off = abs(g(a) - g(v)) / ((g(hi) - g(lo)) / 2)
            if off > 3:
                far.append("%s %.4g, true %.4g: %.1f half-widths" % (k, a, v, off))
if far:
    print("FAR", far)
print("TOPS", "ok" if ok else "bad", len(ft), len(tt), ["%.1f/%.1f" % p for p in zip(ft, tt)])
print("COVER", cov, tot)
print("RMSE", f["rmse_before"], f["rmse_after"], f.get("holdout_before"), f.get("holdout_after"))
PYEOF
}
F='fit f { data: mwd_log, drill: ph120a, min_thickness: MIN }'
cover=0
total=0
for s in 31 32 33 34; do
    gen "f$s" --seed "$s" --names messy --pullbacks 2 --offbottom 3 --layers 5 \
        --drl-extra 'where: rpm > 10 rpm and wob > 2 klbf'
    mt=$(truth "f$s" "t['min_thick_ft']")
    script "f$s" "$(echo "$F" | sed "s/MIN/$mt ft/")"
    expect_exit "fit_seed_$s" 0 "$DRL" fit "$T/f$s.x.drl" --json "$T/f$s.fit.json" --out "$T/f$s.out"
    fitcheck "f$s" "" >"$T/fc" 2>&1 || cat "$T/fc"
    if grep -q "^TOPS ok" "$T/fc"; then ok; else bad "fit seed $s: tops"; cat "$T/fc"; fi
    if grep -q "^FAR" "$T/fc"; then bad "fit seed $s: a coefficient far outside its interval"; grep "^FAR" "$T/fc"; else ok; fi
    set -- $(grep '^COVER' "$T/fc")
    cover=$((cover + ${2:-0}))
    total=$((total + ${3:-0}))
    set -- $(grep '^RMSE' "$T/fc")
    # after: the noise (0.1, 0.07 to 0.105 on the grid); before: one law
    # for five rocks, far more
    if near "${3:-9}" 0.0875 0.0175 && "$PY" -c "import sys; sys.exit(0 if $2 > 1.5 * $3 else 1)"; then ok; else
        bad "fit seed $s: ln-ROP RMSE before $2, after $3"; fi
    # held out, the layers beat one law too, and agree with their own
    # in-sample error: laws that generalise
    if "$PY" -c "import sys; sys.exit(0 if $5 < 0.6 * $4 and $5 < 1.25 * $3 else 1)" 2>/dev/null; then ok; else
        bad "fit seed $s: held out before $4, after $5 (in sample $3)"; fi
    # on the declared true strata: the laws alone
    script "f$s" 'fit g { data: mwd_log, drill: ph120a, strata: mwd_truth }'
    expect_exit "fit_declared_seed_$s" 0 "$DRL" fit "$T/f$s.x.drl" --json "$T/g$s.fit.json"
    cp "$T/g$s.fit.json" "$T/f$s.fit.json"
    fitcheck "f$s" "" >"$T/fc" 2>&1 || cat "$T/fc"
    if grep -q "^TOPS ok" "$T/fc"; then ok; else bad "declared fit seed $s: tops"; cat "$T/fc"; fi
    set -- $(grep '^COVER' "$T/fc")
    cover=$((cover + ${2:-0}))
    total=$((total + ${3:-0}))
done
if [ "$total" -gt 0 ] && [ $((cover * 100)) -ge $((total * 80)) ]; then ok; else
    bad "fit: the intervals hold $cover of $total true coefficients"; fi
# the strata written by --out is drl that a model uses
printf 'use "thesis"\nuse "./f.drl"\nmodel m = model { drill: ph120a, strata: f }\nprint "ok"\n' >"$T/f31.out/use.drl"
expect_exit fitted_strata_loads 0 "$DRL" check "$T/f31.out/use.drl"

# --- a log off the model: gradual transitions, a trend, a drifting a3 ----
gen off --seed 41 --layers 4 --transition 2 --trend 0.2 --a3-drift 0.15 --pullbacks 2 --offbottom 2 \
    --drl-extra 'where: rpm > 10 rpm and wob > 2 klbf'
mt=$(truth off "t['min_thick_ft']")
script off "$(echo "$F" | sed "s/MIN/$mt ft/")"
expect_exit fit_model_off 0 "$DRL" fit "$T/off.x.drl" --json "$T/off.fit.json"
fitcheck off "$(truth off "t['model_off']['transition_ft']")" >"$T/fc" 2>&1
if grep -q "^TOPS ok" "$T/fc"; then ok; else bad "fit off the model: tops"; cat "$T/fc"; fi
set -- $(grep '^RMSE' "$T/fc")
if "$PY" -c "import sys; sys.exit(0 if $3 < 0.2 and $2 > 1.5 * $3 else 1)"; then ok; else
    bad "fit off the model: ln-ROP RMSE before $2, after $3"; fi

# --- explain after fit: nothing spurious on a log the layers explain -----
script f31 "$(echo "$F" | sed "s/MIN/$(truth f31 "t['min_thick_ft']") ft/")
model mf = model { drill: ph120a, strata: f.strata }
explain e { model: mf, data: mwd_log }
print \"FOUND\", len(e.found)"
expect_exit explain_after_fit 0 "$DRL" run "$T/f31.x.drl"
if [ "$(val FOUND)" = 0 ]; then ok; else bad "explain after fit found $(val FOUND) effects"; cat "$T/out"; fi

# --- the example's log is what the command in its comment writes --------
cmd=$(sed -n '/written by$/,/^# and its truth/p' examples/mwd-fit.drl | sed '1d;$d; s/^#  *//; s/\\$//' | tr '\n' ' ')
set -- $cmd
if [ "$2" = tests/tools/mwdgen.py ] && [ "$3" = examples/data/mwd-fit.csv ]; then
    shift 3
    "$PY" "$GEN" "$T/ex.csv" "$@" && cmp -s "$T/ex.csv" examples/data/mwd-fit.csv
else false; fi
if [ $? -eq 0 ]; then ok; else bad "examples/data/mwd-fit.csv is not what its command writes: $cmd"; fi

# --- docs/mwd.md's commands run as written, from the top of the tree -----
mkdir -p "$T/docs/bin"
ln -s "$(cd "$(dirname "$DRL")" && pwd)/$(basename "$DRL")" "$T/docs/bin/drl"
ln -s "$(pwd)/examples" "$T/docs/examples"
ln -s "$(pwd)/tests" "$T/docs/tests"
awk '/^```sh$/ { b = 1; next } /^```$/ { b = 0 } b && NF' docs/mwd.md >"$T/docs/cmds"
if [ "$(wc -l <"$T/docs/cmds")" -ge 3 ] &&
   (cd "$T/docs" && PATH="$T/docs/bin:$PATH" sh -e cmds >cmds.log 2>&1) &&
   [ -s "$T/docs/out/found.drl" ] && [ -s "$T/docs/out/fit.json" ] && [ -s "$T/docs/out/log.truth.json" ]; then ok; else
    bad "docs/mwd.md's commands"; tail -5 "$T/docs/cmds.log"; fi

echo "cli mwd: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
