#!/bin/sh
# The user's first hour (issue 16): no dead ends on the command line.
# --out makes its folder; --help on every command; drl help TOPIC; did
# you mean; one message prefix; 130 for an interrupted command; the
# scorecard's known failures; --strata FILE; drl strata's columns; the
# progress line on a terminal only; a staged make install whose drl runs
# an installed example.  Prints "N passed, M failed".
. "$(dirname "$0")/lib.sh"
SRC=$(pwd)
EX=$SRC/examples
DRL=$(cd "$(dirname "$DRL")" && pwd)/$(basename "$DRL")
# the tuning example without its prints and asserts (a short or stopped
# search need not meet them), and with a global search that never stops
# on its own
sed '/^print /,$d' "$EX/tune-7-4.drl" >"$T/tune.drl"
sed 's/evals: evals, seed: 1/global: "GN_CRS2_LM", global_evals: evals, evals: 10, seed: 1/' \
    "$T/tune.drl" >"$T/tune-forever.drl"

# ---- --out DIR is made as mkdir -p makes it, for every command with one
cd "$T" || exit 1
expect_exit out_run_makes_nested_folders 0 "$DRL" run "$EX/thesis-7-4.drl" --out new/a/b
if [ -f new/a/b/sec7_4.csv ] && [ -f new/a/b/sec7_3.csv ]; then ok; else bad "out_run_writes_logs_into_the_new_folder"; fi
expect_exit out_tune_makes_its_folder 0 "$DRL" tune "$T/tune.drl" --set evals=20 --out tuned/x --json tuned/x/report.json
if [ -f tuned/x/t74.drl ] && [ -f tuned/x/report.json ]; then ok; else bad "out_tune_writes_its_snippet_and_json"; fi
expect_exit out_identify_makes_its_folder 0 "$DRL" identify "$EX/identify-d75k-feed.drl" --out idf/1
[ -d idf/1 ] && ok || bad "out_identify_folder_exists"
expect_exit out_plot_makes_its_folder 0 "$DRL" plot new/a/b/sec7_4.csv --out figs/p
[ -f figs/p/drl_plot.svg ] || [ -f figs/p/drl_plot.svg.gp ] && ok || bad "out_plot_writes_the_figure"
expect_exit out_report_makes_its_folder 0 "$DRL" report new/a/b/sec7_4.csv --out figs/r
[ -f figs/r/drl_report.html ] && ok || bad "out_report_writes_the_page"
expect_exit out_demo_figures_makes_nested_folders 0 "$DRL" demo --figures demo/f/g
[ -d demo/f/g ] && ok || bad "demo_figures_folder_exists"
expect_exit json_folder_is_made_too 0 "$DRL" tune "$T/tune.drl" --set evals=20 --json rep/x/t.json
[ -f rep/x/t.json ] && ok || bad "json_folder_holds_the_report"
expect_exit out_for_a_missing_script_is_66 66 "$DRL" run nope.drl --out notmade
[ ! -e notmade ] && ok || bad "out_for_a_missing_script_makes_no_folder"
expect_exit out_existing_folder_is_fine 0 "$DRL" run "$EX/thesis-7-4.drl" --out new/a/b --only sec7_4
: >afile
for c in run tune compare identify explain; do
    expect_exit "out_${c}_under_a_file_is_74" 74 "$DRL" $c "$EX/thesis-7-4.drl" --out afile/sub
    expect_err "out_${c}_under_a_file_names_the_file" "drl: $c: --out afile/sub: cannot make it: 'afile' is not a folder"
done
expect_exit out_plot_onto_a_file_is_74 74 "$DRL" plot new/a/b/sec7_4.csv --out afile
expect_err out_plot_onto_a_file_says_so "drl: plot: --out afile: it is a file, not a folder"
expect_exit out_report_onto_a_file_is_74 74 "$DRL" report new/a/b/sec7_4.csv --out afile
expect_exit out_demo_figures_under_a_file_is_74 74 "$DRL" demo --figures afile/x
expect_err out_demo_figures_names_the_file "drl: demo: --figures afile/x: cannot make it: 'afile' is not a folder"
if [ "$(id -u)" != 0 ]; then
    mkdir ro && chmod 555 ro
    expect_exit out_without_permission_is_74 74 "$DRL" run "$EX/thesis-7-4.drl" --out ro/x
    expect_err out_without_permission_names_the_path "drl: run: --out ro/x: cannot make 'ro/x': Permission denied"
    expect_exit out_unwritable_folder_is_74 74 "$DRL" run "$EX/thesis-7-4.drl" --out ro
    expect_err out_unwritable_folder_says_so "drl: run: --out ro: cannot write in it: Permission denied"
    chmod 755 ro
