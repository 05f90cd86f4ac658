#!/bin/sh
# drl sweep, drl merge and drl explain over many logs: the same CSV for
# any --jobs, shards that merge to the unsharded result byte for byte, the
# draws' distributions, failed cases kept and named, the located usage
# errors, a killed shard that merge refuses, and the CSVs in pandas.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
D=tests/cli/sweep
EX=examples/sweep-lost-constants.drl

if ! "$PY" -c 'import pandas' 2>/dev/null; then
    bad "pandas missing (make deps installs python3-pandas)"
    exit 1
fi

# the example's sweep, 30 cases: one CSV whatever the threads
lost() {
    "$DRL" sweep "$EX" --cases 30 --seed 7 \
        --vary 'up_tau2=uniform(3 s, 5.5 s)' --vary 'up_share=uniform(0.02, 0.06)' \
        --vary 'down_share=normal(0.0615, 0.01)' \
        --outcome first=first --outcome peak_prot='peak(sec7_4.prot)' "$@"
}
for j in 1 2 4; do
    expect_exit "jobs_${j}_is_0" 0 lost --jobs "$j" --out "$T/j$j"
    cp "$T/out" "$T/j$j.out"
done
if cmp -s "$T/j1/sweep.csv" "$T/j2/sweep.csv" && cmp -s "$T/j1/sweep.csv" "$T/j4/sweep.csv"; then ok
else bad "the CSV differs between --jobs 1, 2 and 4"; diff "$T/j1/sweep.csv" "$T/j4/sweep.csv" | head; fi
# the summary's last line names the folder
if [ "$(grep -v '^wrote' "$T/j1.out")" = "$(grep -v '^wrote' "$T/j4.out")" ]; then ok; else bad "the summary differs between --jobs 1 and 4"; fi
if grep -q '^  peak_prot  *30 ' "$T/j1.out" && grep -q '^  assert@42  *[0-9]* of 30 cases' "$T/j1.out"
then ok; else bad "the summary has the outcome's n and the asserts' shares"; cat "$T/j1.out"; fi

# shards 1..3 of 3 merge to the unsharded CSV and summary, byte for byte
for k in 1 2 3; do
    expect_exit "shard_${k}_is_0" 0 lost --jobs 2 --shard "$k/3" --out "$T/sh"
done
expect_exit merge_is_0 0 "$DRL" merge "$T/sh/sweep.shard-3-of-3.csv" "$T/sh/sweep.shard-1-of-3.csv" \
    "$T/sh/sweep.shard-2-of-3.csv" --out "$T/m"
if cmp -s "$T/j1/sweep.csv" "$T/m/sweep.csv"; then ok
else bad "merged shards differ from the unsharded CSV"; diff "$T/j1/sweep.csv" "$T/m/sweep.csv" | head; fi
if [ "$(grep -v '^wrote' "$T/j1.out")" = "$(grep -v '^wrote' "$T/out")" ]; then ok
else bad "merge's summary differs from the sweep's"; diff "$T/j1.out" "$T/out"; fi
expect_exit merge_missing_is_65 65 "$DRL" merge "$T/sh/sweep.shard-1-of-3.csv" "$T/sh/sweep.shard-3-of-3.csv" --out "$T/m2"
expect_err merge_missing_names_it "shard 2 of 3 missing"
expect_exit merge_twice_is_65 65 "$DRL" merge "$T/sh/sweep.shard-1-of-3.csv" "$T/sh/sweep.shard-1-of-3.csv" \
    "$T/sh/sweep.shard-2-of-3.csv" "$T/sh/sweep.shard-3-of-3.csv" --out "$T/m2"
expect_err merge_twice_names_it "shard 1 of 3 given twice"
# a shard of another sweep (another seed) is refused
expect_exit other_shard_is_0 0 lost --seed 8 --shard 2/3 --out "$T/other"
expect_exit merge_other_is_65 65 "$DRL" merge "$T/sh/sweep.shard-1-of-3.csv" "$T/other/sweep.shard-2-of-3.csv" \
    "$T/sh/sweep.shard-3-of-3.csv" --out "$T/m2"
expect_err merge_other_names_it "belongs to another sweep"
# a shard with a case cut off is partial
head -n -1 "$T/sh/sweep.shard-2-of-3.csv" >"$T/cut.csv"
expect_exit merge_partial_is_65 65 "$DRL" merge "$T/sh/sweep.shard-1-of-3.csv" "$T/cut.csv" \
    "$T/sh/sweep.shard-3-of-3.csv" --out "$T/m2"
expect_err merge_partial_names_it "missing (case 20 the first): a partial shard"
if [ ! -e "$T/m2/sweep.csv" ]; then ok; else bad "a refused merge wrote a CSV"; fi

