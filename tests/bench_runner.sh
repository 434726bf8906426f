#!/bin/sh
# bench_runner.sh - the job runner's speed (issue 3), measured side by side in
# one run: a 1,000-job study of both models at -j 1 and -j 2, and the runner's
# overhead per job on 10,000 jobs that do almost nothing.
S=${SACCADE:-build/saccade}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
run() { # study, -j
    t0=$(now); "$S" run "$1" -j "$2" --out "$tmp" --quiet >/dev/null 2>&1; rc=$?; t1=$(now)
    awk -v a="$t0" -v b="$t1" -v rc=$rc 'BEGIN {printf "%.3f", b - a; if (rc) printf " (exit %d)", rc}'
}
cpu_sum() { # total in-job CPU seconds of the last run, from study.json
    grep -o '"cpu_seconds": *[0-9.e-]*' "$tmp/$1/study.json" | awk -F: '{s += $2} END {printf "%.3f", s}'
}
echo "bench_runner: 1,000 jobs x 2 models (tests/bench/jobs-1000.yaml), goal <= 2 s wall at -j 2"
w1=$(run tests/bench/jobs-1000.yaml 1); c1=$(cpu_sum bench-jobs-1000)
w2=$(run tests/bench/jobs-1000.yaml 2)
echo "  -j 1: ${w1} s wall (in-job CPU ${c1} s)"
echo "  -j 2: ${w2} s wall"
echo "bench_runner: 10,000 near-empty jobs (tests/bench/jobs-tiny.yaml), goal <= 0.1 ms overhead/job"
wt=$(run tests/bench/jobs-tiny.yaml 1); ct=$(cpu_sum bench-jobs-tiny)
echo "  -j 1: ${wt} s wall, in-job CPU ${ct} s: overhead $(awk -v w="$wt" -v c="$ct" 'BEGIN {printf "%.4f", (w - c) / 10000 * 1000}') ms/job"