else
    echo "firsthour: as root, the permission cases are not tested (root writes anywhere)"
fi
cd "$SRC" || exit 1

# ---- --help and -h on every command, wherever on the line
cmds="run check tune compare identify explain plot report plc demo scenario scorecard actuators strata repl help version"
for c in $cmds; do
    for h in --help -h; do
        expect_exit "help_${c}_${h}_is_0" 0 "$DRL" $c $h
        if head -n 1 "$T/out" | grep -q "^usage: drl $c"; then ok; else bad "help_${c}_${h}_prints_its_usage"; head -3 "$T/out"; fi
        if [ ! -s "$T/err" ]; then ok; else bad "help_${c}_${h}_is_quiet_on_stderr"; cat "$T/err"; fi
    done
    expect_exit "drl_help_${c}_is_0" 0 "$DRL" help $c
    if head -n 1 "$T/out" | grep -q "^usage: drl $c"; then ok; else bad "drl_help_${c}_prints_its_usage"; fi
done
# after a file and other options too, and never mistaken for a value
expect_exit help_after_options_is_0 0 "$DRL" run examples/thesis-7-4.drl --out "$T/never" --help
if [ ! -e "$T/never" ]; then ok; else bad "help_after_options_runs_nothing"; fi
expect_exit help_as_an_option_value_is_a_value 66 "$DRL" run --only --help "$T/none.drl"
for c in run tune plot plc scenario; do
    "$DRL" $c --help >"$T/out"
    for o in $(grep -o -- '--[a-z][a-z-]*' "$T/out" | sort -u); do
        [ "$o" = --help ] && continue
        "$DRL" $c $o >/dev/null 2>"$T/err"
        if ! grep -q "unknown option" "$T/err"; then ok; else bad "help_${c}_lists_${o}_which_it_takes"; fi
    done
done
for v in -V --version version; do
    expect_exit "version_${v}_is_0" 0 "$DRL" $v
    if grep -qx "drl [0-9.]*" "$T/out"; then ok; else bad "version_${v}_prints_it"; fi
done

# ---- drl help TOPIC: commands, statements, builtins; unknown topics
expect_exit help_builtin_is_0 0 "$DRL" help peak
if grep -q "^peak(" "$T/out"; then ok; else bad "help_peak_gives_its_signature"; fi
expect_exit help_unknown_topic_is_64 64 "$DRL" help peek
if head -n 1 "$T/err" | grep -qx "drl: help: no topic 'peek'; did you mean 'peak'?"; then ok; else bad "help_unknown_topic_suggests_the_nearest"; cat "$T/err"; fi
if [ "$(tail -c 1 "$T/err" | od -An -c | tr -d ' ')" = '\n' ]; then ok; else bad "help_unknown_topic_ends_in_a_newline"; fi
for g in commands builtins; do
    if grep -q "^$g:" "$T/err"; then ok; else bad "help_unknown_topic_lists_the_$g"; fi
done
expect_exit help_without_topic_is_0 0 "$DRL" help
for g in commands builtins; do
    if grep -q "^$g:" "$T/out"; then ok; else bad "help_without_topic_lists_the_$g"; fi
done
expect_exit help_far_topic_is_64 64 "$DRL" help xyzzyq
if head -n 1 "$T/err" | grep -qx "drl: help: no topic 'xyzzyq'"; then ok; else bad "help_far_topic_suggests_nothing"; cat "$T/err"; fi
# every topic drl help lists, it can show: the list and the help agree
"$DRL" help xyzzyq 2>"$T/topics"
for w in $(sed 's/^[a-z]*://; s/,/ /g' "$T/topics" | tail -n +2); do
    "$DRL" help "$w" >/dev/null 2>&1 || bad "help_lists_$w_but_cannot_show_it"
