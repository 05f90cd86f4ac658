#!/bin/sh
# suites.sh LABEL SUITE... - run every suite, whatever the ones before did,
# and end with one line for all of them:
#   check: 19 suites, 18 passed, 1 failed (field); 1043 tests
# exiting 1 when any failed (0 otherwise).  A SUITE is a shell script
# (tests/cli/hostile.sh, named cli/hostile; tests/field/run.sh, named
# field), run with sh, or NAME=COMMAND, run with sh -c.  Each gets a
# '=== NAME' header and a closing line with its exit status, its tests
# and its wall time; the output of each is kept in $SUITES_LOGS/NAME.log
# (a fresh folder when unset) and, for those that failed, their FAIL lines
# (or their last lines) are shown again above the summary.  The tests are
# counted from what the suites print: "X: P passed, F failed" lines (what
# follows a comma aside) and
# cmocka's "[==========] N test(s) run.".
#
# A SUITE written beside:SUITE runs in a second lane, beside the others
# (in order among its own kind): the suites that wait on the wall clock
# (field runs paced against a PLC process) cost little CPU, so the two
# lanes take the time of the longer rather than of both.  Such a suite's
# output goes to its log only, and its closing line comes when it ends;
# each of them must pass on a machine busy with the other lane, as every
# timed suite must.
[ $# -ge 1 ] || { echo "usage: suites.sh LABEL SUITE..." >&2; exit 64; }
label=$1
shift
logs=${SUITES_LOGS:-}
if [ -z "$logs" ]; then
    logs=$(mktemp -d)
    trap 'rm -rf "$logs"' EXIT
fi
mkdir -p "$logs" || exit 74
rm -f "$logs"/*.log "$logs"/*.rc "$logs/summary"

now() { date +%s; }
# tests NAME.log: how many tests a suite's output reports
tests_in() {
    awk '
        match($0, /: [0-9]+ passed, [0-9]+ failed(,|$)/) {
            split(substr($0, RSTART + 2), w, " "); n += w[1] + w[3]; next }
        /^\[==========\] [0-9]+ test\(s\) run\.$/ { n += $2 }
        END { print n + 0 }' "$1"
}

# run_one SUITE QUIET: one suite, its log, its closing line, its row in
# the summary file (QUIET: its output to the log only)
run_one() {
    s=$1
    case $s in
    *=*)
        name=${s%%=*}
        cmd=${s#*=}
        ;;
    *)
        # tests/AREA/run.sh is AREA, tests/AREA/X.sh is AREA/X
        name=${s#tests/}
        name=${name%.sh}
        name=${name%/run}
        cmd="sh $s"
        ;;
    esac
    log="$logs/$(echo "$name" | tr / -).log"
    [ "$2" = 1 ] || echo "=== $name"
    t0=$(now)
    # the suite's status through a file: a pipe would give tee's
    if [ "$2" = 1 ]; then
        { sh -c "$cmd" >"$log" 2>&1; echo $? >"$log.rc"; } </dev/null
    else
        { sh -c "$cmd" 2>&1; echo $? >"$log.rc"; } | tee "$log"
    fi
    rc=$(cat "$log.rc" 2>/dev/null || echo 70)
    dt=$(($(now) - t0))
    n=$(tests_in "$log")
    [ "$2" = 1 ] && where=" (beside)" || where=
    if [ "$rc" -eq 0 ]; then
        echo "=== $name: passed ($n tests, $dt s)$where"
    else
        echo "=== $name: FAILED, exit $rc ($n tests, $dt s)$where"
    fi
    echo "$name $rc $n $dt" >>"$logs/summary"
}

beside=
for s in "$@"; do
    case $s in beside:*) beside="$beside ${s#beside:}" ;; esac
done
lane=
if [ -n "$beside" ]; then
    # (word splitting on purpose: suite names hold no blanks)
    ( for s in $beside; do run_one "$s" 1; done ) &
    lane=$!
fi
for s in "$@"; do
    case $s in beside:*) continue ;; esac
    run_one "$s" 0
done
[ -n "$lane" ] && wait "$lane"

# the tally, from both lanes' rows (in the order they ended)
nsuite=0 npass=0 failed= total=0
while read -r name rc n dt; do
    nsuite=$((nsuite + 1))
    total=$((total + n))
    if [ "$rc" -eq 0 ]; then npass=$((npass + 1)); else failed="$failed $name"; fi
done <"$logs/summary"
# a suite that left no row (its lane killed) is a failure, not a pass
lost=$(($# - nsuite))
[ "$lost" -gt 0 ] || lost=0
nsuite=$((nsuite + lost))

nfail=$((nsuite - npass))
if [ $nfail -gt 0 ]; then
    [ "$lost" -gt 0 ] && failed="$failed $lost-without-a-result"
    echo
    for name in $failed; do
        log="$logs/$(echo "$name" | tr / -).log"
        if [ -n "${SUITES_LOGS:-}" ]; then echo "--- $name failed (its output: $log):"
        else echo "--- $name failed:"; fi
        [ -f "$log" ] || { echo "(no log)"; continue; }
        if grep -q '^FAIL' "$log"; then grep '^FAIL' "$log" | head -n 20; else tail -n 10 "$log"; fi
    done
    echo
    names=$(echo $failed | sed 's/ /, /g')
    echo "$label: $nsuite suites, $npass passed, $nfail failed ($names); $total tests"
    exit 1
fi
echo "$label: $nsuite suites, $npass passed, 0 failed; $total tests"
exit 0