# kill -9 a shard mid-run: no shard file, so merge refuses for a missing
# shard rather than merge a partial one
"$DRL" sweep "$EX" --cases 3000 --vary 'up_share=uniform(0.02, 0.06)' --outcome f=first \
    --shard 2/3 --jobs 2 --out "$T/k" >/dev/null 2>&1 &
pid=$!
if wait_cpu "$pid" 30; then ok; else bad "the shard to kill ended before it was killed"; fi
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
if [ ! -e "$T/k/sweep.shard-2-of-3.csv" ]; then ok; else bad "a killed shard left its file"; fi
"$DRL" sweep "$EX" --cases 3000 --vary 'up_share=uniform(0.02, 0.06)' --outcome f=first \
    --shard 1/3 --cases 3 --out "$T/k" >/dev/null 2>&1
expect_exit merge_after_kill_is_65 65 "$DRL" merge "$T"/k/sweep.shard-*.csv --out "$T/k"
expect_err merge_after_kill_names_it "missing"

# SIGTERM mid-run: the cases stop, exit 130, nothing written
"$DRL" sweep "$EX" --cases 3000 --vary 'up_share=uniform(0.02, 0.06)' --jobs 2 \
    --out "$T/term" >/dev/null 2>"$T/term.err" &
pid=$!
if wait_cpu "$pid" 30; then ok; else bad "the sweep to stop ended before it was stopped"; fi
kill -TERM "$pid" 2>/dev/null
wait "$pid"
rc=$?
if [ "$rc" -eq 130 ] && [ ! -e "$T/term/sweep.csv" ] && grep -q "interrupted; nothing written" "$T/term.err"
then ok; else bad "SIGTERM: exit $rc (expected 130), no CSV"; cat "$T/term.err"; fi

# the draws: uniform within bounds, normal's and lognormal's sample
# moments within 5 standard errors over 2000 cases, choice's shares
expect_exit draws_is_0 0 "$DRL" sweep "$D/draws.drl" --seed 3 \
    --vary 'u=uniform(10 psi, 20 psi)' --vary 'g=normal(5 ft, 2 ft)' \
    --vary 'l=lognormal(2 s, 1.5)' --vary 'c=choice(1, 2, 3)' \
    --vary 'w=0..1:4' --cases 500 --outcome uo=u --outcome lo=l --out "$T/dr"
if "$PY" - "$T/dr/sweep.csv" <<'PYEOF'
import math, sys
import pandas as pd
d = pd.read_csv(sys.argv[1])
n = len(d)
assert n == 2000 and list(d.case) == list(range(1, n + 1)), n
assert (d.status == "ok").all() and d.error.isna().all()
assert d.u.between(10, 20).all() and abs(d.u.mean() - 15) < 5 * 10 / math.sqrt(12 * n)
assert abs(d.g.mean() - 5) < 5 * 2 / math.sqrt(n), d.g.mean()
assert abs(d.g.std() - 2) < 5 * 2 / math.sqrt(2 * n), d.g.std()
z = (d.l.apply(math.log) - math.log(2)) / math.log(1.5)
assert abs(z.mean()) < 5 / math.sqrt(n) and abs(z.std() - 1) < 5 / math.sqrt(2 * n)
# the script saw the values the CSV gives (the outcomes read the lets)
assert ((d.uo - d.u).abs() < 1e-9 * d.u).all() and ((d.lo - d.l).abs() < 1e-9 * d.l).all()
# independent: neighbouring cases, and two varies of one case
for a, b in ((d.u[:-1].values, d.u[1:].values), (d.u.values, d.g.values),
             (d.g[:-1].values, d.g[1:].values)):
    r = pd.Series(a).corr(pd.Series(b))
    assert abs(r) < 5 / math.sqrt(n), r
share = d.c.value_counts(normalize=True)
assert set(share.index) == {1, 2, 3} and (abs(share - 1 / 3) < 0.05).all(), share
# the grid: 4 points, 500 cases each, the first vary of a grid slowest
w = sorted(d.w.unique())
assert len(w) == 4 and all(abs(a - b) < 1e-9 for a, b in zip(w, [0, 1 / 3, 2 / 3, 1])), w
assert list(d.w[:500].unique()) == [0] and list(d.w[-500:].unique()) == [1]
PYEOF
then ok; else bad "the draws' distributions"; fi
# the same seed, the same values; another seed, others
for r in a b; do
    expect_exit "draws_seed_$r" 0 "$DRL" sweep "$D/draws.drl" --cases 50 --seed 3 \
        --vary 'u=uniform(10 psi, 20 psi)' --out "$T/s$r"
