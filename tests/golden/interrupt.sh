#!/bin/sh
# Ctrl-C stops compare, identify's data and explain promptly: drl exits
# 130 and names the statement.  Not a measure of speed: the bound (20 s
# after the signal) is generous so that it holds with two busy processes
# on a 2-core machine; without the interrupt the explain below takes
# minutes.
#
#   DRL=build/drl sh tests/golden/interrupt.sh
here=$(dirname "$0")
. "$here/lib.sh"
T=$(mktemp -d) || exit 2
trap 'rm -rf "$T"' EXIT
pass=0 fail=0

# a long log and a large budget: explain runs for minutes unless stopped
cat >"$T/long.drl" <<'DRL'
use "thesis"
drill rig = drill { feed: single(lag1(gain = 1, tau = 0.8 s, delay = 0.1 s)),
                    rotary: single(lag1(gain = 1, tau = 1 s, delay = 0.05 s)) }
schedule feeds = steps { 0 s: 1200 psi, 60 s: 2000 psi, 120 s: 1500 psi,
                         180 s: 2600 psi, 240 s: 1000 psi }
schedule speeds = steps { 0 s: 60 rpm, 100 s: 95 rpm, 200 s: 75 rpm }
model truth = model { drill: rig, strata: bench, from: 0.1 ft,
  effects: [effect("gain", "rpm", g = 0.85)] }
model declared = model { drill: rig, strata: bench, from: 0.1 ft }
data log { model: truth, feed_cmd: feeds, rpm_cmd: speeds, duration: 300 s,
           noise: 0.005, seed: 3 }
explain why { model: declared, data: log, evals: 100000, max_effects: 5 }
DRL

# stop STATEMENT: run it, send SIGINT after a second, wait at most 20 s
stops() {
    what=$1
    "$DRL" run "$T/long.drl" >"$T/out" 2>"$T/err" &
    pid=$!
    sleep 1
    kill -INT "$pid" 2>/dev/null
    n=0
    while kill -0 "$pid" 2>/dev/null && [ "$n" -lt 200 ]; do
        sleep 0.1
        n=$((n + 1))
    done
    if kill -0 "$pid" 2>/dev/null; then
        kill -KILL "$pid" 2>/dev/null
        wait "$pid" 2>/dev/null
        echo "FAIL interrupt: $what still running 20 s after SIGINT"
        fail=$((fail + 1))
        return
    fi
    wait "$pid"
    rc=$?
    if [ "$rc" -eq 130 ] && grep -q "error: $what: interrupted" "$T/err"; then
        pass=$((pass + 1))
    else
        echo "FAIL interrupt: $what: exit $rc, $(head -n 1 "$T/err")"
        fail=$((fail + 1))
    fi
}
stops "explain why"

echo "interrupt: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
