#!/bin/sh
# The commissioning rehearsal (examples/commissioning-rehearsal.drl) as a
# test: two virtual drills serving the script's truth (drl plc FILE
# --model truth, one per field run: each a fresh hole), the script run
# against them at five times real time (at ten, a loaded machine misses
# control periods enough to move a peak by a per cent).  The script asserts what the
# rehearsal must show (explain names the truth's effects with their
# values; the retuned controller's IAE and peaks improve on the first by
# its stated margins); this checks that it ran to the end, with no
# interlock trip, and prints its figures.  Bounded: the drills stop on
# their own clock, everything runs under timeout.
. "$(dirname "$0")/../cli/lib.sh"
. "$(dirname "$0")/../field/lib.sh"
EX=examples/commissioning-rehearsal.drl
P1=$((28000 + $$ % 300))
P2=$((P1 + 1))
SPEED=5
PIDS=
trap 'for p in $PIDS; do kill "$p" 2>/dev/null; done; rm -rf "$T"' EXIT

# drill PORT OUT: a drl plc serving the truth, ready when it says so
drill() {
    # 1500 plant seconds are 300 s of wall time at 5x: a bound, not a
    # figure the test waits for
    timeout 320 "$DRL" plc "$EX" --model truth --port "$1" --speed $SPEED \
        --duration 1500 >"$2" 2>&1 &
    PIDS="$PIDS $!"
    listening "$2" "the drill on port $1" 200
}

mkdir "$T/out"
if drill $P1 "$T/d1.out" && drill $P2 "$T/d2.out"; then
    if grep -q "model truth of $EX, 2 effects" "$T/d1.out"; then ok; else bad "the drill serves the truth"; cat "$T/d1.out"; fi
    t0=$(date +%s)
    timeout 240 "$DRL" run "$EX" --out "$T/out" --set port=$P1 --set speed=$SPEED \
        --set "run1_log=\"$T/out/run1.csv\"" >"$T/run.out" 2>"$T/run.err"
    rc=$?
    t1=$(date +%s)
    if [ $rc -eq 0 ]; then ok; else bad "the rehearsal exits $rc, not 0"; cat "$T/run.err"; fi
    # every assert of the script held (a failed one exits 1, an interlock 3)
    if ! grep -q "assert.*failed" "$T/run.out" "$T/run.err"; then ok; else bad "an assert of the rehearsal failed"; grep "assert" "$T/run.out" "$T/run.err"; fi
    for r in run1 run2; do
        if grep -q "^run $r: field run on modbus 127.0.0.1:.* 0 interlock trips" "$T/run.out"; then ok
        else bad "$r: a field run with no interlock trip"; grep "^run $r" "$T/run.out"; fi
        if [ -s "$T/out/$r.csv" ]; then ok; else bad "$r: its log"; fi
    done
    # run 1's log is a field log: its commands act from the next row
    if grep -q "^data log1: .*; commands act from the next row (a drl field log" "$T/run.out"; then ok
    else bad "run 1's log is read as a field log"; grep "^data log1" "$T/run.out"; fi
    if grep -q "^explain why: .* effects\{0,1\} found" "$T/run.out"; then ok; else bad "explain ran on run 1's log"; fi
    # the figures, as the rehearsal printed them
    echo "rehearsal: $((t1 - t0)) s"
    grep -e "^data log1: " -e "^explain why: " -e "^  + effect" -e "^rehearsal:" "$T/run.out"
fi

echo "plc/rehearsal: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
