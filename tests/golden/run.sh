#!/bin/sh
# Golden tests for the .drl language.
#
#   sh tests/golden/run.sh [FILE.drl ...]
#   DRL=build/asan/drl sh tests/golden/run.sh
#
# Runs every tests/golden/**/*.drl (or the FILEs given), skipping any
# directory named 'inc' (helper files that other tests 'use').  Each test
# states what it expects in its leading comment lines (the '#' lines at the
# very top of the file; the first other line ends them):
#
#   # exit: N          required: the exit code
#   # stdout: TEXT     zero or more: whole lines that must appear in stdout,
#                      in this order (other lines may come between them)
#   # stderr: TEXT     the same, for stderr
#   # errors: N        optional: stderr holds exactly N 'error:' diagnostics
#   # args: ARGS...    the drl command and its options (default: run); the
#                      test's path is appended as the last argument; the
#                      word TMPDIR stands for a fresh empty folder
#
# A file that cannot carry comments (an empty file) takes its directives
# from a sidecar FILE.drl.expect written in the same format.
#
# In expected text the word FILE stands for the test's path relative to the
# repository root (tests/golden/bad/unit_mismatch.drl).  Each command runs
# from the repository root under 'timeout 20'; a timeout is a failure, and
# so is any sanitizer report on stderr (for DRL=build/asan/drl).
#
# One line per failure, then 'golden: N passed, M failed'; the exit status
# is non-zero when any test failed.

here=$(dirname "$0")
. "$here/lib.sh"

if [ ! -x "$DRL" ]; then
    echo "golden: $DRL is not an executable (run 'make all' first)"
    echo "golden: 0 passed, 1 failed"
    exit 1
fi

T=$(mktemp -d) || exit 2
trap 'rm -rf "$T"' EXIT INT TERM

pass=0
fail=0

# the tests: the arguments, or every .drl under tests/golden but inc/
if [ $# -gt 0 ]; then
    for f in "$@"; do
        case $f in
            "$root"/*) f=${f#"$root"/} ;;
        esac
        printf '%s\n' "$f"
    done >"$T/list"
else
    find tests/golden -type d -name inc -prune -o -type f -name '*.drl' -print |
        LC_ALL=C sort >"$T/list"
fi

# inorder WANT GOT: every line of WANT is a whole line of GOT, in order;
# prints the first missing line and fails when one is missing
inorder() {
    awk -v want="$1" '
        BEGIN { n = 0; while ((getline l < want) > 0) w[++n] = l; i = 1 }
        i <= n && $0 == w[i] { i++ }
        END { if (i <= n) { print w[i]; exit 1 } }
    ' "$2"
}

# sub FILE: replace the word FILE in stdin by the test's path
sub() {
    awk -v path="$1" '{
        out = ""; s = $0
        while ((i = index(s, "FILE")) > 0) {
            out = out substr(s, 1, i - 1) path; s = substr(s, i + 4)
        }
        print out s
    }'
}

while IFS= read -r f; do
    if [ ! -f "$f" ]; then
        echo "FAIL $f: no such test"
        fail=$((fail + 1))
        continue
    fi
    src=$f
    [ -f "$f.expect" ] && src=$f.expect
    # the leading comment lines
    awk '/^#/ { print; next } { exit }' "$src" >"$T/head"
    code=$(sed -n 's/^# exit: *//p' "$T/head" | head -n 1)
    args=$(sed -n 's/^# args: *//p' "$T/head" | head -n 1)
    nerr=$(sed -n 's/^# errors: *//p' "$T/head" | head -n 1)
    sed -n 's/^# stdout: //p' "$T/head" | sub "$f" >"$T/want_out"
    sed -n 's/^# stderr: //p' "$T/head" | sub "$f" >"$T/want_err"
    case $code in
        '' | *[!0-9]*)
            echo "FAIL $f: no '# exit: N' directive"
            fail=$((fail + 1))
            continue
            ;;
    esac
    [ -n "$args" ] || args=run
    rm -rf "$T/w" && mkdir "$T/w"
    args=$(printf '%s\n' "$args" | sed "s#TMPDIR#$T/w#g")
    set -f
    # shellcheck disable=SC2086 # ARGS splits on blanks, by design
    timeout 20 "$DRL" $args "$f" >"$T/out" 2>"$T/err" </dev/null
    got=$?
    set +f
    why=
    if [ "$got" -eq 124 ]; then
        why="timed out after 20 s"
    elif grep -q -e 'Sanitizer' -e 'runtime error:' "$T/err"; then
        why="sanitizer report: $(grep -m 1 -e 'Sanitizer' -e 'runtime error:' "$T/err")"
    elif [ "$got" -ne "$code" ]; then
        why="exit $got, expected $code; stderr: $(head -n 1 "$T/err")"
    elif ! miss=$(inorder "$T/want_out" "$T/out"); then
        why="stdout lacks (in order) '$miss'; got: $(head -n 1 "$T/out")"
    elif ! miss=$(inorder "$T/want_err" "$T/err"); then
        why="stderr lacks (in order) '$miss'; got: $(head -n 1 "$T/err")"
    elif [ -n "$nerr" ] && [ "$(grep -c ': error: ' "$T/err")" -ne "$nerr" ]; then
        why="$(grep -c ': error: ' "$T/err") errors on stderr, expected $nerr"
    fi
    if [ -n "$why" ]; then
        echo "FAIL $f: $why"
        fail=$((fail + 1))
    else
        pass=$((pass + 1))
    fi
done <"$T/list"

# drl help against the grammar: its own count, one failure here if any
DRL=$DRL sh "$root/tests/golden/help.sh" || fail=$((fail + 1))
# Ctrl-C stops a long explain (exit 130)
DRL=$DRL sh "$root/tests/golden/interrupt.sh" || fail=$((fail + 1))

echo "golden: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
