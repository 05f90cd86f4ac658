#!/bin/sh
# drl help knows every statement word and definition kind of the grammar
# (read from lang/grammar.ebnf, so a new statement without help fails
# here), shows a statement's fields one a line, and every reserved word
# (a choice such as hold, ramp, retract) has help and a refusal that says
# what it is.
#
#   DRL=build/drl sh tests/golden/help.sh
here=$(dirname "$0")
. "$here/lib.sh"
T=$(mktemp -d) || exit 2
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL help: $*"; fail=$((fail + 1)); }

# the statement keywords of the grammar's comment, less the words that are
# parts of statements, and the definition kinds of its 'kind' rule
words=$(tr '\n' ' ' <lang/grammar.ebnf | sed 's/.*Keywords://; s/(.*//' |
        tr -s ' ' '\n' | grep -E '^[a-z]+$')
kinds=$(sed -n '/^kind *=/,/;/p' lang/grammar.ebnf | grep -o '"[a-z]*"' | tr -d '"')
[ -n "$words" ] && [ -n "$kinds" ] || { echo "FAIL help: grammar not read"; exit 1; }
for w in $words $kinds; do
    if "$DRL" help "$w" >"$T/out" 2>"$T/err" && [ -s "$T/out" ]; then ok
    else bad "drl help $w: exit $?, $(head -n 1 "$T/err")"; fi
done

# a statement with a record lists its fields, one a line, with what each
# takes: run's 'until', tune's 'evals', explain's 'evals', guard's 'safe'
for t in "run until" "tune evals" "explain evals" "data columns" \
         "field-run driver" "guard safe" "plot window" "report plots" \
         "identify min_hold" "compare model"; do
    set -- $t
    if "$DRL" help "$1" 2>&1 | grep -q "^ \+$2: .* - "; then ok
    else bad "drl help $1 has no line for its field '$2'"; fi
done

# reserved choice words: help says what each is, 'let' refuses it saying so
for w in hold ramp retract depth thesis; do
    if "$DRL" help "$w" >/dev/null 2>&1; then ok; else bad "drl help $w"; fi
    printf 'let %s = 1\n' "$w" >"$T/s.drl"
    "$DRL" run "$T/s.drl" >/dev/null 2>"$T/err"
    if grep -q "error: '$w' is a .*; pick another name" "$T/err" &&
       ! grep -q "builtin" "$T/err"; then ok
    else bad "let $w: $(head -n 1 "$T/err")"; fi
done
printf 'let hold = 1\n' >"$T/s.drl"
"$DRL" run "$T/s.drl" >/dev/null 2>"$T/err"
grep -qx "$T/s.drl:1:1: error: 'hold' is a guard's safe action; pick another name" "$T/err" &&
    ok || bad "let hold: $(head -n 1 "$T/err")"

echo "help: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
