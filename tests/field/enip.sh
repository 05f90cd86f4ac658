#!/bin/sh
# Field runs over EtherNet/IP on 127.0.0.1, with faults injected, as
# tests/field/run.sh does for Modbus: against `drl plc --proto enip` (the
# PLC killed, stalled, restarted; NaN, frozen, garbage and out-of-range
# values from --fault; SIGINT to the controller and the controller killed)
# and against tests/field/hostile_enip.py, a server written apart from drl
# (wrong session handle, wrong sender context, truncated frames, garbage,
# a stall, wrong service codes, type codes, status, PCCC transaction
# numbers and reply counts, stray replies, a forgotten session, a refused
# route, random bytes changed, NaN, a frozen heartbeat, a close after each
# reply).  Logix tags (field_enip.drl, routed to slot 0) and PCCC data
# files (field_enip_pccc.drl, direct) both.
#
# Timing as in run.sh: the plant and the controller run 5 times faster
# than real time with a 200 ms watchdog and a 30 ms answer time-out (40
# and 30 ms of wall time); faults come once the run has logged so many
# periods, or (hostile_enip.py) 0.7 s of wall time after the controller
# connected; trip bounds are judged in the periods the controller ran; a
# scenario that fails while the machine visibly did not keep time is run
# once more, saying so.  Every process runs under timeout.
. "$(dirname "$0")/../cli/lib.sh"
. "$(dirname "$0")/lib.sh"
# (starved: here any time-out in an event counts as a read unanswered)
UNANSWERED=time-out
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")" && pwd)
HOSTILE="$SRC/hostile_enip.py"
# this suite's ports: 26000-26899 (one per run of the suite; the self-check
# of hostile_enip.py takes 16 more)
# (FIELD_PORT: a port of the caller's choosing, for runs side by side)
PORT=${FIELD_PORT:-$((26000 + $$ % 900))}
PLC_T= PLC_PID=
# the PLC is a device of its own in the field, whose answers do not wait on
# what else this machine runs: its process gets a higher priority (where
# this user may give it: else nice says so and runs it as it is); the
# controller keeps its own, and its missed periods are counted
PRIO="nice -n -10"

# pid_of TPID: the process that `timeout` (pid TPID) runs: what a signal
# meant for the program must reach (5 s at most)
pid_of() {
    pn=0
    while [ $pn -lt 250 ]; do
        c=$(cat "/proc/$1/task/$1/children" 2>/dev/null)
        if [ -n "$c" ]; then echo "${c%% *}"; return 0; fi
        kill -0 "$1" 2>/dev/null || return 1
        pn=$((pn + 1))
        sleep 0.02
    done
    return 1
}

# start_plc [ARGS...]: drl plc over EtherNet/IP on $PORT, ready when it
# says so; PLC_PID is drl's own pid (for kill -9, SIGSTOP)
NPLC=0
start_plc() {
    NPLC=$((NPLC + 1))
    out="$T/plc.$NPLC.out"
    # bounded by its own clock too: 600 plant seconds are 2 minutes at 5x
    timeout 150 $PRIO "$DRL" plc --proto enip --enip-port "$PORT" --speed "${SPEED:-5}" \
        --duration 600 "$@" >"$out" 2>&1 &
    PLC_T=$!
    PLC_PID=$(pid_of "$PLC_T")
    listening "$out" "plc"
}
stop_plc() {
    if [ -n "$PLC_T" ]; then
        kill -CONT "$PLC_PID" 2>/dev/null
        kill "$PLC_PID" 2>/dev/null
        wait "$PLC_T" 2>/dev/null
    fi
    PLC_T= PLC_PID=
}
H=
stop_hostile() {
    [ -n "$H" ] && kill "$H" 2>/dev/null && wait "$H" 2>/dev/null
    H=
}
attempt_reset() { stop_plc; stop_hostile; }
trap 'stop_plc; stop_hostile; [ -n "$KEEP" ] || rm -rf "$T"' EXIT

# field NAME SCRIPT [--set ...]: the field run, its logs in $T/NAME/
field() {
    name=$1 fs=$2
    shift 2
    mkdir -p "$T/$name"
    timeout 60 "$DRL" run "$SRC/$fs" --out "$T/$name" --set port="$PORT" "$@" \
        >"$T/$name/out" 2>"$T/$name/err"
}

