#!/bin/sh
# compare and explain by depth on logs written by tests/tools/mwdgen.py (a
# drill in a layered hole by its own arithmetic, in metric units, WOB and
# torque): the true strata explain the log to its noise and explain finds
# nothing there; a strata with one layer's rock 0.6 times too slow has
# explain find a rock band over that layer (its edges within two samples
# of the truth's tops, its factor 1/0.6 in its interval), the model it
# writes with --out compares back to the noise, and --json says the domain
# and where W and Prot came from.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
GEN=tests/tools/mwdgen.py
val() { awk -v k="$1" '$1 == k { print $2; exit }' "$T/out"; }
truth() { "$PY" -c "import json; t = json.load(open('$T/$1.truth.json')); print($2)"; }
# within A B TOL: |A - B| <= TOL
within() { "$PY" -c "import sys; sys.exit(0 if abs(($1) - ($2)) <= ($3) else 1)" 2>/dev/null; }
above() { "$PY" -c "import sys; sys.exit(0 if ($1) > ($2) else 1)" 2>/dev/null; }

for seed in 7 8; do
    g=g$seed
    "$PY" "$GEN" "$T/$g.csv" --drl "$T/$g.drl" --seed $seed --layers 4 --sigma 0.1 >/dev/null ||
        bad "mwdgen seed $seed"
    # layer 3 of the truth, its a1 (and a8 = a1/5) times 0.6: the log
    # drills it 1/0.6 times as fast as that model says
    sed -n '/^rock mwd_l3 /,/}/p' "$T/$g.drl" |
        sed 's/mwd_l3/slow_l3/; s/ a1: \([^,]*\),/ a1: 0.6 * \1,/; s/ a8: \([^,]*\),/ a8: 0.6 * \1,/' >"$T/$g.slow"
    grep -q 'a1: 0.6 \*' "$T/$g.slow" && grep -q 'a8: 0.6 \*' "$T/$g.slow" || bad "seed $seed: no layer 3 to slow"
    strata=$(grep '^strata mwd_truth' "$T/$g.drl" | sed 's/mwd_truth/slow/; s/mwd_l3/slow_l3/')
    { echo 'use "thesis"'; cat "$T/$g.drl" "$T/$g.slow"; echo "$strata"; cat <<'EOF'
model mt = model { drill: ph120a, strata: mwd_truth }
model ms = model { drill: ph120a, strata: slow }
compare ct { model: mt, data: mwd_log }
compare cs { model: ms, data: mwd_log }
explain et { model: mt, data: mwd_log }
explain why { model: ms, data: mwd_log }
print "CT", ct.rop.rmse_ln
print "CS", cs.rop.rmse_ln
print "ET", len(et.found)
print "FOUND", len(why.found), contains(why.found, "rock_band on rop")
print "TOP", why.bands[0].top / 1 ft
print "BOTTOM", why.bands[0].bottom / 1 ft
print "LO", why.bands[0].factor_lo
print "HI", why.bands[0].factor_hi
print "AFTER", why.channels.rop.rmse_after
print "NOISE", why.channels.rop.noise
EOF
    } >"$T/$g.x.drl"
    expect_exit "depth_seed_${seed}_compare" 0 "$DRL" compare "$T/$g.x.drl" --json "$T/$g.c.json"
    expect_exit "depth_seed_$seed" 0 "$DRL" explain "$T/$g.x.drl" --out "$T/out_$g" --json "$T/$g.e.json"
    cp "$T/out" "$T/$g.out"
    step=$(truth $g "t['step'] * 3.280839895013123")
    top=$(truth $g "t['layers'][2]['top_ft']")
    bot=$(truth $g "t['layers'][2]['base_ft']")
    # the truth's compare: ln-ROP error near sigma (resampling onto the
    # log's grid averages some of the noise away), and far less than the
    # slowed layer's
    if within "$(val CT)" 0.09 0.025; then ok; else bad "seed $seed: rmse_ln on the truth $(val CT)"; cat "$T/out"; fi
    if above "$(val CS)" "1.5 * $(val CT)"; then ok; else bad "seed $seed: rmse_ln slowed $(val CS), truth $(val CT)"; fi
    [ "$(val ET)" = 0 ] && ok || bad "seed $seed: explain on the truth found $(val ET)"
    [ "$(val FOUND)" = 1 ] && grep -q "^FOUND 1 true" "$T/out" && ok ||
        bad "seed $seed: found $(grep '^FOUND' "$T/out")"
    if within "$(val TOP)" "$top" "2 * $step"; then ok; else bad "seed $seed: band top $(val TOP), layer 3 at $top"; fi
    if within "$(val BOTTOM)" "$bot" "2 * $step"; then ok; else bad "seed $seed: band bottom $(val BOTTOM), layer 3 ends at $bot"; fi
    lo=$(val LO) hi=$(val HI)
    if "$PY" -c "import sys; w = $hi - $lo; sys.exit(0 if $lo - w < 1/0.6 < $hi + w and w < 0.1 else 1)"; then ok; else
        bad "seed $seed: factor interval $lo to $hi, truth 1.667"; fi
    # what is left is what the truth leaves (the noise floor of a log
    # resampled onto a grid reads low: the residual's, not sigma)
    if within "$(val AFTER)" "$(val CT)" "0.03 * $(val CT)"; then ok; else
        bad "seed $seed: rmse after $(val AFTER), the truth's $(val CT)"; fi
    # --json: the domain and where W and Prot came from
    if "$PY" - "$T/$g.c.json" "$T/$g.e.json" <<'EOF'
import json, sys
r = {}
for f in sys.argv[1:]:
    r.update({x["statement"] + ":" + x["name"]: x for x in json.load(open(f))["reports"]})
c, e = r["compare:ct"], r["explain:why"]
assert c["domain"] == "depth" and c["w_from"] == "wob" and c["prot_from"] == "torque", c
assert c["lbf_per_psi"] == 37.5 and c["ftlbf_per_psi"] == 6.25
assert c["channels"]["rop"]["space"] == "ln" and c["channels"]["rop"]["n"] > 1000
assert "rmse" in c["channels"]["prot"] and "space" not in c["channels"]["prot"]
fx = e["effects"][0]
assert fx["name"] == "rock_band" and fx["interval"][0] < fx["params"]["factor"] < fx["interval"][1]
EOF
    then ok; else bad "seed $seed: --json"; fi
    # the model written with --out, used again, compares back to the noise
    [ -f "$T/out_$g/why.drl" ] && ok || bad "seed $seed: --out wrote no why.drl"
    { echo 'use "thesis"'; cat "$T/$g.drl" "$T/$g.slow"; echo "$strata"
      sed 's/^model why = /model again = /' "$T/out_$g/why.drl"
      echo 'compare c2 { model: again, data: mwd_log }'
      echo 'print "C2", c2.rop.rmse_ln'; } >"$T/$g.y.drl"
    expect_exit "depth_seed_${seed}_again" 0 "$DRL" run "$T/$g.y.drl"
    ct=$(awk '$1 == "CT" { print $2 }' "$T/$g.out")
    if within "$(val C2)" "${ct:-9}" "0.1 * $ct"; then ok; else bad "seed $seed: compare of why.drl $(val C2), the truth's $ct"; fi
done

echo "cli depth: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
