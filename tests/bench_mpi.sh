#!/bin/sh
# bench_mpi.sh - the MPI task farm's speed (issue 7) beside the local pool, in
# one run: dispatch overhead per job on 10,000 near-empty jobs
# (tests/bench/jobs-tiny.yaml) and the wall time of a 10,000-job study
# (tests/bench/jobs-tiny.yaml with a longer run per job, BENCH_MPI_STUDY
# overrides), each through mpirun -np 3 (2 computing ranks) against local
# -j 2.  Goals: overhead within 2x of the local pool's, wall within 1.5x.
# Needs build/mpi/saccade (make MPI=1) and mpirun; else says so and exits 0.
S=${MPI_SACCADE:-build/mpi/saccade}
if [ ! -x "$S" ] || ! command -v mpirun >/dev/null 2>&1; then
    echo "bench_mpi: skipped: no $S or no mpirun (make MPI=1)"
    exit 0
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
run() { # study, local|mpi
    t0=$(now)
    if [ "$2" = mpi ]; then
        mpirun --allow-run-as-root --oversubscribe -np 3 "$S" run "$1" --mpi --out "$tmp/m" --quiet >/dev/null 2>&1
    else
        "$S" run "$1" -j 2 --out "$tmp/l" --quiet >/dev/null 2>&1
    fi
    rc=$?; t1=$(now)
    awk -v a="$t0" -v b="$t1" -v rc=$rc 'BEGIN {printf "%.3f", b - a; if (rc) printf " (exit %d)", rc}'
}
cpu_sum() { # in-job CPU seconds of a run, from study.json
    grep -o '"cpu_seconds": *[0-9.e-]*' "$1/study.json" | awk -F: '{s += $2} END {printf "%.3f", s}'
}
# mpirun's own start and stop, measured on a 1-job study, is not dispatch
printf 'name: bench-one\ntitle: one\nmodels: [complete]\ntime: {end: 0.001, dt: 0.0005}\ninput: {pulse_width: 0.0005}\n' > "$tmp/one.yaml"
m0=$(run "$tmp/one.yaml" mpi); l0=$(run "$tmp/one.yaml" local)
T=tests/bench/jobs-tiny.yaml
wl=$(run $T local); cl=$(cpu_sum "$tmp/l/bench-jobs-tiny")
wm=$(run $T mpi); cm=$(cpu_sum "$tmp/m/bench-jobs-tiny")
echo "bench_mpi: 10,000 near-empty jobs (tests/bench/jobs-tiny.yaml), goal: MPI overhead/job <= 2x local"
echo "  start-up (1 job): local ${l0} s, mpirun -np 3 ${m0} s"
awk -v wl="$wl" -v cl="$cl" -v wm="$wm" -v cm="$cm" -v l0="$l0" -v m0="$m0" 'BEGIN {
    # overhead per job: wall minus start-up, times the 2 workers, minus the in-job CPU
    ol = ((wl - l0) * 2 - cl) / 10000 * 1000; om = ((wm - m0) * 2 - cm) / 10000 * 1000
    printf "  local -j 2: %.3f s wall, in-job CPU %.3f s: overhead %.4f ms/job\n", wl, cl, ol
    printf "  mpi -np 3:  %.3f s wall, in-job CPU %.3f s: overhead %.4f ms/job\n", wm, cm, om
    printf "  ratio mpi/local overhead: %.2f (goal <= 2)\n", (ol > 0 ? om / ol : 0) }'
W=${BENCH_MPI_STUDY:-$tmp/wall.yaml}
if [ -z "$BENCH_MPI_STUDY" ]; then
    sed -e 's/^name: .*/name: bench-mpi-wall/' -e 's/time: {end: 0.001, dt: 0.0005}/time: {end: 0.05, dt: 0.001}/' \
        -e 's/pulse_width: 0.0005/pulse_width: 0.01/' $T > "$W"
fi
wl=$(run "$W" local); wm=$(run "$W" mpi)
echo "bench_mpi: a 10,000-job study ($W), goal: mpi -np 3 wall <= 1.5x local -j 2"
echo "  local -j 2: ${wl} s wall;  mpi -np 3: ${wm} s wall"
awk -v a="$wl" -v b="$wm" 'BEGIN {printf "  ratio mpi/local wall: %.2f (goal <= 1.5)\n", b / a}'
