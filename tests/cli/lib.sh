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
