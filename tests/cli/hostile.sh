#!/bin/sh
# Hostile inputs, generated here (too large for golden files): each ends in
# a located error or works, never a crash, a hang or a silent exit, under
# ASan too (DRL=build/asan/drl).  Prints "N passed, M failed".
. "$(dirname "$0")/lib.sh"
PY=python3
# a hang is a failure, not a stuck test
TO="timeout 300"

# gen NAME PYTHON-EXPR: writes the expression's text to $T/NAME.drl
gen() {
    "$PY" -c "import sys; sys.stdout.write($2)" >"$T/$1.drl"
}
# errors NAME N: the last command's stderr holds exactly N 'error:' lines
errors() {
    n=$(grep -c 'error:' "$T/err")
    if [ "$n" -eq "$2" ]; then ok; else bad "$1: $n errors, expected $2"; head -5 "$T/err"; fi
}
# clean NAME: no sanitizer report on the last command's stderr
clean() {
    if grep -q 'Sanitizer\|runtime error' "$T/err"; then bad "$1: sanitizer report"; head -20 "$T/err"; else ok; fi
}
# expect_out NAME TEXT: the last command's stdout has the line TEXT
expect_out() {
    if grep -qxF -- "$2" "$T/out"; then ok; else bad "$1: stdout lacks '$2'"; head -5 "$T/out"; fi
}

# ---- the lexer and parser: per-character and per-token depth
# one line of 60 000 bad characters: one error, not 60 000 nested calls
gen dollar "'\$' * 60000 + '\n'"
expect_exit dollar_line_is_65 65 $TO "$DRL" check "$T/dollar.drl"
expect_err dollar_line_is_located "$T/dollar.drl:1:1: error: unexpected character '\$'"
errors dollar_line_is_one_error 1
clean dollar_line
# a bad line each: each its own error, up to 20, then a located note
gen badlines "'\$\n' * 30000"
expect_exit bad_lines_are_65 65 $TO "$DRL" check "$T/badlines.drl"
expect_err bad_lines_second_is_reported "$T/badlines.drl:2:1: error: unexpected character '\$'"
expect_err bad_lines_twentieth_is_reported "$T/badlines.drl:20:1: error: unexpected character '\$'"
expect_err bad_lines_stop_with_a_note "$T/badlines.drl:21:1: error: too many errors: stopped after the first 20"
errors bad_lines_are_bounded 21
clean bad_lines
# the REPL: a bad character is an error now, not an input left open
printf '$\nprint 1\n' >"$T/repl.txt"
expect_exit repl_bad_char_is_65 65 $TO "$DRL" <"$T/repl.txt"
expect_err repl_bad_char_is_located "<stdin>:1:1: error: unexpected character '\$'"
expect_out repl_goes_on_after_a_bad_char "1"

