#!/bin/sh
# Field runs against a real drl plc process on 127.0.0.1 (a Modbus TCP
# server), with faults injected: the PLC killed, stalled, restarted,
# garbage, out-of-range, frozen and NaN registers, SIGINT to the
# controller, the controller killed.  Every process runs under timeout;
# the plant and the controller run 5 times faster than real time, with a
# 200 ms watchdog and a 30 ms answer time-out (for all of a period's reads
# together): 40 and 30 ms of wall time, room for ASan.
#
# On a loaded machine: faults are injected once the run has logged so many
# periods (not after a sleep), the hostile PLC misbehaves from the
# controller's connection on, and the trip bounds are judged in the
# periods the controller ran (a period it missed, an overrun in its event
# log, is one in which it could not act: the bound is that no period it
# ran past the bound was out of the safe action).  A scenario that fails
# while the machine visibly did not keep time (the controller's overruns,
# or a PLC not told to be silent that did not answer within the time-out)
# is run once more, saying so; a second failure stands.
. "$(dirname "$0")/../cli/lib.sh"
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")" && pwd)
# (FIELD_PORT: a port of the caller's choosing, for runs side by side)
PORT=${FIELD_PORT:-$((21000 + $$ % 20000))}
PLC_PID=

# start_plc [ARGS...]: a virtual PLC on $PORT, ready when it says so
NPLC=0
start_plc() {
    NPLC=$((NPLC + 1))
    out="$T/plc.$NPLC.out"
    # bounded by its own clock: 600 plant seconds are 2 minutes at 5x
    "$DRL" plc --port "$PORT" --speed "${SPEED:-5}" --duration 600 "$@" >"$out" 2>&1 &
    PLC_PID=$!
    listening "$out" "plc"
}
stop_plc() {
    [ -n "$PLC_PID" ] && kill "$PLC_PID" 2>/dev/null && wait "$PLC_PID" 2>/dev/null
    PLC_PID=
}
attempt_reset() { stop_plc; }
trap 'stop_plc; [ -n "$KEEP" ] || rm -rf "$T"' EXIT

# field NAME [--set ...]: the field run, its logs in $T/NAME/
field() {
    name=$1
    shift
    mkdir -p "$T/$name"
    timeout 60 "$DRL" run "$SRC/field.drl" --out "$T/$name" --set port="$PORT" "$@" \
        >"$T/$name/out" 2>"$T/$name/err"
}

# field_bg NAME [--set ...]: the same in the background, F its pid (the
# run is bounded by its own 'until' and the guard's finish)
field_bg() {
    name=$1
    shift
    mkdir -p "$T/$name"
    "$DRL" run "$SRC/field.drl" --out "$T/$name" --set port="$PORT" "$@" \
        >"$T/$name/out" 2>"$T/$name/err" &
    F=$!
}

# check NAME PYTHON: the logs read in pandas as `log` and `ev`; the code
# asserts (a failed assert prints and fails the test)
check() {
    name=$1
    if "$PY" - "$T/$name/f.csv" "$T/$name/f.events.csv" <<PYEOF >"$T/$name/py" 2>&1
import sys
import pandas as pd
sys.path.insert(0, "$SRC")
from fieldlog import load, first, missed, tripped_within
log, ev = load(sys.argv[1], sys.argv[2])
$2
PYEOF
    then ok; grep '^note: ' "$T/$name/py" | sed "s/^/$name: /"
    else bad "$name: log check"; cat "$T/$name/py"; cat "$T/$name/out" "$T/$name/err"; fi
}

if ! "$PY" -c 'import pandas' 2>/dev/null; then
    bad "pandas missing (make deps installs python3-pandas)"
    exit 1
fi

