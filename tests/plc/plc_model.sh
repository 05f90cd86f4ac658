#!/bin/sh
# drl plc FILE --model NAME: a virtual drill from a script, read by an
# independent Modbus client (Debian mbpoll).  Plant-time judgements only:
# each read carries the plant's own clock (register 0), so a loaded
# machine changes how many samples there are, not what they show.
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
PORT=$((25100 + $$ % 400))
PIDS=
trap 'for p in $PIDS; do kill "$p" 2>/dev/null; done; rm -rf "$T"' EXIT

# plc OUT ARGS...: a drl plc in the background, ready when it says so
plc() {
    out=$1
    shift
    "$DRL" plc "$@" >"$out" 2>&1 &
    PIDS="$PIDS $!"
    LAST=$!
    i=0
    while ! grep -q listening "$out" 2>/dev/null; do
        i=$((i + 1))
        if [ $i -gt 200 ] || ! kill -0 $LAST 2>/dev/null; then
            bad "plc $* did not start"; cat "$out"; return 1
        fi
        sleep 0.05
    done
}
# mb PORT ARGS...: one mbpoll read; mbw PORT FEED RPM: the set-points
mb() {
    p=$1
    shift
    mbpoll -m tcp -0 -1 -q -p "$p" "$@" 127.0.0.1
}
mbw() {
    mbpoll -m tcp -0 -1 -q -p "$1" -t 4:float -B -r 0 127.0.0.1 "$2" "$3"
}

cat >"$T/m.drl" <<'DRL'
use "thesis"
# unit-gain actuators: at steady state the truth is the command
drill rig = drill { feed: single(lag1(gain = 1, tau = 0.3 s)),
                    rotary: single(lag1(gain = 1, tau = 0.3 s)) }
model fx = model { drill: rig, strata: bench, from: 0.1 ft,
  effects: [effect("gain", "rpm", g = 0.85),
            effect("slew_limit", "feed", up = 200 psi/s, down = 200 psi/s)] }
model bare = model { drill: ph120a, strata: bench, from: 0.1 ft }
model fast = model { drill: rig, strata: bench, from: 0.1 ft }
# runs and field runs of the script are not run by drl plc
run r { drill: rig, strata: bench, controller: tuned, rpm: 100 rpm,
        until: depth >= 3 ft }
DRL

# ---- errors
expect_exit missing_file_66 66 "$DRL" plc "$T/none.drl" --model fx
expect_err missing_file_says "$T/none.drl: No such file"
printf 'use "thesis"\nmodel m = model { drill: ph120a, strata: bnch }\n' >"$T/bad.drl"
expect_exit script_error_65 65 "$DRL" plc "$T/bad.drl" --model m
expect_err script_error_place "bad.drl:2:42: error: unknown name 'bnch'"
expect_exit no_model_64 64 "$DRL" plc "$T/m.drl" --model fz --port $PORT
expect_err no_model_dym "no model 'fz'; did you mean 'fx'?"
expect_exit no_model_list_64 64 "$DRL" plc "$T/m.drl" --model zzzz --port $PORT
expect_err no_model_lists "no model 'zzzz' (the script declares: fx, bare, fast)"
expect_exit not_a_model_64 64 "$DRL" plc "$T/m.drl" --model rig --port $PORT
expect_err not_a_model_says "'rig' is a drill, not a model"
# explain's model is computed only when the script runs: refused, not
# served as the model it started from
cat >"$T/ex.drl" <<'DRL'
use "thesis"
model declared = model { drill: ph120a, strata: bench, from: 0.1 ft }
data log { file: "no-such-log.csv", time: "t", columns: { feed: "feed", feed_cmd: "feed_cmd" } }
explain why { model: declared, data: log }
let fixed = why.model
DRL
expect_exit explained_model_64 64 "$DRL" plc "$T/ex.drl" --model fixed --port $PORT
expect_err explained_model_says "'fixed' is explain's result, which is not computed here"
expect_exit model_without_file_64 64 "$DRL" plc --model fx
expect_err model_without_file_says "--model NAME needs the FILE.drl"
expect_exit file_without_model_64 64 "$DRL" plc "$T/m.drl"
expect_err file_without_model_says "FILE needs --model NAME"
expect_exit two_files_64 64 "$DRL" plc "$T/m.drl" "$T/m.drl" --model fx
expect_exit help_0 0 "$DRL" plc --help
if grep -q "FILE.drl --model NAME" "$T/out"; then ok; else bad "plc --help lists FILE --model"; fi
expect_exit bad_option_64 64 "$DRL" plc "$T/m.drl" --modle fx
expect_err bad_option_dym "did you mean '--model'?"

# ---- a model with a 0.85 rpm sensor gain and a 200 psi/s feed slew
if ! command -v mbpoll >/dev/null 2>&1; then
    bad "mbpoll missing (make deps installs it)"
