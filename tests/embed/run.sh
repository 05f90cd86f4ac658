#!/bin/sh
# Embedding (man 3 drl): a staged `make install DESTDIR=...` of libdrl.so.0,
# libdrl.a, the headers and drl.pc; examples/embed/embed.c built against
# that stage with pkg-config and run against it, compared with drl run of
# the same script; the Python module (python/drl.py) under Debian's
# python3 with numpy and pandas (tests/embed/test_drl.py, under pytest
# when it is there); only the public API exported; no writable globals.
. "$(dirname "$0")/../cli/lib.sh"
PY=/usr/bin/python3
SRC=$(cd "$(dirname "$0")/../.." && pwd)
case $DRL in */drl) B=$(dirname "$DRL") ;; *) B=build ;; esac
# make is given $DRL as its target is named; the rest runs it from anywhere
DRLA=$(cd "$(dirname "$DRL")" && pwd)/$(basename "$DRL")
S=$T/stage
L=$S/usr/lib
export DRL_STDLIB="$S/usr/share/drl/stdlib"
# the module must find the staged library by itself
unset DRL_LIB

# ---- the staged install
if make -s -C "$SRC" -o "$DRL" install DESTDIR="$S" PREFIX=/usr BUILD="$B" >"$T/out" 2>&1; then ok
else bad "staged_install"; cat "$T/out"; fi
for f in lib/libdrl.so.0.1.0 lib/libdrl.a lib/pkgconfig/drl.pc include/drl/drl.h \
         include/drl/lang.h include/drl/tune/drl_tune.h include/drl/thesis/drl_thesis.h \
         include/drl/meas/drl_meas.h include/drl/field/drl_field.h include/drl/plot/drl_plot.h \
         share/man/man3/drl.3 share/drl/python/drl.py share/doc/drl/examples/embed/embed.c \
         share/doc/drl/examples/embed/rig.c share/doc/drl/examples/embed/example.py; do
    [ -f "$S/usr/$f" ] && ok || bad "install_puts_usr/$f"
done
[ "$(readlink "$L/libdrl.so.0")" = libdrl.so.0.1.0 ] && [ "$(readlink "$L/libdrl.so")" = libdrl.so.0.1.0 ] \
    && ok || bad "libdrl.so_and_libdrl.so.0_link_to_the_versioned_file"
if readelf -d "$L/libdrl.so.0.1.0" | grep -q 'SONAME.*\[libdrl\.so\.0\]'; then ok; else bad "the_soname_is_libdrl.so.0"; fi

# the installed drl(3) names the installed folders, and documents every
# function of lang.h's embedding section
M=$S/usr/share/man/man3/drl.3
if grep -q "/usr/share/doc/drl/examples/embed" "$M" && grep -q "/usr/share/drl/python" "$M" &&
   ! grep -q "/usr/local" "$M"; then ok; else bad "installed_drl.3_names_the_installed_folders"; fi
fns=$(sed -n '/^\/\* ---- embedding/,$p' "$SRC/lang/lang.h" | grep -o '\bdrl_[a-z_]*(' | tr -d '(' | sort -u)
[ -n "$fns" ] && ok || bad "lang.h_has_an_embedding_section"
for f in $fns; do
    grep -q "^\.BI* \"*[a-z_ *]*\b$f\b" "$M" && ok || bad "drl.3_documents_$f"
done

# ---- exported: the documented entry points; not: the layers' internals
nm -D --defined-only "$L/libdrl.so.0.1.0" | awk '{print $NF}' | sed 's/@.*//' >"$T/dyn"
for s in drl_script_new drl_script_new_std drl_script_run_file drl_script_run_text \
         drl_script_set drl_script_diag drl_script_nruns drl_script_run_signal \
         drl_script_run_extremes drl_signal_unit drl_diag_format drl_sim_init drl_ctl_step; do
    grep -qx "$s" "$T/dyn" && ok || bad "libdrl.so_exports_$s"
done
for s in ev_run_summary ar_strndup lx_next un_lookup; do
    # each is a global of the language's objects (else this pins nothing)
    if nm -g --defined-only "$B/libdrl-lang.a" | grep -q " T $s$" && ! grep -qx "$s" "$T/dyn"; then ok
    else bad "libdrl.so_hides_the_internal_$s"; fi
done
if grep -v '^drl_\|^DRL_0$' "$T/dyn" >"$T/other"; then bad "libdrl.so_exports_only_drl_names"; cat "$T/other"; else ok; fi
# one interpreter per thread is safe: nothing writable is shared (every
# table is const; .data.rel.ro is read-only once loaded)
objdump -t "$B/libdrl.a" "$B/libdrl-lang.a" | grep -E '^[0-9a-f]+ ' |
    grep -E '\s(\.data|\.bss|\.tbss|\.tdata|\*COM\*)(\.[a-z_.0-9]*)?\s' | grep -v 'rel\.ro' >"$T/rw"
