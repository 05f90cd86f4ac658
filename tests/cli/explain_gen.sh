#!/bin/sh
# explain and compare on time logs written by tests/tools/drillgen.py (its
# own drill: lags solved exactly, the thesis' rock laws, nothing of drl's
# code), one case for each failure issue 15 names: the right effect or
# the right "model off" named, nothing claimed on a clean or merely
# mis-specified log, every channel's error after within 1.2 of the true
# noise, no periodic line where there is no sine, the noise floor of a
# held log right, compare right on a log from rest, windows.  What each
# case asserts is drillgen.py's judge (its truth against the JSON report):
# a field the report lacks fails, marked "(no field ...)".
# The benchmark (tests/bench/bench_explain.sh) runs other seeds.
. "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
GEN=tests/tools/drillgen.py
MODEL= EXTRA=

# verdicts FILE CASE STATUS: each line of the judge's a pass or a
# failure; a judge that failed, or judged nothing, fails the case
verdicts() {
    n=0
    while IFS= read -r line; do
        case $line in
        "ok:  "*) ok; n=$((n + 1)) ;;
        FAIL:*) bad "$2: ${line#FAIL: }"; n=$((n + 1)) ;;
        esac
    done <"$1"
    if [ "$n" -eq 0 ]; then bad "$2: the judge judged nothing"; tail -3 "$1"; fi
    if [ "$3" -ne 0 ] && ! grep -q '^FAIL:' "$1"; then
        bad "$2: the judge exits $3"; tail -3 "$1"
    fi
}
# explain_case NAME FIELDS GENARGS...: the log, explain on it with the
# declared model (FIELDS added to the statement), judged against its truth
explain_case() {
    cn=$1 fields=$2
    shift 2
    if ! "$PY" "$GEN" "$T/$cn.csv" --drl "$T/$cn.drl" --duration 30 "$@" 2>"$T/$cn.generr"; then
        bad "$cn: drillgen $*"; cat "$T/$cn.generr"; return
    fi
    { cat "$T/$cn.drl"; echo "$EXTRA"; echo "explain why { model: ${MODEL:-declared}, data: log$fields }"; } >"$T/$cn.x.drl"
    if "$DRL" explain "$T/$cn.x.drl" --json "$T/$cn.json" >"$T/$cn.out" 2>"$T/$cn.err"; then
        js=0
        "$PY" "$GEN" judge "$T/$cn.truth.json" "$T/$cn.json" explain >"$T/$cn.judge" 2>&1 || js=$?
        verdicts "$T/$cn.judge" "$cn" "$js"
    else
        bad "$cn: drl explain exits $?"; head -5 "$T/$cn.err"
    fi
}
# compare_case NAME FIELDS SAMPLES GENARGS...: compare, judged; SAMPLES
# the window's count ("" for the whole log)
compare_case() {
    cn=$1 fields=$2 ns=$3
    shift 3
    if ! "$PY" "$GEN" "$T/$cn.csv" --drl "$T/$cn.drl" --duration 30 "$@" 2>"$T/$cn.generr"; then
        bad "$cn: drillgen $*"; cat "$T/$cn.generr"; return
    fi
    { cat "$T/$cn.drl"; echo "compare c { model: declared, data: log$fields }"; } >"$T/$cn.c.drl"
    if "$DRL" compare "$T/$cn.c.drl" --json "$T/$cn.c.json" >"$T/$cn.c.out" 2>"$T/$cn.c.err"; then
        js=0
        "$PY" "$GEN" judge "$T/$cn.truth.json" "$T/$cn.c.json" compare $ns >"$T/$cn.c.judge" 2>&1 || js=$?
        verdicts "$T/$cn.c.judge" "$cn" "$js"
    else
        bad "$cn: drl compare exits $?"; head -5 "$T/$cn.c.err"
    fi
}

# --- the generator itself ------------------------------------------------
expect_exit drillgen_help_is_0 0 "$PY" "$GEN" --help
mkdir -p "$T/self"
if "$PY" tests/tools/drillgen_test.py "$T/self" >"$T/self.out" 2>&1; then ok; else
    bad "drillgen's physics, read back with pandas"; cat "$T/self.out"; fi
