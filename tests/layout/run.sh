#!/bin/sh
# The layout checker itself: on small trees made here it passes a clean
# layout and names each kind of breach (an upward include, an upward call
# with no include, a loop of calls).
set -u
here=$(cd "$(dirname "$0")" && pwd)
CC=${CC:-cc}
pass=0 fail=0
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }

tree() { # name: a clean three-layer tree in $t/$1
    d=$t/$1
    mkdir -p "$d/src/area" "$d/lang" "$d/cli" "$d/build/src/area" "$d/build/lang" "$d/build/cli"
    printf '#include "area/core.h"\nint core_f(void) { return 1; }\n' >"$d/src/area/core.c"
    printf 'int core_f(void);\n' >"$d/src/area/core.h"
    printf '#include "area/core.h"\nint lang_g(void) { return core_f(); }\n' >"$d/lang/eval.c"
    printf '#include "area/core.h"\nint lang_h(void);\nint main(void) { return core_f() + lang_h(); }\n' >"$d/cli/main.c"
    printf 'int lang_h(void) { return 2; }\n' >"$d/lang/stmt.c"
}

objs() { # compile the tree $1, print its objects
    d=$t/$1
    for c in $(cd "$d" && find src lang cli -name '*.c'); do
        $CC -c -I"$d/src" -I"$d/lang" "$d/$c" -o "$d/build/${c%.c}.o" || return 1
        echo "$d/build/${c%.c}.o"
    done
}

run() { # tree: the checker's output into $t/out, its status returned
    python3 "$here/layers.py" "$t/$1" $(objs "$1") >"$t/out" 2>&1
}

tree clean
if run clean; then ok; else bad "a clean tree is refused: $(cat "$t/out")"; fi

tree upinc
printf 'int lang_h(void);\n' >"$t/upinc/lang/stmt.h"
printf '#include "stmt.h"\nint core_f(void) { return 1; }\n' >"$t/upinc/src/area/core.c"
run upinc; st=$?
if [ $st -eq 1 ] && grep -q 'src/area/core.c:1: includes lang/stmt.h: src must not include lang' "$t/out"
then ok; else bad "an upward include passes (status $st): $(cat "$t/out")"; fi

tree upcall
printf 'int lang_h(void);\nint core_f(void) { return lang_h(); }\n' >"$t/upcall/src/area/core.c"
run upcall; st=$?
if [ $st -eq 1 ] && grep -q 'src/area/core.c: calls lang_h in lang/stmt.c: src must not call lang' "$t/out"
then ok; else bad "an upward call passes (status $st): $(cat "$t/out")"; fi

tree loop
printf 'int lang_h(void);\nint lang_g(void) { return lang_h(); }\n' >"$t/loop/lang/eval.c"
printf 'int lang_g(void);\nint lang_h(void) { return lang_g(); }\n' >"$t/loop/lang/stmt.c"
run loop; st=$?
if [ $st -eq 1 ] && grep -q 'a loop of calls between lang/eval.c, lang/stmt.c' "$t/out"
then ok; else bad "a loop of calls passes (status $st): $(cat "$t/out")"; fi

echo "layers: $pass passed, $fail failed"
[ $fail -eq 0 ]