# field_bg NAME SCRIPT [--set ...]: the same in the background: FT the
# pid of its timeout (wait on it), F drl's own (signal it)
field_bg() {
    name=$1 fs=$2
    shift 2
    mkdir -p "$T/$name"
    timeout 60 "$DRL" run "$SRC/$fs" --out "$T/$name" --set port="$PORT" "$@" \
        >"$T/$name/out" 2>"$T/$name/err" &
    FT=$!
    F=$(pid_of "$FT")
}

# check NAME PYTHON: the logs read in pandas as `log` and `ev` (and what
# a hostile PLC received as `wr`); the code asserts (a failed assert
# prints and fails the test).  Whatever the scenario, no command in the
# log (nor, from hostile_enip.py, on the wire) is beyond the guard's limits.
check() {
    name=$1
    if "$PY" - "$T/$name/f.csv" "$T/$name/f.events.csv" "$T/$name/writes" <<PYEOF >"$T/$name/py" 2>&1
import os
import sys
import pandas as pd
sys.path.insert(0, "$SRC")
from fieldlog import load, first, missed, tripped_within
log, ev = load(sys.argv[1], sys.argv[2])
ev.detail = ev.detail.fillna("")
assert len(log) > 50, len(log)
assert log.feed_cmd.min() >= -1e-6 and log.feed_cmd.max() <= 4600 + 1e-6, log.feed_cmd.describe()
assert log.rpm_cmd.min() >= -1e-6 and log.rpm_cmd.max() <= 140 + 1e-6, log.rpm_cmd.describe()
wr = None
if os.path.exists(sys.argv[3]):
    wr = pd.read_csv(sys.argv[3], names=["t", "name", "value"])
    assert len(wr), "the hostile PLC received no write"
    for n, hi in (("feedsp", 4600), ("rpmsp", 140)):
        w = wr[wr.name == n].value
        assert len(w) and w.min() >= -1e-3 and w.max() <= hi + 1e-3, (n, w.describe())
$2
PYEOF
    then ok; grep '^note: ' "$T/$name/py" | sed "s/^/$name: /"
    else bad "$name: log check"; cat "$T/$name/py"; cat "$T/$name/out" "$T/$name/err"; fi
}

if ! "$PY" -c 'import pandas' 2>/dev/null; then
    bad "pandas missing (make deps installs python3-pandas)"
    exit 1
fi

# 0. the hostile server itself: each mode shows in one read of a client
# of its own (so that a run below that stays calm is drl's doing, not a
# fault that never came), and its own probe of the contract holds on it
# (all at once, each on a port of its own above $PORT)
hp=$PORT modes="good session context truncate garbage stall close freeze service type status extra tns count route expire"
k=0 hs=
for m in $modes; do
    k=$((k + 1))
    timeout 30 "$PY" "$HOSTILE" --port $((PORT + k)) --mode "$m" --at 0 --duration 20 \
        >"$T/self.$m" 2>&1 &
    hs="$hs $!"
done
k=0
for m in $modes; do
    k=$((k + 1))
    if listening "$T/self.$m" "hostile_enip.py --mode $m"; then
        got=$(timeout 5 "$PY" "$HOSTILE" --observe --port $((PORT + k)) 2>&1)
        [ "$got" = "$m" ] && ok || bad "hostile_enip.py --mode $m: a read saw '$got'"
    fi
done
for h in $hs; do kill "$h" 2>/dev/null; wait "$h" 2>/dev/null; done
timeout 10 "$PY" "$HOSTILE" --port "$hp" --duration 8 >"$T/self.probe" 2>&1 &
H=$!
if listening "$T/self.probe" "hostile_enip.py"; then
    timeout 10 "$PY" "$HOSTILE" --probe --port "$hp" >"$T/self.probe.out" 2>&1 &&
        ok || { bad "probe of hostile_enip.py"; cat "$T/self.probe.out"; }
fi
stop_hostile

# 1. drl plc's server read and written by that independent client: the
# tag and file maps, the errors and the session rules of the contract,
# routed through slot 1 and direct
start_plc
for slot in 1 -1; do
    timeout 10 "$PY" "$HOSTILE" --probe --port "$PORT" --slot "$slot" >"$T/probe.$slot" 2>&1 &&
        ok || { bad "probe of drl plc --proto enip (slot $slot)"; cat "$T/probe.$slot"; }