if [ -s "$T/rw" ]; then bad "no_writable_globals_in_the_core_or_the_language"; cat "$T/rw"; else ok; fi

# ---- the C example, built with pkg-config against the stage
pc() { PKG_CONFIG_PATH=$L/pkgconfig PKG_CONFIG_SYSROOT_DIR=$S pkg-config "$@"; }
[ "$(pc --modversion drl)" = 0.1.0 ] && ok || bad "drl.pc_gives_the_version"
case " $(pc --cflags --libs drl) " in
    *" -I$S/usr/include/drl "*"-L$L -ldrl "*) ok ;;
    *) bad "drl.pc_points_into_the_install: $(pc --cflags --libs drl)" ;;
esac
[ "$(pc --static --libs drl | grep -c -- '-lnlopt.*-lm')" -eq 1 ] && ok || bad "drl.pc_libs_private_has_nlopt_and_m"
cat >"$T/hdr.c" <<'CEOF'
#include <drl.h>
#include <lang.h>
#include <tune/drl_tune.h>
#include <meas/drl_meas.h>
#include <field/drl_field.h>
#include <plot/drl_plot.h>
int main(void) { return drl_signal_unit("prot") == 0; }
CEOF
if ${CC:-cc} -std=c11 -Wall -Wextra -Werror $(pc --cflags drl) "$T/hdr.c" $(pc --libs drl) -o "$T/hdr" 2>"$T/err" &&
   LD_LIBRARY_PATH=$L "$T/hdr"; then ok; else bad "every_installed_header_compiles_from_include/drl"; cat "$T/err"; fi
if ${CC:-cc} -std=c11 -Wall -Wextra -Werror $(pc --cflags drl) "$SRC/examples/embed/embed.c" \
     $(pc --libs drl) -o "$T/embed" 2>"$T/err"; then ok; else bad "embed.c_builds_with_pkg-config"; cat "$T/err"; fi
if LD_LIBRARY_PATH=$L ldd "$T/embed" | grep -q "libdrl.so.0 => $L/libdrl.so.0"; then ok
else bad "embed_loads_the_staged_libdrl.so.0"; LD_LIBRARY_PATH=$L ldd "$T/embed"; fi
# and statically, from the installed libdrl.a: no libdrl.so.0 needed
if ${CC:-cc} -std=c11 $(pc --cflags drl) "$SRC/examples/embed/embed.c" -L"$L" -Wl,-Bstatic -ldrl \
     -Wl,-Bdynamic $(pc --libs-only-l --static drl | sed 's/-ldrl//') -o "$T/embed-static" 2>"$T/err" &&
   ! readelf -d "$T/embed-static" | grep -q 'NEEDED.*libdrl'; then ok
else bad "embed.c_links_statically_with_libdrl.a"; cat "$T/err"; fi

cat >"$T/a.drl" <<'DEOF'
use "thesis"
let n = 80 rpm
run r { drill: ph120a, strata: bench, controller: tuned, rpm: n, from: 0.1 ft,
        until: depth >= 1 ft or time >= 60 s }
DEOF
# peak_of FILE RUN: the peak prot drl's summary line gives
peak_of() { sed -n "s/^run $2: .*peak prot \([0-9.]*\) psi.*/\1/p" "$1"; }
for set in "" "n=100 rpm"; do
    if [ -n "$set" ]; then
        "$DRLA" run "$T/a.drl" --set "$set" >"$T/drl.out" 2>&1
        LD_LIBRARY_PATH=$L "$T/embed" -s "$set" "$T/a.drl" >"$T/emb.out" 2>&1
    else
        "$DRLA" run "$T/a.drl" >"$T/drl.out" 2>&1
        LD_LIBRARY_PATH=$L "$T/embed" "$T/a.drl" >"$T/emb.out" 2>&1
    fi
    code=$?
    want=$(peak_of "$T/drl.out" r)
    got=$(sed -n 's/^run r: [0-9]* rows, peak prot \([0-9.]*\) psi (logged rows), \([0-9.]*\) psi (every step)$/\1 \2/p' "$T/emb.out")
    if [ "$code" -eq 0 ] && [ -n "$want" ] && [ "$got" = "$want $want" ]; then ok
    else bad "embed_peak_prot_equals_drl_run's${set:+ with --set $set}: drl '$want', embed '$got'"; cat "$T/emb.out"; fi
    # the script's own output reaches the embedder's callback, as drl prints it
    if sed -n 's/^| //p' "$T/emb.out" | cmp -s - "$T/drl.out"; then ok
    else bad "embed_gets_the_script's_output_lines${set:+ with --set}"; fi
done
[ "$(peak_of "$T/drl.out" r)" != "$(cd "$T" && "$DRLA" run a.drl | sed -n 's/.*peak prot \([0-9]*\) psi.*/\1/p')" ] \
    && ok || bad "the_set_value_changes_the_peak (else the --set check pins nothing)"
