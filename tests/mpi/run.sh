#!/bin/sh
# drl under mpirun on this machine (loopback): the same results on 1, 2
# and 3 ranks, with 1 and 2 threads each; rank 0 alone writes; a killed
# rank ends the job, named, with no result shown as complete; a time limit
# ends every rank's search at the same evaluation (no rank left waiting);
# field runs and drl plc refused under ranks, every rank with the same
# code.  Skipped (0 tests) when drl is built without MPI or mpirun is
# missing.
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
skip() {
    echo "mpi: skipped: $1"
    echo "mpi: 0 passed, 0 failed, skipped"
    exit 0
}
command -v mpirun >/dev/null 2>&1 || skip "no mpirun (Debian: openmpi-bin)"
# the ranks' private folders go in the scratch folder, which goes at exit
export TMPDIR="$T"
MPI="timeout 120 mpirun --oversubscribe --allow-run-as-root"
$MPI -np 2 "$DRL" version >"$T/out" 2>"$T/err"
probe=$?
grep -q "built without MPI" "$T/err" && skip "$DRL is built without MPI (Debian: libopenmpi-dev, then make)"
if [ $probe -ne 0 ]; then cat "$T/err"; fi
# one line from rank 0 only
if [ $probe -eq 0 ] && [ "$(cat "$T/out")" = "$("$DRL" version)" ]; then ok; else bad "mpirun -np 2 drl version prints one version line"; cat "$T/out"; fi

# a report without its timing: seconds anywhere, a convergence's times
norm_json() {
    "$PY" - "$1" <<'PYEOF'
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: (strip(x) if k != "convergence" else [c[:2] for c in x])
                for k, x in v.items() if k != "seconds"}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True))
PYEOF
}
# stdout without timing (" in 0.19 s") or the run's own folder
norm_out() { sed -E -e 's/ in [0-9.]+ s/ in X s/g' -e "s|$2|DIR|g" "$1"; }

# same <name> <ref-label> <label>: stdout, JSON and --out files equal
same() {
    if [ "$(norm_out "$T/$2.out" "$T/$2")" = "$(norm_out "$T/$3.out" "$T/$3")" ] &&
       [ -s "$T/$3.out" ]; then ok; else
        bad "$1: stdout differs from $2's"; diff "$T/$2.out" "$T/$3.out" | head -5; fi
    if [ -s "$T/$3/r.json" ] && [ "$(norm_json "$T/$2/r.json")" = "$(norm_json "$T/$3/r.json")" ]
    then ok; else bad "$1: the JSON report differs from $2's (or is missing)"; fi
    if diff -r "$T/$2/o" "$T/$3/o" >/dev/null; then ok; else bad "$1: the --out files differ from $2's"; fi
}
# run <label> <np or 0: no mpirun> <jobs> <command> <file> [args]
run() {
    label=$1 np=$2 jobs=$3 cmd=$4 file=$5
    shift 5
    mkdir -p "$T/$label"
    if [ "$np" -eq 0 ]; then set -- timeout 120 "$DRL" "$cmd" --jobs "$jobs" "$file" "$@"
    else set -- $MPI -np "$np" "$DRL" "$cmd" --jobs "$jobs" "$file" "$@"; fi
    "$@" --json "$T/$label/r.json" --out "$T/$label/o" >"$T/$label.out" 2>"$T/$label.err"
    rc=$?
    if [ $rc -eq 0 ]; then ok; else bad "$label: exit $rc"; tail -5 "$T/$label.err"; fi
}