done
stop_plc

# 2. a calm run each way: no trip, every period written, the summary (at
# 2x, as run.sh's loop: what it pins is that nothing trips, and at 2x the
# watchdog's 200 ms are 100 ms of wall time, which a loaded machine does
# not miss)
s_calm() {
    SPEED=2 start_plc
    field "calm_$1" "$2" --set seconds=6s --set speed=2
    rc_is "calm_$1" $? 0
    stop_plc
    check "calm_$1" '
assert ev[ev.event.isin(["interlock", "fault", "reconnect"])].empty, ev.to_string()
run = log[log.t < 6]
assert (run.safe == 0).all() and run.written.all() and (run.fresh == 1).mean() > 0.95
d = run.depth.dropna()
assert d.iloc[-1] > d.iloc[0] + 0.1 and run.feed_cmd.max() > 1000, (d.iloc[0], d.iloc[-1])
# rpm read back in rpm (from N7 in tenths); the plant runs below its command
assert 80 < run.rpm[run.t > 3].min() and run.rpm.max() <= 130 + 1e-6, run.rpm.describe()
'
    grep -q "field run on .*127.0.0.1:$PORT" "$T/calm_$1/out" && ok || { bad "calm_$1: summary"; cat "$T/calm_$1/out"; }
}
attempt calm_logix 0 s_calm logix field_enip.drl
attempt calm_pccc 0 s_calm pccc field_enip_pccc.drl

# 3. the PLC killed mid-run: connection lost, the watchdog trips at once,
# no PLC comes back: a fault stop after give_up
s_killed() {
    start_plc
    field_bg "killed_$1" "$2" --set give=1s
    wait_rows "killed_$1" 100
    kill -9 "$PLC_PID"
    wait "$PLC_T" 2>/dev/null
    PLC_T= PLC_PID=
    wait $FT
    rc_is "killed_$1" $? 3
    check "killed_$1" '
lost = first("fault", "connection lost")
trip = first("interlock", "watchdog")
fresh = float(log[(log.fresh == 1) & (log.t <= lost)].t.iloc[-1])
tripped_within(fresh, trip, 0.2 + 0.02)
assert first("done", "no connection") >= fresh + 1 - 1e-9, (fresh, lost)
after = log[log.t > lost]
assert (after.written == 0).all() and (after.safe[after.t >= trip] == 1).all()
assert after.ctl_feed[after.t > trip].isna().all()
'
    grep -q "stopped at t = .*: no connection" "$T/killed_$1/err" && ok || { bad "killed_$1: message"; cat "$T/killed_$1/err"; }
}
attempt killed_logix 0 s_killed logix field_enip.drl

# 4. the PLC restarted: reconnect (a new session), then control only on
# fresh data (at 2x: the re-arm wants 0.5 s of unbroken fresh data, and at
# 5x the heartbeat moves every 2 ms of wall time, which a period late on a
# loaded machine reads twice)
s_restart() {
    SPEED=2 start_plc
    field_bg "restart_$1" "$2" --set seconds=12s --set speed=2
    wait_rows "restart_$1" 100
    kill -9 "$PLC_PID"
    wait "$PLC_T" 2>/dev/null
    PLC_T= PLC_PID=
    sleep 0.2
    SPEED=2 start_plc
    wait $FT
    rc_is "restart_$1" $? 0
    stop_plc
    check "restart_$1" '
lost = first("fault", "connection lost")
back = first("reconnect")
rearm = first("rearm")
assert lost < back < rearm, (lost, back, rearm)
gap = log[(log.t >= back) & (log.t < rearm)]
assert (gap.safe == 1).all() and gap.ctl_feed.isna().all()
fr = log[(log.t >= back) & (log.fresh == 1)]
assert rearm - float(fr.t.iloc[0]) >= 0.5 - 1e-9
before = log[(log.t < lost) & (log.written == 1)].feed_cmd.iloc[-1]
w = log[(log.t >= back) & (log.written == 1)].feed_cmd.iloc[0]
assert w <= before + 1e-6, (w, before)
assert (log[(log.t > rearm + 0.2) & (log.t < 12)].safe == 0).all()
'
}
attempt restart_pccc 0 s_restart pccc field_enip_pccc.drl