# 1. closed loop: the Section 7.4 run through Modbus, as in process (at
# 2x: what it pins is the loop, not the watchdog, and at 2x the watchdog's
# 200 ms are 100 ms of wall time, which a loaded machine does not miss)
s_loop() {
SPEED=2 start_plc
field loop --set seconds=120s --set depth_goal=5ft --set speed=2
rc_is loop $? 0
stop_plc
"$DRL" run "$SRC/../../examples/thesis-7-4.drl" --out "$T/loop" --only sec7_4 >/dev/null 2>&1
check loop '
ref = pd.read_csv(sys.argv[1].replace("f.csv", "sec7_4.csv"))
run = log[log.t <= float(log[log.depth >= 5].t.iloc[0])]
def switch_depth(d, k):
    m = d["mode"].to_numpy()
    i = [j for j in range(1, len(m)) if m[j] != m[j - 1]]
    return float(d.depth.iloc[i[k]])
# the switches: 3 in both, at the same depths within 0.01 ft
assert (run["mode"].diff().abs() > 0).sum() == 3, run["mode"].diff().abs().sum()
for k in range(3):
    assert abs(switch_depth(run, k) - switch_depth(ref, k)) < 0.01, (k, switch_depth(run, k), switch_depth(ref, k))
# peaks within 1 %, time to 5 ft within 1 %
for c in ["prot", "rn", "feed"]:
    assert abs(run[c].max() - ref[c].max()) <= 0.01 * ref[c].max(), (c, run[c].max(), ref[c].max())
assert abs(run.t.iloc[-1] - ref.t.iloc[-1]) <= 0.01 * ref.t.iloc[-1], (run.t.iloc[-1], ref.t.iloc[-1])
assert run.safe.sum() == 0 and run.written.all()
assert ev[ev.event == "interlock"].empty, ev.to_string()
'
grep -q "field run on modbus 127.0.0.1:$PORT" "$T/loop/out" && ok || { bad "loop: summary"; cat "$T/loop/out"; }
}
attempt loop 0 s_loop

# 2. the PLC killed mid-run: connection lost, the watchdog trips at once,
# no PLC comes back: a fault stop after give_up
s_killed() {
start_plc
field_bg killed --set give=1s
wait_rows killed 100
kill -9 "$PLC_PID"
wait "$PLC_PID" 2>/dev/null
PLC_PID=
wait $F
rc_is killed $? 3
check killed '
lost = first("fault", "connection lost")
trip = first("interlock", "watchdog")
# (the loss may come at the write of a period whose read was fresh)
fresh = float(log[(log.fresh == 1) & (log.t <= lost)].t.iloc[-1])
# the watchdog and one period
tripped_within(fresh, trip, 0.2 + 0.02)
# give_up counts from the last answer (periods missed after it included)
assert first("done", "no connection") >= fresh + 1 - 1e-9, (fresh, lost)
after = log[log.t > lost]
assert (after.written == 0).all() and (after.safe[after.t >= trip] == 1).all()
# the safe ramp on the commands: down at 2000 psi/s at most, none from the controller
assert after.ctl_feed[after.t > trip].isna().all()
'
grep -q "stopped at t = .*: no connection" "$T/killed/err" && ok || { bad "killed: message"; cat "$T/killed/err"; }
}
attempt killed 0 s_killed

# 3. the PLC restarted: reconnect, then control only on fresh data
s_restart() {
start_plc
field_bg restart --set seconds=12s
wait_rows restart 100
kill -9 "$PLC_PID"
wait "$PLC_PID" 2>/dev/null
sleep 0.2
start_plc
wait $F
rc_is restart $? 0
stop_plc
check restart '
lost = first("fault", "connection lost")
back = first("reconnect")
rearm = first("rearm")
assert lost < back < rearm, (lost, back, rearm)
# from the reconnect to the re-arm: the safe action only, and re-armed
# only after 0.5 s of fresh data
gap = log[(log.t >= back) & (log.t < rearm)]
assert (gap.safe == 1).all() and gap.ctl_feed.isna().all()
fr = log[(log.t >= back) & (log.fresh == 1)]
assert rearm - float(fr.t.iloc[0]) >= 0.5 - 1e-9
# the first command written after the reconnect is the ramped one, not
# the one of the controller: at most what was written before the loss
before = log[(log.t < lost) & (log.written == 1)].feed_cmd.iloc[-1]
w = log[(log.t >= back) & (log.written == 1)].feed_cmd.iloc[0]
assert w <= before + 1e-6, (w, before)
assert (log[(log.t > rearm + 0.2) & (log.t < 12)].safe == 0).all()
'
}
attempt restart 0 s_restart

# 4. the PLC stalled (SIGSTOP: it accepts, it never answers), then back
s_stall() {
start_plc
field_bg stall --set seconds=12s
wait_rows stall 100
kill -STOP "$PLC_PID"
sleep 0.3
kill -CONT "$PLC_PID"
wait $F
rc_is stall $? 0
stop_plc
check stall '
lost = first("fault", "connection lost")
trip = first("interlock", "watchdog")
fresh = float(log[(log.fresh == 1) & (log.t < lost)].t.iloc[-1])
# a 30 ms answer time-out is 150 ms of run time at 5x: the trip comes
# within the watchdog plus one time-out and one period of the last data
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
assert first("rearm") > first("reconnect")
'
}
attempt stall 1 s_stall

