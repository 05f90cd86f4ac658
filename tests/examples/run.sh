#!/bin/sh
# Every example script runs to completion with its own asserts holding
# (known failures included as such), and writes its logs.
DRL=${DRL:-build/drl}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
# field examples against a virtual PLC: one on a port of our own, 5x
PORT=$((22000 + $$ % 20000))
"$DRL" plc --port "$PORT" --speed 5 --duration 900 >"$T/plc.out" 2>&1 &
PLC=$!
# and a drill of its own behind EtherNet/IP (a run leaves the plant deeper)
EPORT=$((PORT + 1))
"$DRL" plc --proto enip --enip-port "$EPORT" --speed 5 --duration 900 >"$T/eplc.out" 2>&1 &
EPLC=$!
trap 'kill $PLC $EPLC 2>/dev/null; rm -rf "$T"' EXIT
i=0
while ! { grep -q listening "$T/plc.out" && grep -q listening "$T/eplc.out"; } 2>/dev/null &&
      [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
for f in examples/*.drl; do
    set --
    case $f in
        examples/field-plc*) set -- --set port="$PORT" --set speed=5 ;;
        examples/field-enip*) set -- --set port="$EPORT" --set speed=5 ;;
        # its two drills are its own: tests/plc/rehearsal.sh runs it
        examples/commissioning-rehearsal*) continue ;;
    esac
    if "$DRL" run "$f" --out "$T" "$@" >"$T/out" 2>"$T/err"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: $f (exit $?)"
        cat "$T/err"
    fi
done
# the logs are the Core's CSV: header and rows
if head -n 1 "$T/sec7_4.csv" | grep -qx 't,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,mse'; then
    pass=$((pass + 1))
else
    fail=$((fail + 1))
    echo "FAIL: sec7_4.csv header"
fi
for n in 1 2 3 4; do
    if [ -s "$T/sweep_$n.csv" ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: sweep_$n.csv"; fi
done
echo "examples: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