done
ok

# ---- did you mean: commands and every command's options
expect_exit unknown_command_is_64 64 "$DRL" rnu
expect_err unknown_command_suggests "drl: unknown command 'rnu'; did you mean 'run'?"
expect_exit unknown_option_is_64 64 "$DRL" run examples/thesis-7-4.drl --outt x
expect_err unknown_option_suggests "drl: run: unknown option '--outt'; did you mean '--out'?"
for pair in "tune --jsn" "compare --dat" "identify --jsoon" "explain --ot" "plot --strat" \
            "report --titel" "plc --prt" "demo --figure" "scenario --evry" "check --hlep"; do
    set -- $pair
    expect_exit "unknown_option_$1_is_64" 64 "$DRL" $1 $2
    if grep -q "^drl: $1: unknown option '$2'; did you mean '--" "$T/err"; then ok; else bad "unknown_option_$1_suggests"; cat "$T/err"; fi
done
expect_exit option_without_value_is_64 64 "$DRL" run examples/thesis-7-4.drl --out
expect_err option_without_value_says_so "drl: run: --out expects a value (--out DIR)"

# ---- one prefix: a message with no place starts "drl: CMD: "
expect_exit missing_script_is_66 66 "$DRL" run "$T/nope.drl"
if [ "$(cat "$T/err")" = "drl: run: cannot read '$T/nope.drl': No such file or directory" ]; then ok; else bad "missing_script_has_the_prefix"; cat "$T/err"; fi
for c in check tune compare identify explain; do
    expect_exit "missing_script_${c}_is_66" 66 "$DRL" $c "$T/nope.drl"
    expect_err "missing_script_${c}_has_the_prefix" "drl: $c: cannot read"
done
printf 'let x = 1 psi + 1 ft\n' >"$T/unit.drl"
expect_exit located_error_is_65 65 "$DRL" run "$T/unit.drl"
if head -n 1 "$T/err" | grep -q "^$T/unit.drl:1:"; then ok; else bad "located_error_keeps_file_line_col"; cat "$T/err"; fi

# drl plc's messages have the prefix too: a port already taken
P=$((20000 + $$ % 20000))
"$DRL" plc --port $P --duration 5 >"$T/plc1" 2>&1 &
PLC=$!
i=0
while ! grep -q listening "$T/plc1" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
expect_exit plc_port_taken_is_74 74 "$DRL" plc --port $P --duration 1
expect_err plc_port_taken_has_the_prefix "drl: plc: cannot listen on 127.0.0.1:$P"
kill $PLC 2>/dev/null
wait $PLC 2>/dev/null

# ---- the scorecard: known failures are known, not failures
expect_exit scorecard_with_known_failures_only_is_0 0 "$DRL" scorecard
for id in S11 S22 E72; do
    if grep -q "^$id  *known " "$T/out"; then ok; else bad "scorecard_marks_${id}_known"; fi
done
if grep -q "known failure:" "$T/out"; then ok; else bad "scorecard_gives_the_reason"; fi
if ! grep -q "FAIL" "$T/out"; then ok; else bad "scorecard_has_no_FAIL"; fi
if tail -n 1 "$T/out" | grep -qx "22 passed, 0 failed, 3 known failures"; then ok; else bad "scorecard_total_counts_known_apart"; tail -n 1 "$T/out"; fi