else
    if plc "$T/fx.out" "$T/m.drl" --model fx --port $PORT --speed 5 --duration 600; then
        if grep -q "model fx of .*m.drl, 2 effects" "$T/fx.out"; then ok; else bad "the listening line names the model"; cat "$T/fx.out"; fi
        mbw $PORT 1500 100 >/dev/null || bad "mbpoll writes the set-points"
        # the rise (1500 psi at 200 psi/s: 7.5 s of plant time), then the
        # steady state: t, depth, feed, rpm in one read each
        : >"$T/fx.reads"
        n=0
        while [ $n -lt 400 ]; do
            mb $PORT -t 3:float -B -r 0 -c 4 >>"$T/fx.reads" 2>&1 || break
            echo "--" >>"$T/fx.reads"
            n=$((n + 1))
            tl=$(grep '^\[0\]' "$T/fx.reads" | tail -1 | awk '{print $2}')
            [ "$(echo "$tl > 14" | bc)" = 1 ] && break
            sleep 0.02
        done
        if "$PY" - "$T/fx.reads" <<'PYEOF'
import re, sys
rows, cur = [], {}
for line in open(sys.argv[1]):
    m = re.match(r"\[(\d+)\]:\s+(\S+)", line.strip())
    if m: cur[int(m.group(1))] = float(m.group(2))
    elif line.startswith("--") and cur: rows.append(cur); cur = {}
rows = [r for r in rows if len(r) == 4]
assert len(rows) >= 10, len(rows)
# the feed's rate between reads at least 0.1 s of plant time apart
pairs, last = [], rows[0]
for r in rows[1:]:
    if r[0] - last[0] >= 0.1: pairs.append((last, r)); last = r
rate = max((b[4] - a[4]) / (b[0] - a[0]) for a, b in pairs)
assert rate <= 200 * 1.02, "feed rose at %.1f psi/s, past the 200 psi/s slew" % rate
rise = [(a, b) for a, b in pairs if 100 < a[4] and b[4] < 1400]
assert rise, "no reads during the rise"
mean = (rise[-1][1][4] - rise[0][0][4]) / (rise[-1][1][0] - rise[0][0][0])
assert mean >= 0.9 * 200, "the feed rose at %.1f psi/s on average, not at its slew" % mean
end = rows[-1]
assert end[0] > 12, end
assert abs(end[4] - 1500) < 1.5, "feed at steady state %.2f psi" % end[4]
assert abs(end[6] - 85) < 0.2, "rpm reads %.3f, not 0.85 x 100" % end[6]
print("plc_model: feed slew %.1f psi/s at most, %.1f on average; steady feed %.1f psi, rpm reads %.2f" % (rate, mean, end[4], end[6]))
PYEOF
        then ok; else bad "the served model's rpm gain and feed slew"; tail -20 "$T/fx.reads"; fi
        kill $LAST 2>/dev/null
    fi

    # ---- a model without effects serves what the thesis plant serves
    P2=$((PORT + 1))
    if plc "$T/th.out" --port $P2 --speed 5 --duration 600 &&
       plc "$T/pl.out" "$T/m.drl" --model bare --port $PORT --speed 5 --duration 600; then
        mbw $P2 2000 100 >/dev/null
        mbw $PORT 2000 100 >/dev/null
        # both past 40 s of plant time, drilling one layer
        for p in $P2 $PORT; do
            i=0
            while [ $i -lt 600 ]; do
                mb $p -t 3:float -B -r 0 -c 9 >"$T/same.$p" 2>&1
                t=$(grep '^\[0\]' "$T/same.$p" | awk '{print $2}')
                [ -n "$t" ] && [ "$(echo "$t > 40" | bc)" = 1 ] && break
                sleep 0.05
                i=$((i + 1))
            done
        done
        if "$PY" - "$T/same.$P2" "$T/same.$PORT" <<'PYEOF'
import re, sys
def read(f):
    v = {}
    for line in open(f):
        m = re.match(r"\[(\d+)\]:\s+(\S+)", line.strip())
        if m: v[int(m.group(1))] = float(m.group(2))
    return v
a, b = read(sys.argv[1]), read(sys.argv[2])
assert a[0] > 40 and b[0] > 40, (a[0], b[0])
assert a[2] > 0.5 and int(a[2]) == int(b[2]), (a[2], b[2])   # one 1 ft layer
for k, name in ((4, "feed"), (6, "rpm"), (8, "prot"), (12, "rn")):
    assert a[k] > 0, (name, a[k])
    assert abs(a[k] - b[k]) <= 1e-4 * abs(a[k]), (name, a[k], b[k])
print("plc_model: thesis plant and effect-free model: feed %.2f/%.2f psi, rpm %.3f/%.3f, prot %.2f/%.2f psi, rn %.5f/%.5f"
      % (a[4], b[4], a[6], b[6], a[8], b[8], a[12], b[12]))
PYEOF
        then ok; else bad "an effect-free model serves what the thesis plant serves"; cat "$T/same.$P2" "$T/same.$PORT"; fi
    fi
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    PIDS=

    # ---- faults apply to a model as to the thesis plant
    if plc "$T/nan.out" "$T/m.drl" --model fast --port $PORT --speed 5 --duration 600 --fault nan:rpm@0; then
        mb $PORT -t 3:float -B -r 6 -c 1 >"$T/nan.read" 2>&1
        if grep -qi "nan" "$T/nan.read"; then ok; else bad "--fault nan:rpm with a model"; cat "$T/nan.read"; fi
        kill $LAST 2>/dev/null
    fi
fi

echo "plc/plc_model: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