expect_exit drillgen_unknown_effect_is_an_error 1 "$PY" "$GEN" "$T/x.csv" --fx sparkle:feed:a=1

# --- clean and mis-specified logs: nothing claimed ----------------------
explain_case clean "" --seed 101
compare_case clean_compare "" "" --seed 101
# the declared model 5-15 % off in one parameter: "the model is off", no effect
explain_case feed_tau_short "" --seed 102 --off feed_tau=0.9
explain_case rot_gain_low "" --seed 103 --off rot_gain=0.93
explain_case rock_faster "" --seed 104 --rock-factor 1.12
# c0 60 psi above the declared: a prot offset fits as well
explain_case c0_off "" --seed 105 --c0 385

# --- in the vocabulary ------------------------------------------------------
explain_case rpm_gain "" --seed 106 --fx gain:rpm:g=0.85
# a transport delay on the feed drive: command_delay, not asymmetric_lag
explain_case command_delay "" --seed 107 --fx command_delay:feed_cmd:tau=0.3
explain_case command_delay_and_gain "" --seed 108 --fx command_delay:feed_cmd:tau=0.3 --fx gain:rpm:g=0.9
# free: [feed_gain, rot_gain] must not take a rpm sensor gain as rot_gain
MODEL=declared_free
EXTRA='model declared_free = model { drill: rig, strata: bench, from: 0.1 ft, free: ["feed_gain", "rot_gain"] }'
explain_case rpm_gain_free "" --seed 109 --fx gain:rpm:g=0.91
MODEL= EXTRA=
# a deadband on a log that starts after a rise (the play at its top)
explain_case deadband_after_rise "" --seed 110 --fx deadband:feed_cmd:width=150 --prelude 16 --prelude-feed 500

# --- out of the vocabulary: unexplained, with its signature ---------------
explain_case resonant_drive "" --seed 111 --fx oscillation:feed:hz=0.7,amp=30
explain_case spikes "" --seed 112 --fx spikes:prot:count=5,size=25

# --- logger artefacts -----------------------------------------------------
# a 10 Hz logger held at 400 Hz, quantised: the noise floor is the readings'
explain_case held_slew "" --seed 113 --hold 40 --quantise feed=0.5,prot=1 --fx slew_limit:feed:up=400,down=300
# a 0.01 ft depth encoder: no false delay
explain_case encoder_asym "" --seed 114 --depth-lsb 0.01 --fx asymmetric_lag:rpm:tau_up=0.4,tau_down=0.9
# CSV quirks (BOM, CRLF, columns renamed and reordered, rop in m/h, an
# index and unmapped columns, time from 1000 s), and droop
explain_case messy_droop "" --seed 115 --names messy --bom --crlf --extra --t0 1000 --fx droop:rpm:k=0.003
# from rest: compare starts from the logged outputs by default
compare_case from_rest "" "" --seed 116 --from-rest
explain_case from_rest_explain "" --seed 116 --from-rest
# initial: "steady" starts the drives at the first command's steady state:
# on this log the first seconds are off by far more than the noise
{ cat "$T/from_rest.drl"; echo 'compare c { model: declared, data: log, initial: "steady" }'; } >"$T/steady.c.drl"
if "$DRL" compare "$T/steady.c.drl" --json "$T/steady.json" >"$T/steady.out" 2>"$T/steady.err"; then
    if "$PY" -c "import json, sys; r = json.load(open('$T/steady.json')); t = json.load(open('$T/from_rest.truth.json'))
sys.exit(0 if r['channels']['feed']['rmse'] > 2 * t['floor']['feed'] else 1)"; then ok; else
        bad "from_rest: initial \"steady\" fits a log from rest as well as the default"; fi
else
    bad "from_rest: compare with initial: \"steady\" exits $?"; head -3 "$T/steady.err"
fi

# --- windows ----------------------------------------------------------------
compare_case window_time ", window: time 10 s .. 25 s" 6001 --seed 117
explain_case window_gain ", window: time 5 s .. 25 s" --seed 118 --fx gain:rpm:g=0.88

echo "explain_gen: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