done
expect_exit draws_seed_other 0 "$DRL" sweep "$D/draws.drl" --cases 50 --seed 4 \
    --vary 'u=uniform(10 psi, 20 psi)' --out "$T/sc"
if cmp -s "$T/sa/sweep.csv" "$T/sb/sweep.csv" && ! cmp -s "$T/sa/sweep.csv" "$T/sc/sweep.csv"
then ok; else bad "the seed alone decides the draws"; fi

# a case that errors: kept, counted, named by number and values; every
# case ran; the exit is 65
expect_exit failing_case_is_65 65 "$DRL" sweep "$D/fails.drl" --vary 'a=choice(1 psi, 2, 3 psi)' \
    --cases 12 --seed 1 --outcome s=s --out "$T/f"
if grep -Eq '^drl: sweep: case [0-9]+ \(a=2\): .*fails.drl:3:[0-9]+: error: unit mismatch' "$T/err"
then ok; else bad "a failed case is named with its number and values"; cat "$T/err"; fi
if "$PY" - "$T/f/sweep.csv" <<'PYEOF'
import sys
import pandas as pd
d = pd.read_csv(sys.argv[1])
assert len(d) == 12
bad = d[d.status == "error"]
assert len(bad) > 0 and (bad.a == "2").all() and bad.s.isna().all(), d
assert bad.error.str.contains("unit mismatch").all()
good = d[d.status == "ok"]
assert set(good.a) == {"1 psi", "3 psi"}, good
assert (good.s == good.a.str[0].astype(int) + 1).all(), good
assert (good["assert@4"] == (good.s > 2.5)).all(), good
PYEOF
then ok; else bad "the failed cases are rows of the CSV"; fi
if grep -Eq "^drl: sweep: [0-9]+ of 12 cases failed" "$T/err"; then ok; else bad "the failures are counted"; fi

# usage errors: located, exit 64; a script error every case would make: 65
bad_opt() {
    name=$1 code=$2 text=$3
    shift 3
    expect_exit "$name" "$code" "$DRL" sweep "$D/draws.drl" "$@" --out "$T/u"
    expect_err "${name}_says" "$text"
}
bad_opt vary_no_eq 64 "--vary u: expected NAME=DIST" --vary u
bad_opt vary_one_arg 64 "--vary u: uniform(LO, HI) takes 2 values, got 1" --vary 'u=uniform(1 psi)'
bad_opt vary_lo_hi 64 "--vary u: uniform(LO, HI) needs LO < HI" --vary 'u=uniform(2 psi, 1 psi)'
bad_opt vary_units 64 "differ in unit" --vary 'u=uniform(1 psi, 2 ft)'
bad_opt vary_unit_typo 64 "unknown unit 'psj'; did you mean 'psi'?" --vary 'u=uniform(1 psj, 2 psi)'
bad_opt vary_unknown 64 "'gauss(1, 2)' is not a distribution" --vary 'u=gauss(1, 2)'
bad_opt vary_factor 64 "lognormal's FACTOR is a plain number >= 1" --vary 'l=lognormal(2 s, 0.5)'
bad_opt vary_grid 64 "STEPS from 2" --vary 'w=0..1:1'
bad_opt vary_no_let 65 "--vary nosuch: the script has no top-level 'let nosuch'" --vary 'nosuch=uniform(1, 2)'
bad_opt shard_zero 64 "--shard expects K/N, 1 <= K <= N" --shard 0/3
bad_opt shard_past 64 "--shard expects K/N" --shard 4/3
bad_opt shard_text 64 "--shard expects K/N" --shard 1-3
bad_opt shard_many 64 "more shards than the 5 cases" --cases 5 --vary 'u=uniform(1 psi, 2 psi)' --shard 1/6
bad_opt outcome_no_eq 64 "--outcome u: expected NAME=EXPR" --outcome u
bad_opt outcome_syntax 64 "--outcome x:" --outcome 'x=1 +'
bad_opt outcome_unknown 65 "--outcome x:1: unknown name 'nosuch'" --outcome x=nosuch
bad_opt outcome_clash 64 "--outcome u: the CSV has a column of that name" --vary 'u=uniform(1 psi, 2 psi)' --outcome u=u
bad_opt cases_zero 64 "--cases expects a count" --cases 0
bad_opt unknown_option 64 "did you mean '--vary'?" --vari x
expect_exit missing_file_is_66 66 "$DRL" sweep "$T/nope.drl"
if [ ! -e "$T/u/sweep.csv" ]; then ok; else bad "a usage error wrote a CSV"; fi
expect_exit sweep_help_is_0 0 "$DRL" sweep --help
expect_exit merge_help_is_0 0 "$DRL" merge --help
expect_exit merge_nothing_is_64 64 "$DRL" merge

