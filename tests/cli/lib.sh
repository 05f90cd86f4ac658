# lib.sh - what the CLI test scripts share (sourced): a scratch folder, the
# pass/fail counts and the expectations.  The script sets DRL or gets
# build/drl.
DRL=${DRL:-build/drl}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect_exit NAME CODE CMD...: the command exits with CODE
expect_exit() {
    name=$1 code=$2
    shift 2
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    if [ "$got" -eq "$code" ]; then ok; else bad "$name: exit $got, expected $code"; cat "$T/err"; fi
}
# expect_err NAME TEXT: the last command's stderr holds TEXT exactly
expect_err() {
    if grep -qF -- "$2" "$T/err"; then ok; else bad "$1: stderr lacks '$2'"; cat "$T/err"; fi
}
# wait_cpu PID TICKS: wait (60 s at most) until PID has run TICKS hundredths
# of a second of CPU time, user and system: a process that has worked that
# long is past its start-up whatever else the machine runs (a sleep is not)
wait_cpu() {
    wn=0
    while [ $wn -lt 600 ] && kill -0 "$1" 2>/dev/null; do
        ticks=$(awk '{print $14 + $15}' "/proc/$1/stat" 2>/dev/null || echo 0)
        [ "${ticks:-0}" -ge "$2" ] && return 0
        sleep 0.1
        wn=$((wn + 1))
    done
    return 1
}