# 5. the PLC stalled (SIGSTOP: it accepts, it never answers), then back
s_stall() {
    start_plc
    field_bg "stall_$1" "$2" --set seconds=12s
    wait_rows "stall_$1" 100
    kill -STOP "$PLC_PID"
    sleep 0.3
    kill -CONT "$PLC_PID"
    wait $FT
    rc_is "stall_$1" $? 0
    stop_plc
    check "stall_$1" '
lost = first("fault", "connection lost")
trip = first("interlock", "watchdog")
fresh = float(log[(log.fresh == 1) & (log.t < lost)].t.iloc[-1])
# a 30 ms answer time-out is 150 ms of run time at 5x
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
assert first("rearm") > first("reconnect")
'
}
attempt stall_logix 1 s_stall logix field_enip.drl

# 6. bad values from --fault, each tripping its own check; on_trip stop:
# exit 3, the safe ramp from the period of the trip
s_bad() {
    start_plc --fault "$fault"
    field "$name" "$fs" --set policy=stop --set seconds=20s
    rc_is "$name" $? 3
    stop_plc
    check "$name" "
trip = first('interlock', '$text')
rows = log[log.t >= trip]
assert rows.safe.iloc[0] == 1 and rows.written.iloc[0] == 1
d = rows.feed_cmd.diff().dropna()
rate = d / rows.t.diff().dropna()
assert (d <= 1e-6).all() and (rate >= -2000 - 1e-3).all(), rate.min()
assert rows.feed_cmd.iloc[-1] == 0 or rows.t.iloc[-1] - trip >= 3 - 0.02
assert trip < 4 + 1 + 0.5, trip
assert first('done', 'interlock') >= trip
"
}
for f in "garbage_logix|field_enip.drl|garbage@4|sensor" \
         "range_pccc|field_enip_pccc.drl|range:prot@4|out of range: prot" \
         "frozen_logix|field_enip.drl|freeze:rn@4|frozen: rn" \
         "nan_pccc|field_enip_pccc.drl|nan:prot@4|NaN or infinite: prot"; do
    name=${f%%|*}
    rest=${f#*|}
    fs=${rest%%|*}
    rest=${rest#*|}
    fault=${rest%|*}
    text=${rest##*|}
    attempt "$name" 0 s_bad
done

# 7. SIGINT to the controller: operator stop, the safe ramp, exit 130;
# in control the Enable tag is set (status bit 1), after it cleared
s_sigint() {
    start_plc
    field_bg sigint field_enip.drl --set seconds=60s
    wait_rows sigint 200
    timeout 5 "$PY" "$HOSTILE" --read Status,Enable --port "$PORT" >"$T/sigint/st1" 2>&1
    kill -INT "$F"
    wait $FT
    rc_is sigint $? 130
    timeout 5 "$PY" "$HOSTILE" --read Status,Enable --port "$PORT" >"$T/sigint/st2" 2>&1
    stop_plc
    if grep -q '^Status 3$' "$T/sigint/st1" && grep -q '^Status 1$' "$T/sigint/st2" &&
        grep -q '^Enable 0$' "$T/sigint/st2"; then
        ok
    else
        bad "sigint: enable (status 3 in control, 1 after)"; cat "$T/sigint/st1" "$T/sigint/st2"
    fi
    check sigint '
stop = first("stop", "operator")
rows = log[log.t >= stop]
assert (rows.safe == 1).all() and (rows.written == 1).all()
assert rows.feed_cmd.iloc[-1] == 0, rows.feed_cmd.iloc[-1]
assert log.t.iloc[-1] < 60
'
    grep -q "operator stop at t = " "$T/sigint/err" && ok || { bad "sigint: message"; cat "$T/sigint/err"; }
}
attempt sigint 0 s_sigint

# 8. the controller killed (-9): the logs are valid CSV up to the end
s_killed9() {
    start_plc
    field_bg "killed9_$1" "$2" --set seconds=60s
    wait_rows "killed9_$1" 200
    kill -9 "$F"
    wait $FT 2>/dev/null
    stop_plc
    check "killed9_$1" '
assert len(log) > 100 and not log.isna().t.any()
assert log.shape[1] == 16 and log.dropna(subset=["t", "feed_cmd", "safe", "late_ms"]).shape[0] == len(log)
with open(sys.argv[1], "rb") as f:
    assert f.read().endswith(b"\n")
with open(sys.argv[2], "rb") as f:
    assert f.read().endswith(b"\n")
'
}
attempt killed9_logix 0 s_killed9 logix field_enip.drl
attempt killed9_pccc 0 s_killed9 pccc field_enip_pccc.drl

# 9. hostile_enip.py: well-behaved for 0.7 s of wall time (3.5 s of run time)
# from the controller's connection, then misbehaving; what it received is
# in $T/NAME/writes.
# hostile NAME MODE SCRIPT [--set ...]: the run's logs in $T/NAME/
hostile() {
    hn=$1 hm=$2 hs=$3
    shift 3
    mkdir -p "$T/$hn"
    timeout 40 $PRIO "$PY" "$HOSTILE" --port "$PORT" --mode "$hm" --at 0.7 --duration 30 \
        --writes "$T/$hn/writes" >"$T/$hn/plc" 2>&1 &
    H=$!
    listening "$T/$hn/plc" "$hn: hostile_enip.py"
    timeout 60 "$DRL" run "$SRC/$hs" --out "$T/$hn" --set port="$PORT" "$@" \
        >"$T/$hn/out" 2>"$T/$hn/err"
    rc=$?
    stop_hostile
    return $rc
}

# replies that do not match their request, or that never arrive whole: the
# link is lost, the watchdog trips within its period plus the answer
# time-out of the last fresh data, and on_trip stop ends the run: exit 3
s_hostile_lost() {
    hostile "hostile_$name" "$mode" "$fs" --set policy=stop --set seconds=20s
    rc_is "hostile_$name" $? 3
    check "hostile_$name" "
lost = first('fault', 'connection lost')
import re
d = ev[(ev.event == 'fault') & (ev.t == lost)].detail.iloc[0]
assert re.search(r'$text', d), ('the fault is not named', d)
trip = first('interlock', 'watchdog')
fresh = float(log[(log.fresh == 1) & (log.t <= lost)].t.iloc[-1])
assert 2 < lost < 7, lost
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
assert first('done', 'interlock') >= trip
assert (log[log.t >= trip].safe == 1).all()
"
}
for f in "session|session|field_enip.drl|session" \
         "context|context|field_enip.drl|sender context" \
         "truncate|truncate|field_enip_pccc.drl|did not arrive whole" \
         "garbage|garbage|field_enip.drl|." \
         "service|service|field_enip_pccc.drl|service 0x" \
         "type|type|field_enip.drl|reads as" \
         "extra|extra|field_enip.drl|answer no request" \
         "tns|tns|field_enip_pccc.drl|TNS" \
         "count|count|field_enip.drl|replies, not" \
         "expire|expire|field_enip_pccc.drl|status 0x0064" \
         "stall|stall|field_enip.drl|no reply within the time-out"; do
    name=${f%%|*}
    rest=${f#*|}
    mode=${rest%%|*}
    rest=${rest#*|}
    fs=${rest%%|*}
    text=${rest#*|}
    case $mode in truncate | stall | garbage) silent=1 ;; *) silent=0 ;; esac
    attempt "hostile_$name" "$silent" s_hostile_lost
done

# a frozen heartbeat on a link that answers: the read the watchdog's
# expiry cuts short is no lost PLC (its reply is owed, taken in by the
# next request): the trip within the watchdog, one time-out and a period
# of the last fresh data, and no reconnect
NOLOST='
assert ev[ev.detail.str.contains("connection lost")].empty, ev.to_string()
assert ev[ev.event == "reconnect"].empty, ev.to_string()
assert ev.detail.str.contains("the watchdog expired before the reply").any(), ev.to_string()
fresh = float(log[(log.fresh == 1) & (log.t < trip)].t.iloc[-1])
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
'
# a refused route refuses the writes too, every period: logged as a read's
# faults are, a new one at once, the same again at most once a second of
# run time with how many were not logged, and with its extended status
WLIMIT='
wf = ev[(ev.event == "fault") & ev.detail.str.startswith("write: ")]
assert len(wf), ev.to_string()
assert wf.detail.str.contains("extended 0x0312", regex=False).all(), wf.to_string()
t1 = float(wf.t.iloc[0])
span = float(log.t.iloc[-1]) - t1
assert len(wf) <= span + 2, (len(wf), span, wf.to_string())
# each message at most once a second (a new one comes at once: the
# feed and rpm refusals may both open the stretch)
msg = wf.detail.str.replace(r" \((it|the one before) came \d+ times? more, not logged\)$", "", regex=True)
assert (wf.t.groupby(msg).diff().dropna() >= 1 - 1e-6).all(), wf.to_string()
n = wf.detail.str.extract(r"(\d+) times? more, not logged")[0].dropna().astype(int)
assert len(n) and n.sum() >= 20, wf.to_string()
assert (log[log.t > t1].written == 0).all()
assert ev[ev.detail.str.contains("connection lost")].empty, ev.to_string()
'
# a drill that answers but gives no fresh data: give_up ends the run (a
# close after each reply: no connection or no fresh data, as the last
# reconnect went)
s_hostile_dead() {
    case $name in freeze*) more=$NOLOST ;; route) more=$WLIMIT ;; *) more= ;; esac
    hostile "hostile_$name" "$mode" "$fs" --set give=1s --set seconds=20s
    rc_is "hostile_$name" $? 3
    check "hostile_$name" "
assert ev.detail.str.contains(r'$text').any(), ev.to_string()
e = ev[(ev.event == 'done') & ev.detail.str.contains(r'$end')]
assert len(e), ev.to_string()
done = float(e.t.iloc[0])
# the trip that stood (one before it, on a loaded machine, re-armed)
w = ev[(ev.event == 'interlock') & ev.detail.str.contains('watchdog') & (ev.t <= done)]
trip = float(w.t.iloc[-1])
assert 2 < trip < done <= trip + 1 + 3 + 0.5, (trip, done)
assert (log[log.t >= trip].safe == 1).all()
$more
"
}
for f in "freeze|freeze|field_enip.drl|no fresh data|no fresh data" \
         "freeze_pccc|freeze|field_enip_pccc.drl|no fresh data|no fresh data" \
         "close|close|field_enip_pccc.drl|closed the connection|no connection|no fresh data" \
         "status|status|field_enip.drl|CIP status 0x08|no fresh data" \
         "route|route|field_enip.drl|Unconnected Send to slot 0 failed: status 0x01 \(connection failure, extended 0x0312\)|no fresh data"; do
    name=${f%%|*}
    rest=${f#*|}
    mode=${rest%%|*}
    rest=${rest#*|}
    fs=${rest%%|*}
    rest=${rest#*|}
    text=${rest%%|*}
    end=${rest#*|}
    attempt "hostile_$name" 0 s_hostile_dead
done

# replies with random bytes changed: whatever the client makes of each
# (most are refused, a few pass their checks with garbage values), it does
# not crash, no command goes past the guard's limits, and from the first
# fault on the guard stays in the safe action
s_hostile_mutate() {
    hostile hostile_mutate mutate field_enip.drl --set seconds=12s
    rc_is hostile_mutate $? 0
    if grep -q "Sanitizer\|runtime error" "$T/hostile_mutate/err"; then
        bad "hostile_mutate: the sanitizers spoke"; head -n 20 "$T/hostile_mutate/err"
    else ok; fi
    check hostile_mutate '
f = ev[(ev.event == "fault") | (ev.event == "interlock")]
assert len(f) >= 3, ev.to_string()
t0 = float(f.t.iloc[0])
assert 2 < t0 < 7, t0
fresh = float(log[(log.fresh == 1) & (log.t <= t0)].t.iloc[-1])
trip = float(ev[(ev.event == "interlock") & (ev.t >= t0 - 1e-9)].t.iloc[0])
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
assert (log[(log.t >= trip) & (log.t < 12)].safe == 1).all()
'
}
attempt hostile_mutate 0 s_hostile_mutate

# NaN from a peer not drl's: the guard names the signal
s_hostile_nan() {
    hostile "hostile_nan_$1" nan "$2" --set policy=stop --set seconds=20s
    rc_is "hostile_nan_$1" $? 3
    check "hostile_nan_$1" '
trip = first("interlock", "NaN or infinite: prot")
assert 2 < trip < 7, trip
assert (log[log.t >= trip].safe == 1).all()
'
}
attempt hostile_nan_logix 0 s_hostile_nan logix field_enip.drl
attempt hostile_nan_pccc 0 s_hostile_nan pccc field_enip_pccc.drl

echo "enip field tests: $pass passed, $fail failed, $retries retried"
[ "$fail" -eq 0 ]
