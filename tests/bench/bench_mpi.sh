#!/bin/sh
# bench_mpi.sh - drl over MPI ranks on this machine (loopback), not a test:
# tune-robust (1000 evaluations, about 10 s on one core) and the gain and
# slew explain (about 3.5 s) on 1 process and on 2 ranks, one thread
# each, 3 runs of each side by side (the best and all three), their ratio
# (target: 2 ranks at least 1.7x on 2 free cores) with and without
# mpirun's own start, and what one map's transport costs at 2 and 3 ranks
# (bench_mpi_map).  Work this size is what a job is sent to ranks for: a
# shorter one is mostly mpirun's start.
#   DRL=build/drl BENCH_MAP=build/bench_mpi_map sh tests/bench/bench_mpi.sh
DRL=${DRL:-build/drl}
MAP=${BENCH_MAP:-build/bench_mpi_map}
MPI="mpirun --oversubscribe --allow-run-as-root"
command -v mpirun >/dev/null 2>&1 || { echo "bench_mpi: no mpirun: skipped"; exit 0; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
now() { date +%s.%N; }
# wall LABEL CMD...: the seconds of each of 3 runs, appended to $T/LABEL
wall() {
    label=$1
    shift
    t0=$(now)
    "$@" >/dev/null 2>"$T/err" || { echo "bench_mpi: $label failed:"; cat "$T/err"; exit 1; }
    echo "$(now) $t0" | awk '{printf "%.2f\n", $1 - $2}' >>"$T/$label"
}
best() { sort -n "$T/$1" | head -1; }
all() { tr '\n' ' ' <"$T/$1"; }
echo "bench_mpi: $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
tune="tune --jobs 1 examples/tune-robust.drl --set evals=1000"
expl="explain --jobs 1 examples/explain-plc-gain-and-slew.drl"
for r in 1 2 3; do # interleaved, so a busy spell hits both sides
    wall tune1 "$DRL" $tune
    wall tune2 $MPI -np 2 "$DRL" $tune
    wall expl1 "$DRL" $expl
    wall expl2 $MPI -np 2 "$DRL" $expl
done
for r in 1 2 3; do wall start $MPI -np 2 "$DRL" version; done
st=$(best start)
for w in tune expl; do
    a=$(best ${w}1) b=$(best ${w}2)
    name=$([ $w = tune ] && echo "tune-robust, 1000 evaluations" || echo "explain, gain and slew")
    printf '%-30s 1 process %5.2f s (%s)  2 ranks %5.2f s (%s)  ratio %.2fx (target >= 1.7x), %.2fx less mpirun'"'"'s start\n' "$name" \
        "$a" "$(all ${w}1)" "$b" "$(all ${w}2)" "$(echo "$a $b" | awk '{print $1 / $2}')" \
        "$(echo "$a $b $st" | awk '{print $1 / ($2 - $3)}')"
done
echo "mpirun's own start and end (drl version on 2 ranks): $st s (best of 3)"
if [ -x "$MAP" ]; then
    for np in 2 3; do $MPI -np $np "$MAP" 2000 || exit 1; done
else
    echo "bench_mpi: no $MAP (make $MAP): the per-map latency is not measured"
fi