# a text, not a file
LD_LIBRARY_PATH=$L "$T/embed" -e "$(cat "$T/a.drl")" >"$T/emb2.out" 2>&1
"$DRLA" run "$T/a.drl" >"$T/drl.out" 2>&1
if grep -q "^run r: [0-9]* rows, peak prot $(peak_of "$T/drl.out" r) psi" "$T/emb2.out"; then ok
else bad "embed_runs_a_script_text"; cat "$T/emb2.out"; fi
# an error: the script's status, and where
printf 'use "thesis"\nlet n = 80 rpm\nlet x = n + 3 ft\n' >"$T/bad.drl"
LD_LIBRARY_PATH=$L "$T/embed" "$T/bad.drl" >"$T/out" 2>"$T/err"
code=$?
if [ "$code" -eq 65 ] && grep -qF "$T/bad.drl:3:11: error: unit mismatch" "$T/err"; then ok
else bad "embed_reports_a_script_error_at_3:11_with_65 (exit $code)"; cat "$T/err"; fi

# the core stepped by hand (a hardware-in-the-loop rig): its loop of
# drl_plant_advance and drl_ctl_step gives what drl_scenario_run gives
if ${CC:-cc} -std=c11 -Wall -Wextra -Werror $(pc --cflags drl) "$SRC/examples/embed/rig.c" \
     $(pc --libs drl) -lm -o "$T/rig" 2>"$T/err"; then ok; else bad "rig.c_builds_with_pkg-config"; cat "$T/err"; fi
LD_LIBRARY_PATH=$L "$T/rig" >"$T/rig.out" 2>&1
mine=$(sed -n 's/^rig: \([0-9.]* ft at [0-9.]* s\), [0-9]* controller periods, \(peak prot [0-9]* psi\)$/\1, \2/p' "$T/rig.out")
lib=$(sed -n 's/^drl_scenario_run: //p' "$T/rig.out")
if [ -n "$mine" ] && [ "$mine" = "$lib" ] && case $mine in 5.0*|[6-9].*) true ;; *) false ;; esac
then ok; else bad "rig_stepped_by_hand_matches_drl_scenario_run"; cat "$T/rig.out"; fi

# ---- the Python module, from the stage, with Debian's python3
if "$PY" -c 'import numpy, pandas' 2>/dev/null; then
    mkdir "$T/py"
    if "$PY" -c 'import pytest' 2>/dev/null; then
        run_py() { "$PY" -m pytest -q -p no:cacheprovider "$SRC/tests/embed/test_drl.py"; }
    else
        run_py() { "$PY" "$SRC/tests/embed/test_drl.py"; }
    fi
    (cd "$T/py" && STAGE=$S DRL=$DRLA TMP=$T/py PYTHONPATH=$S/usr/share/drl/python \
        LD_LIBRARY_PATH=$L run_py) >"$T/py.out" 2>&1
    code=$?
    # its own count, in the runner's form (pytest's "2 failed, 11 passed in")
    last=$(tail -n 1 "$T/py.out")
    np=$(echo "$last" | sed -n 's/.*\b\([0-9][0-9]*\) passed.*/\1/p')
    nf=$(echo "$last" | sed -n 's/.*\b\([0-9][0-9]*\) \(failed\|error\).*/\1/p')
    echo "embed python: ${np:-0} passed, ${nf:-0} failed"
    if [ "$code" -ne 0 ] || [ "${np:-0}" -eq 0 ]; then
        bad "python_module (exit $code)"
        grep -E '^(FAILED|FAIL:|E  |ERROR)' "$T/py.out" | head -30 || tail -20 "$T/py.out"
    fi
    # the example too
    (cd "$T/py" && PYTHONPATH=$S/usr/share/drl/python LD_LIBRARY_PATH=$L \
        "$PY" "$SRC/examples/embed/example.py" "$T/a.drl" "n=90 rpm") >"$T/ex.out" 2>&1
    "$DRLA" run "$T/a.drl" --set "n=90 rpm" >"$T/drl.out" 2>&1
    p=$(peak_of "$T/drl.out" r)
    if grep -q "^  peak prot $p psi (logged rows), $p psi (every step)$" "$T/ex.out" &&
       grep -q "^run r: [0-9]* rows, columns t depth feed_cmd feed rpm_cmd rpm rop prot rn mode mse$" "$T/ex.out"
    then ok; else bad "example.py_prints_drl's_peak_and_the_columns"; cat "$T/ex.out"; fi
else
    bad "python3_with_numpy_and_pandas (Debian: python3-pandas) is needed"
fi

# ---- uninstall takes it all away
make -s -C "$SRC" -o "$DRL" uninstall DESTDIR="$S" PREFIX=/usr BUILD="$B" >/dev/null 2>&1
left=$(find "$S" -type f -o -type l | wc -l)
if [ "$left" -eq 0 ]; then ok; else bad "uninstall_removes_every_file ($left left)"; find "$S" -type f -o -type l; fi

echo "embed: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