# explain over two logs (and one that cannot be read): a row a log, each
# log's outputs in its own folder, the unreadable one named
expect_exit gen_log_a 0 "$DRL" run "$D/gen.drl" --out "$T/ga"
expect_exit gen_log_b 0 "$DRL" run "$D/gen.drl" --set seed=4 --out "$T/gb"
cp "$T/ga/plc.csv" "$T/first.csv"
cp "$T/gb/plc.csv" "$T/second.csv"
expect_exit explain_batch_is_66 66 "$DRL" explain "$D/explain.drl" --data "$T/first.csv" \
    --data "$T/second.csv" --data "$T/missing.csv" --jobs 2 --out "$T/xb"
expect_err explain_batch_names_log "--data $T/missing.csv:"
if "$PY" - "$T/xb/explain-batch.csv" <<'PYEOF'
import sys
import pandas as pd
d = pd.read_csv(sys.argv[1])
assert len(d) == 3 and list(d.status) == ["ok", "ok", "error"], d
a, b = d.iloc[0], d.iloc[1]
for r in (a, b):
    assert r.found == 2 and "gain on rpm" in r.effects and "slew_limit on feed" in r.effects, d.effects
    assert r.rpm_rmse_after < r.rpm_rmse_before / 10, r
assert a.rpm_rmse_after != b.rpm_rmse_after   # two logs, two noises
PYEOF
then ok; else bad "explain-batch.csv reads back"; cat "$T/xb/explain-batch.csv"; fi
if [ -s "$T/xb/first/explain.json" ] && [ -s "$T/xb/second/why.drl" ]; then ok
else bad "each log's outputs in DIR/<log>/"; ls -R "$T/xb"; fi

# what a case writes beside itself goes to a scratch folder of its own:
# side by side, each case reads back its own log (lost 0 in every case,
# the samples its duration made), nothing lands beside the script, and
# the scratch folders are gone afterwards
mkdir "$T/tmp"
TMPDIR="$T/tmp" expect_exit writes_is_0 0 "$DRL" sweep "$D/writes.drl" --cases 16 \
    --vary 'dur=choice(1 s, 2 s, 3 s, 4 s)' --outcome lost=lost --outcome n=back.samples \
    --outcome secs='dur / (1 s)' --jobs 4 --out "$T/w"
if "$PY" - "$T/w/sweep.csv" <<'PYEOF'
import sys
import pandas as pd
d = pd.read_csv(sys.argv[1])
assert len(d) == 16 and (d.status == "ok").all(), d
assert (d.lost == 0).all(), d[["dur", "lost"]]
assert (d.n == 400 * d.secs).all(), d[["secs", "n"]]
assert d.secs.nunique() > 1, d.secs
PYEOF
then ok; else bad "each case reads back the log it wrote"; cat "$T/w/sweep.csv"; fi
if [ ! -e "$D/w.csv" ]; then ok; else bad "a case wrote beside the script"; rm -f "$D/w.csv"; fi
if [ -z "$(ls -A "$T/tmp")" ]; then ok; else bad "the cases' scratch folders are left"; ls "$T/tmp"; fi

# a field run in a sweep or an explain batch: refused (every copy would
# command the drill), located, exit 65, before any case runs
expect_exit field_sweep_is_65 65 "$DRL" sweep "$D/field.drl" --cases 2 \
    --vary 'n=choice(120 rpm, 130 rpm)' --out "$T/field"
expect_err field_sweep_is_refused "field.drl:5:1: error: run dry: a field run in a sweep: every case would command the drill at once"
if [ ! -e "$T/field/sweep.csv" ]; then ok; else bad "a refused sweep wrote its CSV"; ls -la "$T/field"; fi
expect_exit field_batch_is_65 65 "$DRL" explain "$D/field.drl" --data "$T/first.csv" \
    --data "$T/second.csv" --out "$T/fb"
expect_err field_batch_is_refused "a field run in an explain over several logs"

# more --data logs than a batch takes: refused, not cut short
set --
n=0
while [ $n -lt 4097 ]; do n=$((n + 1)); set -- "$@" --data "x$n.csv"; done
expect_exit batch_of_4097_logs_is_64 64 "$DRL" explain "$D/explain.drl" "$@"
expect_err batch_of_4097_logs_says_so "drl: explain: at most 4096 --data logs a batch, got another: 'x4097.csv'"
set --

# an --out under a file: the folder that cannot be made, named, exit 74
: >"$T/afile"
expect_exit out_under_a_file_is_74 74 "$DRL" sweep "$D/draws.drl" --cases 2 --out "$T/afile/o"
expect_err out_under_a_file_is_named "drl: sweep: --out $T/afile/o: cannot make it: '$T/afile' is not a folder"

echo "cli sweep: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
