# lib.sh - what the field suites (run.sh, enip.sh) and the rehearsal
# (tests/plc/rehearsal.sh) share: waiting for a server and for a run's
# periods, and the one rerun of a scenario the machine starved.  Sourced
# after tests/cli/lib.sh (bad, ok, $T); starved wants $PY.
UNANSWERED="no reply within the time-out"

# listening OUT WHAT [N]: wait (N times 50 ms, 5 s unless told) for a server
# to say it listens
listening() {
    i=0
    while ! grep -q listening "$1" 2>/dev/null; do
        i=$((i + 1))
        if [ $i -gt "${3:-100}" ]; then bad "$2 did not start"; cat "$1"; return 1; fi
        sleep 0.05
    done
}

# wait_rows NAME N: wait (20 s at most) for the run NAME to log N periods
wait_rows() {
    i=0
    # (the log is made by the run: not there yet, no rows yet)
    while ! [ -f "$T/$1/f.csv" ] || [ "$(wc -l <"$T/$1/f.csv")" -le "$2" ]; do
        i=$((i + 1))
        if [ $i -gt 400 ]; then bad "$1: the run did not log $2 periods in 20 s"; return 1; fi
        sleep 0.05
    done
}

# starved NAME SILENT: 0 when the run NAME shows that the machine did not
# keep time (why in $why): the controller missed periods, or (SILENT 0:
# the PLC was not told to be silent) a read went unanswered (an event
# whose detail holds $UNANSWERED)
starved() {
    why=$("$PY" - "$T/$1/f.events.csv" "$2" "$UNANSWERED" <<'PYEOF' 2>/dev/null
import sys
import pandas as pd
ev = pd.read_csv(sys.argv[1])
ev.detail = ev.detail.fillna("")
o = ev[ev.event == "overrun"]
w = []
if len(o):
    n = o.detail.str.extract(r"(\d+)")[0].astype(int).sum()
    w.append("the controller missed %d control periods (overruns at t = %s s)"
             % (n, ", ".join("%.2f" % t for t in o.t[:5])))
q = ev[ev.detail.str.contains(sys.argv[3])]
if sys.argv[2] == "0" and len(q):
    w.append("a PLC not told to be silent did not answer within the time-out at t = %.2f s"
             % q.t.iloc[0])
print("; ".join(w))
PYEOF
)
    [ -n "$why" ]
}

# attempt NAME SILENT FUNC [ARGS...]: the scenario FUNC, whose logs are in
# $T/NAME; run once more when it failed and the machine did not keep time
# (ONLY=REGEX runs only the scenarios whose names match, for a developer);
# attempt_reset, the suite's, stops what the first run left running
retries=0
attempt() {
    an=$1 silent=$2
    shift 2
    if [ -n "${ONLY:-}" ] && ! echo "$an" | grep -qE "$ONLY"; then return 0; fi
    p0=$pass f0=$fail sv_name=${name:-}
    "$@" >"$T/attempt.out" 2>&1
    if [ "$fail" -gt "$f0" ] && starved "$an" "$silent"; then
        retries=$((retries + 1))
        echo "retry: $an: $((fail - f0)) check(s) failed while $why; once more (its first output, set aside:)"
        sed 's/^/retry: | /' "$T/attempt.out" | head -n 40
        pass=$p0 fail=$f0 name=$sv_name
        attempt_reset
        rm -rf "$T/$an"
        "$@"
        [ "$fail" -gt "$f0" ] && echo "retry: $an: failed again" || echo "retry: $an: passed on its second run"
    else
        cat "$T/attempt.out"
    fi
}

# rc_is NAME RC WANT: the scenario NAME exited as it should
rc_is() {
    if [ "$2" -eq "$3" ]; then ok; else bad "$1: exit $2, expected $3"; cat "$T/$1/out" "$T/$1/err"; fi
}