# tune: 8 scenarios an evaluation, split 8, 4+4, 3+3+2
for c in 0:1 1:1 2:1 3:1 2:2 3:2; do
    np=${c%:*} j=${c#*:}
    run "tune-np$np-j$j" "$np" "$j" tune examples/tune-robust.drl --set evals=40
    [ "$np$j" = 01 ] || same "tune on $np ranks x $j threads" tune-np0-j1 "tune-np$np-j$j"
done
# rank 0 alone printed: one report, not one a rank
if [ "$(grep -c '^tune robust: LN_SBPLX' "$T/tune-np3-j1.out")" -eq 1 ]; then ok; else bad "3 ranks print one tune report"; fi
if [ ! -s "$T/tune-np3-j1.err" ]; then ok; else bad "3 ranks agreeing say nothing on stderr"; cat "$T/tune-np3-j1.err"; fi
# explain: each round's ~20 candidates split over the ranks
for c in 0:1 2:1 3:1 2:2; do
    np=${c%:*} j=${c#*:}
    run "explain-np$np-j$j" "$np" "$j" explain examples/explain-rock-band.drl
    [ "$np$j" = 01 ] || same "explain on $np ranks x $j threads" explain-np0-j1 "explain-np$np-j$j"
done
# sweep: the cases dealt to the ranks, rank 0's CSV the same
for np in 0 2 3; do
    if [ $np -eq 0 ]; then set -- timeout 120 "$DRL"; else set -- $MPI -np $np "$DRL"; fi
    "$@" sweep examples/sweep-lost-constants.drl --cases 12 --jobs 1 \
        --vary 'up_share=uniform(0.02, 0.06)' --outcome 'peak_prot=peak(sec7_4.prot)' \
        --out "$T/sweep$np" >"$T/sweep$np.out" 2>"$T/sweep$np.err"
    rc=$?
    if [ $rc -eq 0 ] && [ -s "$T/sweep$np/sweep.csv" ]; then ok; else bad "sweep on $np ranks: exit $rc"; tail -3 "$T/sweep$np.err"; fi
    [ $np -eq 0 ] && continue
    if cmp -s "$T/sweep0/sweep.csv" "$T/sweep$np/sweep.csv"; then ok; else bad "sweep on $np ranks: another CSV"; fi
    if [ "$(norm_out "$T/sweep0.out" "$T/sweep0")" = "$(norm_out "$T/sweep$np.out" "$T/sweep$np")" ]; then ok; else
        bad "sweep on $np ranks: another summary"; diff "$T/sweep0.out" "$T/sweep$np.out" | head -4; fi
done
# the ranks' private folders are gone
if [ -z "$(ls -d "$T"/drl-rank* 2>/dev/null)" ]; then ok; else bad "private folders left: $(ls -d "$T"/drl-rank*)"; fi

# a rank killed mid-run: mpirun fails and names it; no report is shown
# or written as if complete.  The run is tagged so only its ranks are
# looked at; rank 1 is killed once it has worked half a second.
DRL_MPI_TEST_TAG=$$ $MPI -np 3 "$DRL" tune --jobs 1 examples/tune-robust.drl --set evals=100000 \
    --json "$T/killed.json" >"$T/killed.out" 2>"$T/killed.err" &
job=$!
victim=
n=0
while [ -z "$victim" ] && [ $n -lt 300 ] && kill -0 $job 2>/dev/null; do
    for p in $(pgrep -x drl); do
        env=$( { tr '\0' '\n' <"/proc/$p/environ"; } 2>/dev/null)
        echo "$env" | grep -qx "DRL_MPI_TEST_TAG=$$" || continue
        echo "$env" | grep -qx "OMPI_COMM_WORLD_RANK=1" && victim=$p
    done
    [ -n "$victim" ] || sleep 0.1
    n=$((n + 1))
done
if [ -n "$victim" ] && wait_cpu "$victim" 50; then
    kill -9 "$victim"
    ok
else
    bad "rank 1 of the tune was not found running"
fi
wait $job
rc=$?
if [ $rc -ne 0 ] && [ $rc -ne 124 ]; then ok; else bad "a killed rank: mpirun exits $rc (124: it hung)"; fi
if grep -Eq "rank 1 .*(signal 9|Killed)" "$T/killed.err"; then ok; else bad "mpirun names the killed rank"; cat "$T/killed.err"; fi
if ! grep -q "^tune robust: " "$T/killed.out" && [ ! -e "$T/killed.json" ]; then ok; else
    bad "a killed rank: a tune report shown or written"; fi

# a time limit on the tune: every rank stops at rank 0's word and the job
# ends (a rank stopping on its own clock would leave the others waiting)
# (on a busy machine the few evaluations may fail the script's assert:
# exit 1 then, on every rank)
for np in 2 3; do
    rm -f "$T/codes"
    $MPI -np "$np" sh -c '"$0" tune --jobs 1 "$1" --set evals=100000 --set robust.time=1; echo "$?" >>"$2"' \
        "$DRL" examples/tune-robust.drl "$T/codes" >"$T/out" 2>"$T/err"
    rc=$?
    if [ $rc -ne 124 ] && [ "$(wc -l <"$T/codes")" -eq "$np" ] && [ "$(sort -u "$T/codes" | wc -l)" -eq 1 ] &&
       grep -Eqx "0|1" "$T/codes"; then ok; else bad "time limit, $np ranks: exit $rc, codes $(cat "$T/codes" 2>/dev/null)"; tail -5 "$T/err"; fi
    if grep -q "^tune robust: .*: time limit reached" "$T/out"; then ok; else bad "np $np: the search ends on its time limit"; cat "$T/out"; fi
done

# a field run is refused under ranks, where it is written, on every rank
# with the same code; under one rank it runs
rm -f "$T/codes"
$MPI -np 2 sh -c '"$0" run "$1" --out "$2"; echo "$OMPI_COMM_WORLD_RANK $?" >>"$3"' \
    "$DRL" examples/field-sim.drl "$T/field" "$T/codes" >"$T/out" 2>"$T/err"
if [ "$(sort "$T/codes" | tr '\n' ' ')" = "0 65 1 65 " ]; then ok; else bad "field run under 2 ranks: codes $(cat "$T/codes")"; fi
if grep -q "^examples/field-sim.drl:[0-9]*:[0-9]*: error: run dry: a field run under 2 MPI ranks" "$T/err"
then ok; else bad "the refusal is located at the run"; cat "$T/err"; fi
if [ "$(grep -c "a field run under" "$T/err")" -eq 1 ]; then ok; else bad "one rank's diagnostics shown"; fi
if [ -z "$(ls "$T/field" 2>/dev/null)" ]; then ok; else bad "a refused field run wrote logs"; fi
expect_exit field_run_one_rank_is_0 0 $MPI -np 1 "$DRL" run examples/field-sim.drl --out "$T/field1"
expect_exit plc_under_ranks_is_64 64 $MPI -np 2 "$DRL" plc --duration 1
expect_err plc_under_ranks_says_so "one virtual drill, one process"

echo "mpi: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
