#!/bin/sh
# drl plc's EtherNet/IP server against two independent peers from npm:
# st-ethernet-ip (Logix tags; connected messaging, its default, and
# unconnected) and nodepccc (SLC files through PCCC; direct, and routed
# through Unconnected Send).  Each node script prints "ok NAME" or
# "FAIL NAME: why" per check and "read ..." lines with what it read (shown
# here: they are the figures the issue's note quotes).  Loopback only,
# every process bounded (timeout; the PLC by its own --duration).  Without
# node or the packages (make deps installs them into tests/peers when the
# npm registry answers) the suite is skipped, saying why.
. "$(dirname "$0")/../cli/lib.sh"
DIR=$(cd "$(dirname "$0")" && pwd)
NAME=peers/enip_peer

skip() {
    echo "$NAME: SKIP: $*"
    echo "$NAME: 0 passed, 0 failed, 1 skipped"
    exit 0
}
command -v node >/dev/null 2>&1 || skip "no node here (Debian's nodejs: make deps installs it)"
# (npm writes node_modules/.package-lock.json once an install is whole)
for p in .package-lock.json st-ethernet-ip/package.json nodepccc/package.json; do
    [ -f "$DIR/node_modules/$p" ] ||
        skip "st-ethernet-ip and nodepccc are not installed in tests/peers (make deps installs them from the npm registry;" \
            "$(cat "$DIR/node_modules/.drl-deps" 2>/dev/null || echo 'not run yet or the registry was unreachable'))"
done

PLC_PID=
trap '[ -n "$PLC_PID" ] && kill "$PLC_PID" 2>/dev/null; rm -rf "$T"' EXIT
# a PLC on a free port: a few tries from this process's own
start_plc() {
    for try in 1 2 3 4 5; do
        PORT=$((24000 + ($$ * 7 + try * 131) % 1000))
        # 600 plant seconds at 5 x: two minutes at most
        "$DRL" plc --proto enip --enip-port "$PORT" --speed 5 --duration 600 >"$T/plc.out" 2>&1 &
        PLC_PID=$!
        i=0
        while [ $i -lt 100 ] && kill -0 "$PLC_PID" 2>/dev/null; do
            grep -q "listening on 127.0.0.1:$PORT (EtherNet/IP" "$T/plc.out" && return 0
            sleep 0.05
            i=$((i + 1))
        done
        kill "$PLC_PID" 2>/dev/null
        wait "$PLC_PID" 2>/dev/null
        PLC_PID=
    done
    return 1
}
if start_plc; then ok; else bad "drl plc --proto enip did not start"; cat "$T/plc.out"; fi

# run_peer SCRIPT MODE: the script's checks counted, its figures shown
run_peer() {
    (cd "$DIR" && timeout 60 node "$1" "$PORT" "$2") >"$T/peer.out" 2>&1
    rc=$?
    [ $rc -eq 0 ] || bad "$1 $2: node exited $rc"
    n=$(grep -c '^ok ' "$T/peer.out")
    pass=$((pass + n))
    grep '^read ' "$T/peer.out" | sed "s/^/  $1: /"
    grep '^FAIL ' "$T/peer.out" | while read -r line; do echo "$line ($1 $2)"; done
    nf=$(grep -c '^FAIL ' "$T/peer.out")
    fail=$((fail + nf))
    # every script has its checks: none counted is a failure too
    [ "$n" -gt 10 ] || { bad "$1 $2: only $n checks passed"; tail -5 "$T/peer.out"; }
}
if [ -n "$PLC_PID" ]; then
    run_peer st_peer.js connected
    run_peer st_peer.js unconnected
    run_peer pccc_peer.js direct
    run_peer pccc_peer.js routed
    # the server outlived its peers
    if kill -0 "$PLC_PID" 2>/dev/null; then ok; else bad "drl plc died under its peers"; cat "$T/plc.out"; fi
fi
echo "$NAME: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