# ---- --strata: a stdlib name, a stratdata table, a .drl file
L=$T/new/a/b/sec7_4.csv
expect_exit strata_stdlib_name_is_0 0 "$DRL" plot "$L" --strata bench --out "$T/s"
expect_exit strata_unknown_name_is_64 64 "$DRL" plot "$L" --strata pit --out "$T/s"
expect_err strata_unknown_name_suggests "drl: plot: --strata pit: no strata 'pit' in the stdlib or as a file; did you mean 'bench'?"
if ! grep -q "<drl\|load_log\|log_1_" "$T/err"; then ok; else bad "strata_error_quotes_no_generated_script"; cat "$T/err"; fi
expect_exit strata_not_a_strata_is_64 64 "$DRL" report "$L" --strata ph120a --out "$T/s"
expect_err strata_not_a_strata_says_what_it_is "drl: report: --strata ph120a: 'ph120a' is <a drill> in the stdlib, not a strata"
expect_exit strata_table_file_is_0 0 "$DRL" plot "$L" --strata examples/stratdata2.txt --name tab --out "$T/s"
sed 's/0.4889 0.6191/0.4889 O.6191/' examples/stratdata2.txt >"$T/typo.txt"
expect_exit strata_bad_table_is_65 65 "$DRL" plot "$L" --strata "$T/typo.txt" --out "$T/s"
expect_err strata_bad_table_names_its_line "drl: plot: --strata: $T/typo.txt:"
expect_exit strata_missing_file_is_66 66 "$DRL" plot "$L" --strata "$T/none.txt" --out "$T/s"
cat >"$T/mine.drl" <<'EOF'
use "thesis"
strata pit = layers(2 ft, [bankston_fork, sandy_shale])
EOF
expect_exit strata_drl_file_with_one_is_0 0 "$DRL" plot "$L" --strata "$T/mine.drl" --name one --out "$T/s"
if grep -q "Sandy Shale" "$T/s/one.svg" 2>/dev/null || grep -q "Sandy Shale" "$T/s/one.svg.gp" 2>/dev/null; then ok; else bad "strata_drl_file_layers_are_shaded"; fi
expect_exit strata_drl_file_and_name_is_0 0 "$DRL" report "$L" --strata "$T/mine.drl:pit" --out "$T/s"
expect_exit strata_drl_file_wrong_name_is_64 64 "$DRL" plot "$L" --strata "$T/mine.drl:pt" --out "$T/s"
expect_err strata_drl_file_wrong_name_suggests "no strata 'pt' in $T/mine.drl; did you mean 'pit'?"
printf 'strata pat = layers(3 ft, [bankston_fork])\n' >>"$T/mine.drl"
expect_exit strata_drl_file_with_two_is_64 64 "$DRL" plot "$L" --strata "$T/mine.drl" --out "$T/s"
expect_err strata_drl_file_with_two_asks_which "the file defines 2 strata (pit, pat): say which"
printf 't,depth\n0,1\n1,x\n' >"$T/bad.csv"
expect_exit plot_bad_log_is_65 65 "$DRL" plot "$T/bad.csv" --out "$T/s"
if [ "$(cat "$T/err")" = "drl: plot: $T/bad.csv:3:3: expected a number in column 'depth', found 'x'" ]; then ok; else bad "plot_bad_log_names_the_csv_line"; cat "$T/err"; fi
expect_exit plot_unknown_signal_is_65 65 "$DRL" plot "$L" --y foo --out "$T/s"
if ! grep -q "<drl\|signals: \[" "$T/err"; then ok; else bad "plot_unknown_signal_quotes_no_generated_script"; cat "$T/err"; fi

# ---- drl strata: the columns line up, however long the values
cat >"$T/long.txt" <<'EOF'
0 0.00117812345 0.9 1.085 1.443 0.6364 5.046 0.791 0.000235 0.9 0.085
1000.125 0.49012 0.4889 0.6191 2.8638 1.6986 14.525123 0.664 0.098 0.4889 -0.3809
EOF
expect_exit strata_long_values_is_0 0 "$DRL" strata "$T/long.txt"
if python3 - "$T/out" <<'PYEOF'
import re, sys
rows = open(sys.argv[1]).read().splitlines()
starts = [[m.start() for m in re.finditer(r"(?:(?<=  )|^)\S", r)] for r in rows]
# every row's columns start where the header's do
assert len(rows) == 3 and all(s == starts[0] for s in starts), starts
PYEOF
then ok; else bad "strata_columns_line_up"; cat "$T/out"; fi

# ---- 130: Ctrl-C or SIGTERM ends an interrupted command; progress only
# on a terminal, with an ETA on tune's bar
cat >"$T/long.drl" <<'EOF'
use "thesis"
run deep { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,
           from: 0.1 ft, until: time >= 1000000 s, limit: 1000000 s, log: 10 s }
