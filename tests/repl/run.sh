#!/bin/sh
# REPL tests: piped transcripts (no prompt noise, exit codes like a script)
# and, through a pseudo-terminal, the interactive session (pty_test.py),
# for the binary given as DRL.
DRL=${DRL:-build/drl}
case $DRL in /*) ;; *) DRL="$(pwd)/$DRL" ;; esac
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# piped: the same session, no banner and no prompts
printf 'use "thesis"\nlet x = 2 ft +\n  6 in\nx\nlet x = 3\nx\n:runs\n' | "$DRL" >"$T/out" 2>"$T/err"
rc=$?
[ $rc -eq 0 ] && ok || bad "piped_session_exits_0 (got $rc)"
printf "2.5 ft\n'x' redefined (was <stdin>:2)\n3\nno runs yet\n" >"$T/want"
if cmp -s "$T/want" "$T/out"; then ok; else bad "piped_output_has_no_prompt_noise"; diff "$T/want" "$T/out"; fi
printf '1 psi + 1 ft\nprint 2\n' | "$DRL" >"$T/out" 2>"$T/err"
[ $? -eq 65 ] && ok || bad "piped_error_exits_65"
grep -qx "<stdin>:1:7: error: unit mismatch: cannot add pressure (psi) and length (ft)" "$T/err" && ok || bad "piped_error_is_located"
grep -qx "2" "$T/out" && ok || bad "piped_session_goes_on_after_an_error"
printf 'assert 1 ft > 2 ft\n' | "$DRL" >"$T/out" 2>"$T/err"
[ $? -eq 1 ] && ok || bad "piped_failed_assert_exits_1"
printf 'let x = (1 +\n' | "$DRL" >"$T/out" 2>"$T/err"
[ $? -eq 65 ] && ok || bad "piped_input_ending_open_exits_65"
grep -q "ends inside an open '('" "$T/err" && ok || bad "piped_open_input_says_what_is_open"
# drl repl FILE loads the file first
printf 'let loaded = 42 psi\n' >"$T/f.drl"
printf 'loaded\n:show loaded\n' | "$DRL" repl "$T/f.drl" >"$T/out" 2>"$T/err"
grep -qx "42 psi" "$T/out" && ok || bad "repl_file_is_loaded_first"
grep -q "^let loaded = 42 psi    # $T/f.drl:1" "$T/out" && ok || bad "show_prints_the_definition"
# :save writes the session as a script that runs
printf 'let a = 1 ft\nlet b = a * 2\n:save %s\n' "$T/saved.drl" | "$DRL" >"$T/out" 2>&1
printf 'print b\n' >>"$T/saved.drl"
"$DRL" run "$T/saved.drl" >"$T/out2" 2>&1 && grep -qx "2 ft" "$T/out2" && ok || bad "save_writes_a_runnable_script"
# :plot draws through gnuplot's dumb terminal
printf 'use "thesis"\nrun a { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 20 s }\n:plot rop vs time\n:plot nosuch\n' | "$DRL" >"$T/out" 2>&1
if command -v gnuplot >/dev/null 2>&1; then
    grep -q " t (s)" "$T/out" && ok || bad "plot_draws_with_axis_label"
else
    grep -q "gnuplot is not installed" "$T/out" && ok || bad "plot_without_gnuplot_says_so"
fi
grep -q ":plot: no signal 'nosuch'" "$T/out" && ok || bad "plot_unknown_signal_is_an_error"
# without gnuplot, the plot is written as a gnuplot script with its data
(cd "$T" && printf 'use "thesis"\nrun a { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 5 s }\n:plot rop\n' | PATH=/nonexistent "$DRL" >"$T/out" 2>&1)
grep -q "gnuplot is not installed: wrote the plot to drl-plot-" "$T/out" && ok || bad "plot_without_gnuplot_writes_the_script"
f=$(ls "$T"/drl-plot-*.gp 2>/dev/null | head -n 1)
[ -n "$f" ] && grep -q "^plot '-' with lines title 'a'" "$f" && grep -q "^e$" "$f" && ok || bad "plot_script_holds_the_data"
# history is written only by interactive sessions
HOME="$T" sh -c "printf 'print 1\n' | '$DRL' >/dev/null"
[ ! -e "$T/.drl_history" ] && ok || bad "piped_session_writes_no_history"
# a failed rerun keeps the earlier run of the name
printf 'use "thesis"\nrun a { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 5 s }\nrun a { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 5 s, bogus: 1 }\n:runs\n' | "$DRL" >"$T/out" 2>"$T/err"
grep -q "^a: .* ft at 5.00 s" "$T/out" && ok || bad "failed_rerun_keeps_the_old_run"
# a 'use' that failed can be used again once its cause is fixed (here: a
# name the file needs, defined in the session afterwards)
printf 'let broken = base * 3\n' >"$T/lib.drl"
printf 'use "%s"\nlet base = 1 psi\nuse "%s"\nprint(broken)\n' "$T/lib.drl" "$T/lib.drl" | "$DRL" >"$T/out" 2>"$T/err"
grep -qx "3 psi" "$T/out" && ok || bad "failed_use_can_be_retried"
# commands and dropped lines count: later errors name the line typed
printf ':runs\n:help\nprint(nope)\n' | "$DRL" >"$T/out" 2>"$T/err"
grep -q "^<stdin>:3:7: error: unknown name 'nope'" "$T/err" && ok || bad "line_numbers_count_command_lines"
# a top-level line that opens with a bracket reports its error once
printf '{ a: 1 } }\n' | "$DRL" >"$T/out" 2>"$T/err"
[ "$(grep -c error "$T/err")" -eq 1 ] && ok || bad "bracket_first_line_reports_one_error"
# an error that more lines cannot fix is reported at once, not held open
printf 'print(1 @ 2\nprint(5)\n' | "$DRL" >"$T/out" 2>"$T/err"
grep -q "1:9: error: unexpected character '@'" "$T/err" && grep -qx 5 "$T/out" && ok || bad "lexical_error_in_brackets_is_reported_at_once"
# :load of a missing file: piped session exits 66, and :reload skips it
printf ':load %s/missing.drl\n:reload\n' "$T" | "$DRL" >"$T/out" 2>"$T/err"
[ $? -eq 66 ] && ok || bad "piped_load_failure_sets_the_exit_status"
grep -q "nothing loaded yet" "$T/out" && ok || bad "missing_file_is_not_remembered_for_reload"
# a bare signal prints a summary: rows, min, mean, max (and where)
printf 'use "thesis"\nrun r { drill: d75k, strata: bench, feed: 1000 psi, rpm: 60 rpm, until: time >= 5 s }\nr.prot\nprint peak(r.prot), trough(r.prot), mean(r.prot)\n' | "$DRL" >"$T/out" 2>"$T/err"
grep -Eq '^r\.prot: [0-9]+ rows, min [0-9.]+ psi, mean [0-9.]+ psi, max [0-9.]+ psi \(at [0-9.]+ ft, [0-9.]+ s\)$' "$T/out" && ok || bad "signal_prints_a_summary"
# ... whose figures are the queries' own (to the summary's 4 digits)
"${PY:-python3}" - "$T/out" <<'PYEOF' && ok || bad "signal_summary_agrees_with_peak_trough_mean"
import re, sys
out = open(sys.argv[1]).read()
m = re.search(r"r\.prot: (\d+) rows, min (\S+) psi, mean (\S+) psi, max (\S+) psi", out)
q = re.search(r"^(\S+) psi (\S+) psi (\S+) psi$", out, re.M)
lo, mean, hi = map(float, m.group(2, 3, 4))
peak, trough, avg = map(float, q.groups())
assert int(m.group(1)) == 501, m.group(1)  # 5 s logged every 10 ms, from 0
for a, b in ((lo, trough), (mean, avg), (hi, peak)):
    assert abs(a - b) <= 5e-4 * abs(b) + 1e-9, (a, b)
PYEOF
echo "repl (piped): $pass passed, $fail failed"
pf=$fail
PY=$(command -v python3 || echo /usr/bin/python3)
mkdir -p "$T/home"
EDIT=0
ldd "$DRL" 2>/dev/null | grep -q libedit && EDIT=1
if DRL="$DRL" DRL_EDITLINE=$EDIT TMPHOME="$T/home" timeout 120 "$PY" tests/repl/pty_test.py; then
    :
else
    pf=$((pf + 1))
fi
if DRL="$DRL" DRL_EDITLINE=$EDIT TMPHOME="$T/home" timeout 180 "$PY" tests/repl/pty_fields.py; then
    :
else
    pf=$((pf + 1))
fi
[ "$pf" -eq 0 ]