gen minus "'let x = ' + '-' * 100000 + '1\n'"
expect_exit minus_chain_is_65 65 $TO "$DRL" check "$T/minus.drl"
expect_err minus_chain_is_located "$T/minus.drl:1:209: error: expression nested deeper than 200"
clean minus_chain
gen not "'let x = ' + 'not ' * 100000 + 'true\n'"
expect_exit not_chain_is_65 65 $TO "$DRL" check "$T/not.drl"
expect_err not_chain_is_located "$T/not.drl:1:809: error: expression nested deeper than 200"
clean not_chain
gen paren "'let x = ' + '(' * 100000 + '1' + ')' * 100000 + '\n'"
expect_exit parens_100k_are_65 65 $TO "$DRL" check "$T/paren.drl"
expect_err parens_100k_are_located "$T/paren.drl:1:209: error: brackets nested deeper than 200"
clean parens_100k
gen dots "'let a = {b: 1}\nlet x = a' + '.b' * 100000 + '\n'"
expect_exit field_chain_is_65 65 $TO "$DRL" check "$T/dots.drl"
expect_err field_chain_is_located "$T/dots.drl:2:412: error: expression too long: more than 200 calls, fields or indexes in a row"
clean field_chain
gen plus "'let x = 1' + '+1' * 100000 + '\n'"
expect_exit sum_chain_is_65 65 $TO "$DRL" check "$T/plus.drl"
expect_err sum_chain_is_located "$T/plus.drl:1:410: error: expression too long: more than 200 operators deep"
clean sum_chain
# long lists and records work (a record's duplicate check is linear)
gen list "'let x = [' + ', '.join(str(i) for i in range(100000)) + ']\nprint x[99999]\n'"
expect_exit list_100k_runs 0 $TO "$DRL" run "$T/list.drl"
expect_out list_100k_last_item 99999
clean list_100k
gen rec "'let r = {' + ', '.join('f%d: %d' % (i, i) for i in range(100000)) + '}\nprint r.f99999\n'"
expect_exit record_100k_runs 0 $TO "$DRL" run "$T/rec.drl"
expect_out record_100k_last_field 99999
clean record_100k
gen recdup "'let r = {' + ', '.join('f%d: %d' % (i, i) for i in range(100000)) + ', f5: 0}\n'"
expect_exit record_100k_duplicate_is_65 65 $TO "$DRL" check "$T/recdup.drl"
expect_err record_100k_duplicate_is_named "error: field 'f5' is given twice"
clean record_100k_duplicate
# a 1 MB string, number, name
gen str "'let s = \"' + 'a' * 1000000 + '\"\nprint \"ok\"\n'"
expect_exit string_1m_runs 0 $TO "$DRL" run "$T/str.drl"
expect_out string_1m_prints ok
gen num "'let n = ' + '1' * 1000000 + '\n'"
expect_exit number_1m_is_65 65 $TO "$DRL" check "$T/num.drl"
expect_err number_1m_is_located "$T/num.drl:1:9: error: number too long"
errors number_1m_is_one_error 1
clean number_1m
gen name "'let ' + 'q' * 1000000 + ' = 1\nprint ' + 'q' * 1000000 + 'r\n'"
expect_exit name_1m_unknown_is_65 65 $TO "$DRL" check "$T/name.drl"
expect_err name_1m_unknown_is_located "$T/name.drl:2:7: error: unknown name 'qqqq"
clean name_1m
# values nest as deep as lets go: shown to a depth, compared to a bound
gen deep "'let v0 = [1]\n' + ''.join('let v%d = [v%d]\n' % (i + 1, i) for i in range(20000)) + 'print v20000\n'"
expect_exit deep_list_prints 0 $TO "$DRL" run "$T/deep.drl"
expect_out deep_list_is_shown_to_a_depth "[[[[[[[[[...]]]]]]]]]"
clean deep_list_print
printf 'print v20000 == v20000\n' >>"$T/deep.drl"
expect_exit deep_list_compare_is_65 65 $TO "$DRL" check "$T/deep.drl"
expect_err deep_list_compare_is_located "$T/deep.drl:20003:14: error: cannot compare lists nested deeper than 1000 levels"
clean deep_list_compare

# ---- loops: passes reuse their scope; the limits left say so, located
nested() { # nested NAME DEPTH BODY...: DEPTH loops of 10 around BODY
    name=$1 depth=$2
    shift 2
    {
        echo 'let l = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]'
        i=0
        while [ $i -lt "$depth" ]; do echo "for v$i in l {"; i=$((i + 1)); done
        for line in "$@"; do echo "  $line"; done
        i=0
        while [ $i -lt "$depth" ]; do echo "}"; i=$((i + 1)); done
        echo 'print "done"'
    } >"$T/$name.drl"
}
# 10^5 passes: once 2.8 KB each, the 256 MB limit, and exit 70, silent
nested loops5 5 'let s = v0 + v1 + v2 + v3 + v4' 'assert s >= 5'
expect_exit loops_10e5_check 0 $TO "$DRL" check "$T/loops5.drl"
clean loops_10e5_check
expect_exit loops_10e5_run 0 $TO "$DRL" run "$T/loops5.drl"
expect_out loops_10e5_run_ends done
# a pass that makes a large value each time still fills the arena: it says
# so, where
nested loopsmem 5 "let s = [$(printf 'v0, %.0s' $(seq 99))v0]"
expect_exit loop_arena_full_is_70 70 $TO "$DRL" check "$T/loopsmem.drl"
expect_err loop_arena_full_is_located "$T/loopsmem.drl:7:11: error: out of memory: the script passed its limit of 256 MB"
clean loop_arena_full
# 10^9 passes end at the limit on passes, at the loop that passed it
nested loops9 9 'let s = v0 + v8'
expect_exit loops_10e9_is_65 65 $TO "$DRL" check "$T/loops9.drl"
expect_err loops_10e9_names_the_limit "$T/loops9.drl:10:1: error: more than 1000000 loop passes in all"
clean loops_10e9
# drl run honours Ctrl-C inside a loop (here: the passes run for seconds)
{
    echo 'let l = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]'
    for k in 0 1 2 3 4 5; do echo "for v$k in l {"; done
    i=0
    while [ $i -lt 100 ]; do echo "let s$i = v0 + v5 + $i"; i=$((i + 1)); done
    for k in 0 1 2 3 4 5; do echo "}"; done
} >"$T/slow.drl"
# (not under timeout: its pid must be drl's; the limit on passes ends it)
"$DRL" run "$T/slow.drl" >"$T/out" 2>"$T/err" &
pid=$!
# wait for 0.3 s of its CPU time (the handler is set before the script
# starts), then interrupt
n=0
while [ $n -lt 600 ] && kill -0 $pid 2>/dev/null; do
    ticks=$(awk '{print $14}' /proc/$pid/stat 2>/dev/null || echo 0)
    [ "${ticks:-0}" -ge 30 ] && break
    sleep 0.1
    n=$((n + 1))