EOF
printf 'use "%s"\n' "$T/long.drl" >"$T/uselong.drl"
# a run of a few seconds: long enough for a progress line
sed 's/1000000 s/250000 s/g' "$T/long.drl" >"$T/mid.drl"
if python3 - "$DRL" "$T" "$EX" <<'PYEOF'
import os, pty, re, select, signal, subprocess, sys, time, fcntl, struct, termios
drl, tmp, ex = sys.argv[1:4]
passed = failed = 0
def check(name, cond, detail=""):
    global passed, failed
    if cond: passed += 1
    else:
        failed += 1
        print("FAIL: %s %s" % (name, detail))

def interrupted(name, args, sig, after=0.5, want=130):
    p = subprocess.Popen([drl] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(after)
    p.send_signal(sig)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    check(name, p.returncode == want, "exit %r, stderr %r" % (p.returncode, err[-300:]))
    return out.decode(errors="replace"), err.decode(errors="replace")

interrupted("sigint_run_is_130", ["run", tmp + "/long.drl"], signal.SIGINT)
interrupted("sigterm_run_is_130", ["run", tmp + "/long.drl"], signal.SIGTERM)
out, err = interrupted("sigint_tune_is_130", ["tune", tmp + "/tune-forever.drl", "--set",
                       "evals=1000000", "--json", tmp + "/int.json"], signal.SIGINT, 1.0)
check("sigint_tune_keeps_and_reports_its_best_point",
      "interrupted after" in out and "controller t74 = rn_prot" in out, out[-300:])
check("sigint_tune_writes_its_json", os.path.getsize(tmp + "/int.json") > 0)
interrupted("sigint_plot_of_a_long_script_is_130", ["plot", tmp + "/uselong.drl",
            "--out", tmp + "/ip"], signal.SIGINT)
interrupted("sigint_report_of_a_long_script_is_130", ["report", tmp + "/uselong.drl",
            "--out", tmp + "/ip"], signal.SIGINT)
# demo and its figures: a gnuplot that takes its time
slow = tmp + "/slowplot"
with open(slow, "w") as f:
    f.write("#!/bin/sh\nsleep 2\ncat >/dev/null\n")
os.chmod(slow, 0o755)
os.environ["DRL_GNUPLOT"] = slow
interrupted("sigint_demo_figures_is_130", ["demo", "--figures", tmp + "/idemo"],
            signal.SIGINT, 1.0)
del os.environ["DRL_GNUPLOT"]
interrupted("sigint_explain_is_130", ["explain", ex + "/explain-plc-gain-and-slew.drl",
            "--out", tmp + "/ie"], signal.SIGINT, 1.0)
# not a terminal: not a byte of progress on stderr
for name, args in (("run", ["run", tmp + "/mid.drl", "--out", tmp + "/np"]),
                   ("tune", ["tune", tmp + "/tune.drl", "--set", "evals=1500"])):
    r = subprocess.run([drl] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       timeout=120)
    check("no_progress_when_stderr_is_not_a_terminal_" + name,
          r.returncode == 0 and r.stderr == b"", repr(r.stderr[:200]))

def on_pty(args, secs):
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(drl, [drl] + args)
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 160, 0, 0))
    buf, t0, first = b"", time.time(), None
    while True:
        r, _, _ = select.select([fd], [], [], 0.1)
        if r:
            try:
                c = os.read(fd, 4096)
            except OSError:
                break
            if not c:
                break
            if first is None and b"\r\x1b[K" in c:
                first = time.time() - t0
            buf += c
        # secs < 0: interrupt once the progress line is up
        if (secs > 0 and time.time() - t0 > secs) or (secs < 0 and first is not None):
            os.kill(pid, signal.SIGINT)
            secs = 0
    _, st = os.waitpid(pid, 0)
    return buf.decode(errors="replace"), first, os.waitstatus_to_exitcode(st)

