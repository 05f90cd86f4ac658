#!/bin/sh
# The suite runner (tests/suites.sh) itself: a failing suite does not stop
# the ones after it, the summary names the failed ones, the exit is 1 when
# any failed and 0 when none did, and the tests are counted from what the
# suites print.
here=$(cd "$(dirname "$0")" && pwd)
# the runner that runs this test keeps its logs there: the nested runners
# below must not clear them
unset SUITES_LOGS
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# fake suites: one fails first, the others come after it
cat >"$T/bad.sh" <<'SH'
echo "FAIL: the_fake_assertion"
echo "bad: 2 passed, 1 failed"
exit 1
SH
cat >"$T/good.sh" <<'SH'
echo "ran" >"$MARK"
echo "good: 4 passed, 0 failed, 1 retried"
SH
MARK="$T/good.ran" SUITES_LOGS="$T/logs" sh "$here/suites.sh" fake "$T/bad.sh" \
    "unit=printf '[==========] 5 test(s) run.\n'" "$T/good.sh" >"$T/out" 2>&1
rc=$?
last=$(tail -n 1 "$T/out")
[ "$rc" -eq 1 ] && ok || bad "a_failed_suite_exits_1 (got $rc)"
[ -f "$T/good.ran" ] && ok || bad "suites_after_a_failed_one_still_run"
grep -q "^=== .*bad$" "$T/out" && grep -q "^=== unit$" "$T/out" && grep -q "^=== .*good$" "$T/out" \
    && ok || bad "each_suite_has_a_header"
case $last in
    "fake: 3 suites, 2 passed, 1 failed ("*"bad); 12 tests") ok ;;
    *) bad "summary_names_the_failed_suite_and_counts_the_tests: '$last'" ;;
esac
grep -q "^FAIL: the_fake_assertion" "$T/logs/"*bad.log && ok || bad "each_suite_output_is_kept"
# the failed suite's FAIL lines come again, above the summary
[ "$(grep -c '^FAIL: the_fake_assertion' "$T/out")" -eq 2 ] && ok || bad "failures_are_repeated_above_the_summary"

# all passing: exit 0, the summary says 0 failed
MARK="$T/good2.ran" sh "$here/suites.sh" fake2 "$T/good.sh" "two=true" >"$T/out" 2>&1
rc=$?
[ "$rc" -eq 0 ] && ok || bad "all_passing_exits_0 (got $rc)"
[ "$(tail -n 1 "$T/out")" = "fake2: 2 suites, 2 passed, 0 failed; 4 tests" ] && ok \
    || bad "all_passing_summary: '$(tail -n 1 "$T/out")'"

# a suite killed by a signal is a failure too, and names: tests/x/run.sh is x
mkdir -p "$T/tests/area"
printf 'kill -9 $$\n' >"$T/tests/area/run.sh"
(cd "$T" && sh "$here/suites.sh" fake3 tests/area/run.sh) >"$T/out" 2>&1
rc=$?
[ "$rc" -eq 1 ] && [ "$(tail -n 1 "$T/out")" = "fake3: 1 suites, 0 passed, 1 failed (area); 0 tests" ] \
    && ok || bad "a_killed_suite_fails_and_is_named_by_its_folder: exit $rc, '$(tail -n 1 "$T/out")'"

# beside:SUITE runs in a second lane, at the same time as the others:
# the main lane's suite waits (5 s at most) for what the beside one writes
cat >"$T/writer.sh" <<'SH'
echo "beside" >"$MARK"
echo "FAIL: the_beside_assertion"
echo "writer: 1 passed, 1 failed"
exit 1
SH
cat >"$T/waiter.sh" <<'SH'
i=0
while [ ! -f "$MARK" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
[ -f "$MARK" ] && echo "waiter: 1 passed, 0 failed" || { echo "waiter: 0 passed, 1 failed"; exit 1; }
SH
MARK="$T/lane.mark" sh "$here/suites.sh" fake4 "beside:$T/writer.sh" "$T/waiter.sh" "three=true" >"$T/out" 2>&1
rc=$?
last=$(tail -n 1 "$T/out")
grep -q "^=== .*waiter: passed" "$T/out" && ok || bad "a_beside_suite_runs_at_the_same_time_as_the_others"
[ "$rc" -eq 1 ] && ok || bad "a_failed_beside_suite_exits_1 (got $rc)"
case $last in
    "fake4: 3 suites, 2 passed, 1 failed ("*"writer); 3 tests") ok ;;
    *) bad "a_beside_suite_is_counted_and_named_in_the_summary: '$last'" ;;
esac
grep -q "^FAIL: the_beside_assertion" "$T/out" && ! grep -q "^beside$" "$T/out" \
    && ok || bad "a_beside_suite_shows_its_FAIL_lines_above_the_summary_and_no_other_output"

echo "suites runner: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
