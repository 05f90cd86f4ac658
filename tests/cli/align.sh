#!/bin/sh
# The data statement's command timing: a drl field log (its header has
# the field loop's ctl_feed, written and late_ms) writes each row's
# command after reading the row, so its commands are moved a row later to
# act where the replay assumes; any other log is read as it is, and
# 'commands' overrides either way.  The logs are written by Python
# (align/write_logs.py), not by drl: one drill in two loggers' rows.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
D=$(dirname "$0")/align
cp "$D/align.drl" "$T/"
"$PY" "$D/write_logs.py" "$T"
expect_exit compare_is_0 0 "$DRL" compare "$T/align.drl"
cp "$T/out" "$T/cmp.out"
# the summary line says when it moved the commands, and why
line() { grep "^data $1: " "$T/cmp.out"; }
if line field | grep -qF "; commands act from the next row (a drl field log: written after its readings)"; then ok
else bad "a field log's commands are moved, and the summary says so"; line field; fi
for n in ordinary field_before partial; do
    if line $n | grep -q "1500 rows" && ! line $n | grep -q "commands act"; then ok
    else bad "$n: read as it is"; line $n; fi
done
if line ordinary_after | grep -qF '; commands act from the next row (commands: "after_reading")'; then ok
else bad "commands: \"after_reading\" moves an ordinary log's commands"; line ordinary_after; fi
# the data statements' values, and the fits: the moved logs alike, the
# others alike, and the replay closer on the moved ones by far (the
# remainder is drl's own plant step, which the writer does not model)
if grep -q "^commands after_reading before_reading before_reading after_reading$" "$T/cmp.out"; then ok
else bad "each data statement's commands value"; grep "^commands" "$T/cmp.out"; fi
if grep -q "^partial before_reading " "$T/cmp.out"; then ok
else bad "a header with two of the three field columns is not a field log's"; grep "^partial" "$T/cmp.out"; fi
if "$PY" - "$T/cmp.out" <<'PYEOF'
import sys
lines = {l.split()[0]: l.split()[1:] for l in open(sys.argv[1]) if l.strip()}
fit = [float(x) for x in lines["fit"]]
rmse = [float(x) for x in lines["rmse"][0::2]]
part = float(lines["partial"][1])
field, ordinary, field_before, ordinary_after = fit
print("align: fit %% with the shift %.2f, without %.2f; rmse %.2f / %.2f psi"
      % (field, ordinary, rmse[0], rmse[1]))
assert abs(field - ordinary_after) < 1e-6 and abs(ordinary - field_before) < 1e-6, fit
assert abs(part - ordinary) < 1e-6, (part, ordinary)
assert field >= 97 and field >= ordinary + 4, fit
assert rmse[0] <= 0.25 * rmse[1], rmse
PYEOF
then ok; else bad "the shift makes the replay fit the field log"; fi
# the option's errors
cat >"$T/bad.drl" <<'DRL'
use "thesis"
data d { file: "field.csv", time: "t", missing: "nan",
         columns: { feed_cmd: "feed_cmd", feed: "feed" }, commands: "after" }
DRL
expect_exit bad_value_65 65 "$DRL" run "$T/bad.drl"
expect_err bad_value_says "data: 'commands' is \"auto\" (the default), \"after_reading\""
cat >"$T/gen.drl" <<'DRL'
use "thesis"
model m = model { drill: ph120a, strata: bench, from: 0.1 ft }
data g { model: m, feed_cmd: steps { 0 s: 1000 psi }, rpm_cmd: steps { 0 s: 100 rpm },
         duration: 1 s, commands: "after_reading" }
DRL
expect_exit generated_65 65 "$DRL" run "$T/gen.drl"
expect_err generated_says "data: 'commands' is a read log's"
# check mode reads no log: the value is the option as given
expect_exit check_is_0 0 "$DRL" check "$T/align.drl"
echo "cli/align: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
