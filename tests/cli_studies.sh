#!/bin/sh
# cli_studies.sh - the thesis studies run, write their tables and their
# thesis figures, and key numbers sit where the model puts them.
S=${SACCADE:-build/saccade}
case $S in /*) ;; *) S=$(pwd)/$S ;; esac
pass=0; fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
top=$(pwd); out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
for s in muscle-curves activation saccades glissade; do
    if "$S" validate "studies/$s.yaml" >/dev/null 2>&1; then ok; else ko "validate $s"; fi
    if "$S" run "studies/$s.yaml" --out "$out" --quiet >/dev/null 2>"$out/$s.err"; then ok; else ko "run $s: $(cat "$out/$s.err")"; continue; fi
    [ -s "$out/$s/summary.csv" ] && ok || ko "$s: no summary.csv"
    [ -s "$out/$s/study.json" ] && ok || ko "$s: no study.json"
done
for f in muscle-curves/fig-3-1 muscle-curves/fig-3-2 muscle-curves/fig-3-4 muscle-curves/fig-3-5 \
         activation/fig-3-3 saccades/fig-6-1 saccades/fig-6-2 saccades/fig-6-3 glissade/fig-6-4; do
    # a PNG: the 8-byte signature, then IHDR
    png="$out/${f%%/*}/figures/${f#*/}.png"
    if [ "$(head -c 16 "$png" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a0000000d49484452" ]; then ok; else ko "missing or not a PNG: $f.png"; fi
done
col() { # file job model column -> value
    awk -F, -v j="$2" -v m="$3" -v c="$4" 'NR == 1 { for (i = 1; i <= NF; i++) h[h[i] = $i] = i; next }
        $1 == j && $0 ~ ("," m ",") { print $(h[c]); exit }' "$1"
}
between() { awk -v x="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(x != "" && x >= lo && x <= hi) }'; }
# the matched 10 deg pulse is 20-25 ms, as the thesis cites (glissade: the error-free job)
w=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
    $(h["input.width_error"]) == 0 && $(h["input.height_error"]) == 0 { print $(h["pulse_width"]); exit }' "$out/glissade/summary.csv")
between "$w" 0.020 0.025 && ok || ko "matched 10 deg width '$w' not in 20-25 ms"
# figure 6.1: complete 10 deg peak velocity inside the main-sequence band of spec section 11
v=$(col "$out/saccades/summary.csv" 001 complete peak_velocity)
between "$v" 333 532 && ok || ko "complete 10 deg peak velocity '$v' outside 333-532 deg/s"
# the reduced model is over-damped (thesis chapter 6): slower than the complete model
vr=$(col "$out/saccades/summary.csv" 001 reduced peak_velocity)
awk -v a="$vr" -v b="$v" 'BEGIN { exit !(a < b) }' && ok || ko "reduced peak '$vr' not below complete '$v'"
# the 25 deg matched saccade lands on its target
a=$(col "$out/saccades/summary.csv" 002 complete amplitude)
between "$a" 24.5 25.5 && ok || ko "25 deg matched amplitude '$a'"
# figure 6.4: height errors move the peak velocity, width errors hardly do
[ -s "$out/glissade/figures/fig-6-4.csv" ] && ok || ko "no fig-6-4.csv"
# the two non-thesis studies: they run, write their figures and tables
for s in mass-viscosity main-sequence; do
    if "$S" run "studies/$s.yaml" --out "$out" --quiet >/dev/null 2>"$out/$s.err"; then ok; else ko "run $s: $(cat "$out/$s.err")"; fi
done
for f in mass-viscosity/sensitivity-M mass-viscosity/sensitivity-Bpm mass-viscosity/metrics-vs-M \
         mass-viscosity/position-vs-Bpm main-sequence/main-sequence; do
    [ -s "$out/${f%%/*}/figures/${f#*/}.png" ] && ok || ko "missing $f.png"
done
# sensitivity coefficients: a table per parameter; muscle viscosity slows the
# complete model's saccade (d ln peak velocity / d ln Bpm < 0 at Table 4.1's 0.06)
c=$(awk -F, '$1 == "complete" && $2 == "peak_velocity" && $3 == 0.06 { print $5 }' "$out/mass-viscosity/figures/sensitivity-Bpm.csv")
awk -v c="$c" 'BEGIN { exit !(c != "" && c < 0) }' && ok || ko "d ln Vp / d ln Bpm at 0.06 is '$c', not < 0"
# the reduced model has no muscle mass: M moves nothing of it
r=$(awk -F, '$1 == "reduced" && $2 == "peak_velocity" { if ($5 > m) m = $5; if (-$5 > m) m = -$5 } END { print m + 0 }' "$out/mass-viscosity/figures/sensitivity-M.csv")
awk -v r="$r" 'BEGIN { exit !(r < 1e-6) }' && ok || ko "reduced model sensitivity to M is '$r', not 0"
# main sequence: every amplitude lands (matched widths), peak velocity grows up to 10 deg
n=$(awk -F, 'NR > 1 && $4 == "ok"' "$out/main-sequence/summary.csv" | wc -l)
[ "$n" = 34 ] && ok || ko "main-sequence: $n of 34 runs ok"
v1=$(col "$out/main-sequence/summary.csv" 001 complete peak_velocity)
v5=$(col "$out/main-sequence/summary.csv" 005 complete peak_velocity)
awk -v a="$v1" -v b="$v5" 'BEGIN { exit !(a != "" && a < b) }' && ok || ko "main-sequence: peak velocity 1 deg '$v1' not below 9 deg '$v5'"
# the report
if "$S" report --out "$out" >/dev/null 2>"$out/rep.err"; then ok; else ko "report: $(cat "$out/rep.err")"; fi
[ -s "$out/report.html" ] && ok || ko "no report.html"
[ -s "$out/saccades/report.html" ] && grep -q 'figures/fig-6-1.png' "$out/saccades/report.html" && ok || ko "saccades report lacks fig-6-1"
grep -q 'https\?://' "$out/report.html" && ko "report links outside" || ok
echo "studies: $pass passed, $fail failed"
[ "$fail" = 0 ]