# 5-8. bad registers, each tripping its own check; on_trip stop: exit 3
s_bad() {
    start_plc --fault "$fault"
    field "$name" --set policy=stop --set seconds=20s
    rc_is "$name" $? 3
    stop_plc
    check "$name" "
trip = first('interlock', '$text')
rows = log[log.t >= trip]
# the safe command goes out in the period of the trip: written, ramping
assert rows.safe.iloc[0] == 1 and rows.written.iloc[0] == 1
# (rate per second of run time: an overrun period makes a longer step)
d = rows.feed_cmd.diff().dropna()
rate = d / rows.t.diff().dropna()
assert (d <= 1e-6).all() and (rate >= -2000 - 1e-3).all(), rate.min()
assert rows.feed_cmd.iloc[-1] == 0 or rows.t.iloc[-1] - trip >= 3 - 0.02
assert first('done', 'interlock') >= trip
"
}
for f in "garbage|garbage@4|sensor" "range|range:prot@4|out of range: prot" \
         "frozen|freeze:prot@4|frozen: prot" "nan|nan:rn@4|NaN or infinite: rn"; do
    name=${f%%|*}
    rest=${f#*|}
    fault=${rest%|*}
    text=${rest##*|}
    attempt "$name" 0 s_bad
done

# 9. SIGINT to the controller: operator stop, the safe ramp, exit 130
s_sigint() {
start_plc
field_bg sigint --set seconds=60s
wait_rows sigint 200
# in control: the enable coil is set, the PLC mirrors it in status bit 1
mbpoll -m tcp -0 -1 -q -p "$PORT" -t 3 -r 19 127.0.0.1 >"$T/sigint/st1" 2>&1
kill -INT $F
wait $F
rc_is sigint $? 130
mbpoll -m tcp -0 -1 -q -p "$PORT" -t 3 -r 19 127.0.0.1 >"$T/sigint/st2" 2>&1
stop_plc
if grep -q '^\[19\]:[[:space:]]*3$' "$T/sigint/st1" && grep -q '^\[19\]:[[:space:]]*1$' "$T/sigint/st2"; then
    ok
else
    bad "sigint: enable coil (status 3 in control, 1 after)"; cat "$T/sigint/st1" "$T/sigint/st2"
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

# 10. the controller killed (-9): the logs are valid CSV up to the end
s_killed9() {
start_plc
field_bg killed9 --set seconds=60s
wait_rows killed9 200
kill -9 $F
wait $F 2>/dev/null
stop_plc
check killed9 '
assert len(log) > 100 and not log.isna().t.any()
assert log.shape[1] == 16 and log.dropna(subset=["t", "feed_cmd", "safe", "late_ms"]).shape[0] == len(log)
with open(sys.argv[1], "rb") as f:
    assert f.read().endswith(b"\n")
'
}
attempt killed9 0 s_killed9

# 11. scaled uint16 points, written and read in the signals' units (at
# 2x, as the loop: no trip may come in its 20 s)
s_u16() {
SPEED=2 start_plc
mkdir -p "$T/u16"
timeout 60 "$DRL" run "$SRC/field_uint16.drl" --out "$T/u16" --set port="$PORT" --set speed=2 \
    >"$T/u16/out" 2>"$T/u16/err"
rc_is u16 $? 0
stop_plc
check u16 '
late = log[log.t > 10]
# rpm in rpm (not x10, not per second), rn in in/rev, depth in ft
assert 100 < late.rpm.max() < 131 and 100 < late.rpm_cmd.max() <= 130, late.rpm.max()
assert 0.2 < late.rn.max() < 1 and 0.2 < late.depth.max() < 5, (late.rn.max(), late.depth.max())
assert 1000 < late.prot.max() < 4000 and (log.safe[log.t < 20] == 0).all()
'
}
attempt u16 0 s_u16

# 12. an independent Modbus client (Debian mbpoll) reads the map
if command -v mbpoll >/dev/null 2>&1; then
    start_plc
    sleep 0.3
    mbpoll -m tcp -0 -1 -q -p "$PORT" -t 3:float -B -r 0 -c 9 127.0.0.1 >"$T/mbpoll" 2>&1 &&
        mbpoll -m tcp -0 -1 -q -p "$PORT" -t 3 -r 18 -c 8 127.0.0.1 >>"$T/mbpoll" 2>&1 &&
        mbpoll -m tcp -0 -1 -q -p "$PORT" -t 4:float -B -r 0 127.0.0.1 500 130 >>"$T/mbpoll" 2>&1 &&
        sleep 0.3 &&
        mbpoll -m tcp -0 -1 -q -p "$PORT" -t 3:float -B -r 14 -c 2 127.0.0.1 >>"$T/mbpoll" 2>&1
    rc=$?
    stop_plc
    if [ $rc -eq 0 ] && "$PY" - "$T/mbpoll" <<'PYEOF'
import re, sys
v = {}
for line in open(sys.argv[1]):
    m = re.match(r"\[(\d+)\]:\s+(\S+)", line.strip())
    if m: v.setdefault(int(m.group(1)), []).append(float(m.group(2)))
t, depth = v[0][0], v[2][0]
assert t > 0 and abs(depth - 0.1) < 1e-6, (t, depth)          # float32 ABCD
assert v[18][0] > 0 and v[19][0] == 1                          # heartbeat, running
assert abs(v[23][0] - 10) <= 1                                 # depth x 100
assert v[14][-1] == 500 and v[16][-1] == 130                   # set-points echoed
PYEOF
    then ok; else bad "mbpoll reads the register map"; cat "$T/mbpoll"; fi
else
    bad "mbpoll missing (make deps installs it)"
fi

# 13. a hostile PLC (tests/field/hostile_plc.py, written apart from drl):
# well-behaved for 1 s of wall time (5 s of run time) from the controller's
# connection, then misbehaving.
# hostile NAME MODE SCRIPT [--set ...]: the run's logs in $T/NAME/
hostile() {
    hn=$1 hm=$2 hs=$3
    shift 3
    mkdir -p "$T/$hn"
    "$PY" "$SRC/hostile_plc.py" --port "$PORT" --mode "$hm" --at 1 --duration 30 \
        >"$T/$hn/plc" 2>&1 &
    H=$!
    listening "$T/$hn/plc" "$hn: hostile plc"
    timeout 60 "$DRL" run "$SRC/$hs" --out "$T/$hn" --set port="$PORT" "$@" \
        >"$T/$hn/out" 2>"$T/$hn/err"
    rc=$?
    kill "$H" 2>/dev/null
    wait "$H" 2>/dev/null
    return $rc
}

# replies that do not match their request, or that never arrive whole:
# the link is lost, the watchdog trips within its period plus the answer
# time-out of the last fresh data, and on_trip stop ends the run: exit 3
s_hostile_lost() {
    hostile "hostile_$name" "$name" field.drl --set policy=stop --set seconds=20s
    rc_is "hostile_$name" $? 3
    check "hostile_$name" "
lost = first('fault', '$text')
trip = first('interlock', 'watchdog')
fresh = float(log[(log.fresh == 1) & (log.t <= lost)].t.iloc[-1])
assert 3 < lost < 8, lost
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
assert first('done', 'interlock') >= trip
assert (log[log.t >= trip].safe == 1).all()
"
}
for f in "unit|from unit" "proto|protocol id 1" "tid|a reply for transaction" \
         "length|reply length of 2000" "extra|answer no request" \
         "truncate|did not arrive whole" "drip|within the time-out"; do
    name=${f%%|*}
    text=${f#*|}
    # a reply that never arrives whole is an unanswered read
    case $name in truncate | drip) silent=1 ;; *) silent=0 ;; esac
    attempt "hostile_$name" "$silent" s_hostile_lost
done

# a frozen heartbeat on a link that answers: the read the watchdog's
# expiry cuts short is no lost PLC (its reply is owed, taken in by the
# next request): the trip, within the watchdog, one time-out and a period
# of the last fresh data, and no reconnect
NOLOST='
assert ev[ev.detail.str.contains("connection lost")].empty, ev.to_string()
assert ev[ev.event == "reconnect"].empty, ev.to_string()
assert ev.detail.str.contains("the watchdog expired before the reply").any(), ev.to_string()
fresh = float(log[(log.fresh == 1) & (log.t < trip)].t.iloc[-1])
tripped_within(fresh, trip, 0.2 + 0.15 + 0.02)
'
# a drill that answers but gives no fresh data: give_up ends the run
s_hostile_dead() {
    case $name in freeze) more=$NOLOST ;; *) more= ;; esac
    hostile "hostile_$name" "$name" field.drl --set give=1s --set seconds=20s
    rc_is "hostile_$name" $? 3
    check "hostile_$name" "
ev.detail = ev.detail.fillna('')
assert ev.detail.str.contains('$text', regex=False).any(), ev.to_string()
trip = first('interlock', 'watchdog')
done = first('done', '$end')
assert 3 < trip < done <= trip + 1 + 3 + 0.5, (trip, done)
assert (log[log.t >= trip].safe == 1).all()
$more
"
}
for f in "exception|exception 4|no fresh data" "freeze|no fresh data|no fresh data" \
         "close|closed the connection|no connection"; do
    name=${f%%|*}
    rest=${f#*|}
    text=${rest%|*}
    end=${rest#*|}
    attempt "hostile_$name" 0 s_hostile_dead
done

# a PLC that refuses every write (exception 4), its reads good: the run
# stays in control on its readings, the link stands, and the refusals are
# logged as a read's faults are: a new one at once, the same again at most
# once a second of run time, with how many were not logged
WLIMIT='
wf = ev[(ev.event == "fault") & ev.detail.str.startswith("write: ")]
assert len(wf), ev.to_string()
t1 = float(wf.t.iloc[0])
span = float(log.t.iloc[-1]) - t1
assert len(wf) <= span + 2, (len(wf), span, wf.to_string())
# each message at most once a second (a new one comes at once: the
# feed and rpm refusals may both open the stretch)
msg = wf.detail.str.replace(r" \((it|the one before) came \d+ times? more, not logged\)$", "", regex=True)
assert (wf.t.groupby(msg).diff().dropna() >= 1 - 1e-6).all(), wf.to_string()
n = wf.detail.str.extract(r"(\d+) times? more, not logged")[0].dropna().astype(int)
assert len(n) and n.sum() >= 20, wf.to_string()
# refused in every period after the first: none written
assert (log[log.t > t1].written == 0).all()
'
s_hostile_refuse() {
hostile hostile_refuse refuse field.drl --set seconds=8s
rc_is hostile_refuse $? 0
check hostile_refuse "
ev.detail = ev.detail.fillna('')
$WLIMIT
assert wf.detail.str.contains('exception 4', regex=False).all(), wf.to_string()
assert 3 < t1 < 8, t1
assert ev[ev.detail.str.contains('connection lost') | (ev.event == 'interlock')].empty, ev.to_string()
assert (log[log.t < 8].safe == 0).all()
"
}
attempt hostile_refuse 0 s_hostile_refuse

# subnormal floats are not readings: the trip names the signal, and the
# run stays in the safe action (no re-arm onto them)
s_hostile_denormal() {
hostile hostile_denormal denormal field.drl --set seconds=12s
rc_is hostile_denormal $? 0
check hostile_denormal '
trip = first("interlock", "NaN or infinite")
assert 3 < trip < 8, trip
assert ev[ev.event == "rearm"].empty, ev.to_string()
assert (log[log.t >= trip].safe == 1).all()
'
}
attempt hostile_denormal 0 s_hostile_denormal

# a NaN on a signal the guard does not list but the controller reads (rpm,
# from which rn is derived): the safe action
s_hostile_nanrpm() {
hostile hostile_nanrpm nanrpm field_nobeat.drl --set policy=stop --set seconds=20s
rc_is hostile_nanrpm $? 3
check hostile_nanrpm '
trip = first("interlock", "NaN or infinite: rpm")
assert 3 < trip < 8, trip
'
}
attempt hostile_nanrpm 0 s_hostile_nanrpm

# with no heartbeat, data that still reads but no longer moves is not a
# drill: after the prot blip trips the guard, no re-arm onto frozen values
s_hostile_blip() {
hostile hostile_blip blip field_nobeat.drl --set seconds=12s
rc_is hostile_blip $? 0
check hostile_blip '
trip = first("interlock", "out of range: prot")
assert 3 < trip < 8, trip
assert ev[ev.event == "rearm"].empty, ev.to_string()
assert (log[log.t >= trip].safe == 1).all()
'
}
attempt hostile_blip 0 s_hostile_blip

echo "field tests: $pass passed, $fail failed, $retries retried"
[ "$fail" -eq 0 ]
