#!/bin/sh
# --jobs and DRL_JOBS: a tune's and an explain's results are the same on
# 1, 2 and 4 threads (text and JSON, timing aside); the threads are there;
# Ctrl-C still stops a threaded tune with its best point; bad counts are
# refused.  No timing is asserted (the speed-ups are `make bench`'s).
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3

# the report without its clock: "in 0.92 s" and JSON seconds
untimed() { sed -E 's/ in [0-9.]+ s/ in - s/' "$1"; }
json_same() {
    "$PY" - "$@" <<'PYEOF'
import json, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in ("seconds",)}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
docs = [json.load(open(p)) for p in sys.argv[1:]]
def conv(d):  # a tune's convergence rows: evaluation, cost, seconds
    for t in d.get("tunes", []):
        t["convergence"] = [c[:2] for c in t.get("convergence", [])]
    return d
docs = [strip(conv(d)) for d in docs]
assert all(d == docs[0] for d in docs[1:]), "the reports differ"
PYEOF
}

for j in 1 2 4; do
    expect_exit "tune_jobs_${j}_is_0" 0 "$DRL" tune --jobs $j --set evals=40 \
        --json "$T/tune$j.json" examples/tune-robust.drl
    untimed "$T/out" >"$T/tune$j.out"
done
if cmp -s "$T/tune1.out" "$T/tune2.out" && cmp -s "$T/tune1.out" "$T/tune4.out"; then ok
else bad "tune_report_is_the_same_on_1_2_4_threads"; diff "$T/tune1.out" "$T/tune4.out" | head; fi
if grep -q "^tune robust: LN_SBPLX, 40 evaluations (320 simulations)" "$T/tune2.out"; then ok
else bad "tune_counts_every_scenario_simulated_on_threads"; head -3 "$T/tune2.out"; fi
if json_same "$T/tune1.json" "$T/tune2.json" "$T/tune4.json"; then ok
else bad "tune_json_is_the_same_on_1_2_4_threads"; fi

for j in 1 2 4; do
    expect_exit "explain_jobs_${j}_is_0" 0 "$DRL" explain --jobs $j \
        --json "$T/ex$j.json" examples/explain-rock-band.drl
    untimed "$T/out" >"$T/ex$j.out"
done
if cmp -s "$T/ex1.out" "$T/ex2.out" && cmp -s "$T/ex1.out" "$T/ex4.out"; then ok
else bad "explain_report_is_the_same_on_1_2_4_threads"; diff "$T/ex1.out" "$T/ex4.out" | head; fi
if grep -q 'rock_band' "$T/ex4.out"; then ok; else bad "explain_on_4_threads_finds_the_band"; fi
if json_same "$T/ex1.json" "$T/ex2.json" "$T/ex4.json"; then ok
else bad "explain_json_is_the_same_on_1_2_4_threads"; fi

# most_threads CMD...: the most threads the command had at once, sampled
# from /proc until it ends (the maps are most of a robust tune's time)
most_threads() {
    "$@" >"$T/threads.out" 2>&1 &
    pid=$!
    most=1
    while kill -0 $pid 2>/dev/null; do
        n=$(ls /proc/$pid/task 2>/dev/null | wc -l)
        [ "$n" -gt "$most" ] && most=$n
        sleep 0.01
    done
    wait $pid
    echo $most
}
most=$(DRL_JOBS=3 most_threads "$DRL" tune --set evals=60 examples/tune-robust.drl)
if [ "$most" -eq 3 ]; then ok; else bad "drl_jobs_3_runs_three_threads: saw at most $most"; fi
most=$(DRL_JOBS=3 most_threads "$DRL" tune --jobs 1 --set evals=40 examples/tune-robust.drl)
if [ "$most" -eq 1 ]; then ok; else bad "jobs_option_overrides_drl_jobs: saw $most threads"; fi
# the default is the CPUs the process may use: one under taskset -c 0
if command -v taskset >/dev/null; then
    most=$(most_threads taskset -c 0 "$DRL" tune --set evals=40 examples/tune-robust.drl)
    if [ "$most" -eq 1 ]; then ok; else bad "default_jobs_follow_the_cpu_affinity: saw $most threads"; fi
fi

# Ctrl-C in a threaded search: the best point so far, exit 130
"$DRL" tune --jobs 4 --set evals=100000 examples/tune-robust.drl >"$T/int" 2>&1 &
pid=$!
wait_cpu $pid 150
kill -INT $pid
n=0
while kill -0 $pid 2>/dev/null && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
if kill -0 $pid 2>/dev/null; then
    kill -KILL $pid; wait $pid 2>/dev/null
    bad "threaded_tune_stops_on_sigint: still running 30 s after SIGINT"
else
    wait $pid
    rc=$?
    if [ $rc -eq 130 ] && grep -q "interrupted after" "$T/int"; then ok
    else bad "threaded_tune_stops_on_sigint_with_its_best_point: exit $rc"; tail -3 "$T/int"; fi
fi

# bad counts: located, exit 64
for v in 0 257 x 2x -1; do
    expect_exit "jobs_${v}_is_refused" 64 "$DRL" tune --jobs "$v" examples/tune-robust.drl
    expect_err "jobs_${v}_says_what_it_wants" "drl: tune: --jobs expects a count of threads from 1 to 256, got '$v'"
done
expect_exit jobs_without_a_value_is_refused 64 "$DRL" explain examples/explain-rock-band.drl --jobs
expect_err jobs_without_a_value_says_so "--jobs expects a value (--jobs N)"
DRL_JOBS=none expect_exit drl_jobs_bad_is_refused 64 "$DRL" run examples/thesis-7-1.drl
expect_err drl_jobs_bad_names_the_variable "drl: run: DRL_JOBS expects a count of threads from 1 to 256, got 'none'"
DRL_JOBS= expect_exit drl_jobs_empty_is_unset 0 "$DRL" run examples/thesis-7-1.drl
expect_exit jobs_in_help 0 "$DRL" run --help
if grep -q -- "--jobs N" "$T/out"; then ok; else bad "run_help_lists_jobs"; fi

echo "cli/jobs: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