done
kill -INT $pid 2>/dev/null
wait $pid
got=$?
if [ $got -eq 130 ]; then ok; else bad "loop_interrupt: exit $got, expected 130"; cat "$T/err"; fi
# at whichever loop starts the next pass (2 to 7)
if grep -qE "^$T/slow.drl:[2-7]:1: error: interrupted in pass [0-9]+ of the loop$" "$T/err"; then ok; else bad "loop_interrupt_is_located"; cat "$T/err"; fi
# failing asserts in a loop: the first messages, a count, the last
nested asserts 3 'assert v0 < 0'
expect_exit loop_asserts_fail 1 $TO "$DRL" run "$T/asserts.drl"
expect_err loop_asserts_first_shown "$T/asserts.drl:5:13: assert failed: v0 < 0: measured 1, bound 0"
expect_err loop_asserts_counted "(801 more messages not shown)"
expect_err loop_asserts_last_shown "$T/asserts.drl:5:13: assert failed: v0 < 0: measured 10, bound 0"
if [ "$(grep -c 'assert failed' "$T/err")" -eq 199 ]; then ok; else bad "loop_asserts_bounded: $(grep -c 'assert failed' "$T/err") shown"; fi

# 40 000 runs in check mode fill the arena: a located 70 that names the
# limit, wherever the last allocation was asked for (a builtin's object)
gen manyruns "'use \"thesis\"\nlet xs = [' + ', '.join(str(i) for i in range(200)) + ']\nfor a in xs { for b in xs { run r { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm, until: depth >= 1 ft } } }\n'"
expect_exit many_runs_fill_the_arena_70 70 $TO "$DRL" check "$T/manyruns.drl"
expect_err many_runs_name_the_limit "$T/manyruns.drl:3:29: error: out of memory: the script passed its limit of 256 MB for values, names and results"
clean many_runs

# ---- definitions: linear, not quadratic (the ratio, not a time)
# scale NAME KIND: times 4x the input against 1x (the best of three, in
# the child's CPU time, user and system: other work on the cores does not
# count) and passes when the ratio is well under the 16x of a quadratic
scale() {
    "$PY" - "$DRL" "$T" "$2" <<'PYEOF' >"$T/scale.txt"
import resource, subprocess, sys
drl, tmp, kind = sys.argv[1:4]
def text(n):
    if kind == "lets":  # checked: each let defines a name and reads one
        return "let v0 = 1\n" + "".join(
            "let v%d = v%d + 1\n" % (i + 1, i) for i in range(n))
    # typed into the REPL: n names, then n lines naming an unknown one
    return "".join("let v%d = %d\n" % (i, i) for i in range(n)) + "".join(
        "let w%d = [u%d]\n" % (i, i) for i in range(n))
t = {}
for n in (25000, 100000) if kind == "lets" else (2500, 10000):
    path = "%s/%s%d.drl" % (tmp, kind, n)
    with open(path, "w") as f:
        f.write(text(n))
    best = None
    for _ in range(3):
        u0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if kind == "lets":
            r = subprocess.run([drl, "check", path], capture_output=True)
            good = r.returncode == 0
        else:
            with open(path) as f:
                r = subprocess.run([drl], stdin=f, capture_output=True)
            good = r.returncode == 65 and r.stderr.count(b"unknown name") == n
        u1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        dt = (u1.ru_utime - u0.ru_utime) + (u1.ru_stime - u0.ru_stime)
        if not good:
            print("fail fail fail")
            sys.exit(0)
        best = dt if best is None else min(best, dt)
    t[n] = best
a, b = sorted(t)
print("%.3f %.3f %.2f" % (t[a], t[b], t[b] / t[a]))
PYEOF
    read t1 t4 ratio <"$T/scale.txt"
    echo "$1: 1x in ${t1} s, 4x in ${t4} s, ratio ${ratio}"
    if [ "$t1" != fail ] && "$PY" -c "import sys; sys.exit(0 if float('$ratio') < 8 else 1)"; then
        ok
    else
        bad "$1: $(cat "$T/scale.txt") (4x the input; quadratic is 16x)"
    fi
}
# 25 000 and 100 000 lets (each once scanned the global scope)
scale lets_scale_linearly lets
# each unknown name's suggestion once scanned every name of the session
scale repl_suggestions_scale_linearly repl

echo "hostile: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