# tune on a terminal: nothing in the first second, then a bar with an ETA,
# at most ten redraws a second
out, first, code = on_pty(["tune", tmp + "/tune-forever.drl", "--set", "evals=1000000"], 3.5)
bars = out.count("\r\x1b[Ktune t74 (global) [")
check("tune_bar_waits_a_second", first is not None and first >= 0.9, repr(first))
check("tune_bar_has_an_eta", ", ETA " in out and "(Ctrl-C: stop, keep the best)" in out,
      repr(out[:300]))
check("tune_bar_redraws_at_most_ten_times_a_second", 5 <= bars <= 30, "%d draws" % bars)
check("tune_bar_is_cleared_before_the_report",
      "\r\x1b[K" in out and "\r\x1b[Ktune t74: interrupted" not in out and
      "tune t74: interrupted" in out.split("\r\x1b[K")[-1], repr(out[-200:]))
check("tune_on_a_terminal_interrupted_is_130", code == 130, "exit %r" % code)
# explain on a terminal: its fits counted against those planned, with an
# ETA (the language's drl_script_opts.work for measured-data statements)
out, first, code = on_pty(["explain", ex + "/explain-plc-gain-and-slew.drl", "--out",
                           tmp + "/pe"], -1)
check("explain_progress_is_drawn_on_a_terminal", first is not None and first >= 0.9,
      repr(out[:300]))
check("explain_progress_counts_its_fits",
      re.search(r"\r\x1b\[Kexplain why \[[#.]+\] [0-9]+/[0-9]+ fits, [0-9.]+ s, ETA ", out),
      repr(out[:300]))
check("explain_on_a_terminal_interrupted_is_130", code == 130, "exit %r" % code)
# a run on a terminal: the progress line of drl_script_opts.work, drawn
# after a second and cleared before the run's summary
out, first, code = on_pty(["run", tmp + "/mid.drl"], 0)
check("run_progress_is_drawn_on_a_terminal", first is not None, repr(out[:200]))
check("run_progress_waits_a_second", first is not None and first >= 0.9, repr(first))
check("run_progress_names_the_run_and_its_eta", "\r\x1b[Krun deep [" in out and ", ETA " in out,
      repr(out[:200]))
check("run_progress_is_cleared_before_the_summary",
      "run deep: " in out.split("\r\x1b[K")[-1], repr(out[-200:]))
print("firsthour signals: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
PYEOF
then ok; else bad "signals_and_progress (above)"; fi

# ---- a staged install: the installed drl runs an installed example from
# an empty folder, and uninstall takes it all away
case $DRL in */drl) B=$(dirname "$DRL") ;; *) B=build ;; esac
S=$T/stage
if make -s -o "$DRL" install DESTDIR="$S" PREFIX=/usr BUILD="$B" >"$T/out" 2>&1; then ok; else bad "staged_install"; cat "$T/out"; fi
D=$S/usr/share/doc/drl
for f in README.md lang/reference.md lang/grammar.ebnf docs/reconstruction.md \
         examples/thesis-7-4.drl examples/stratdata2.txt; do
    [ -f "$D/$f" ] && ok || bad "install_puts_$f_under_share_doc_drl"
done
if grep -q "/usr/share/doc/drl" "$S/usr/share/man/man1/drl.1" && ! grep -q "source tree\.$" "$S/usr/share/man/man1/drl.1"; then ok; else bad "installed_man_page_names_the_installed_docs"; fi
mkdir "$T/empty"
( cd "$T/empty" && "$S/usr/bin/drl" run "$D/examples/thesis-7-4.drl" --out logs >"$T/out" 2>"$T/err" )
if [ $? -eq 0 ] && [ -f "$T/empty/logs/sec7_4.csv" ]; then ok; else bad "installed_drl_runs_an_installed_example"; cat "$T/err"; fi
( cd "$T/empty" && "$S/usr/bin/drl" strata "$D/examples/stratdata2.txt" >/dev/null ) && ok || bad "installed_drl_reads_the_installed_table"
make -s -o "$DRL" uninstall DESTDIR="$S" PREFIX=/usr BUILD="$B" >/dev/null 2>&1
left=$(find "$S" -type f | wc -l)
if [ "$left" -eq 0 ] && [ ! -d "$D" ]; then ok; else bad "uninstall_removes_every_file ($left left)"; find "$S" -type f; fi

echo "firsthour: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
