#!/bin/sh
# bench_sens_study.sh - the shipped global sensitivity studies end to end
# (issue 13): studies/global-sensitivity.yaml (Sobol, N 512, 18 parameters:
# 10,240 jobs x 2 models; goal <= 12 s wall at -j 2, the analysis with 1000
# resamples <= 1 s of it) and studies/global-sensitivity-morris.yaml (950
# jobs; goal <= 2 s).  Prints wall time, jobs, in-job CPU per job (both
# models, from study.json) and the analysis time the run reports (the
# analysis and sensitivity.csv; the figures come after).  The machine is
# shared: read the CPU per job beside the wall time.
S=${SACCADE:-build/saccade}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
for name in global-sensitivity global-sensitivity-morris; do
    t0=$(now); "$S" run studies/$name.yaml -j 2 --out "$tmp" >/dev/null 2>"$tmp/$name.err"; rc=$?; t1=$(now)
    jobs=$(grep -c '"id":' "$tmp/$name/study.json")
    cpu=$(grep -o '"cpu_seconds":[0-9.e-]*' "$tmp/$name/study.json" | awk -F: '{s += $2} END {printf "%.2f", s}')
    ana=$(sed -n 's/.*sensitivity: .*resamples: \([0-9.]*\) s;.*/\1/p' "$tmp/$name.err")
    load=$(cut -d' ' -f1 /proc/loadavg)
    awk -v n="$name" -v a="$t0" -v b="$t1" -v rc=$rc -v j="$jobs" -v c="$cpu" -v an="$ana" -v l="$load" 'BEGIN {
        printf "bench_sens_study: %s: %.2f s wall at -j 2%s, %d jobs, in-job CPU %.2f s (%.3f ms/job, both models), analysis %s s (load %s)\n",
               n, b - a, rc ? sprintf(" (exit %d)", rc) : "", j, c, j ? 1000 * c / j : 0, an == "" ? "?" : an, l }'
done
