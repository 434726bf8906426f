#!/bin/sh
# cli_fit.sh - saccade fit as a script calls it: the shipped GazeBase excerpt
# (tests/data/gazebase/, CC BY 4.0, attribution in its README) fitted by both
# models, output identical at any -j, and the bad inputs of issue 14 (exit 2,
# a one-line message naming the file, row or option, nothing on stdout).
S=${SACCADE:-build/saccade}
D=tests/data/gazebase/hss-excerpt.csv
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
check() { if eval "$2"; then ok; else bad "$1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

hdr='saccade,model,status,start_row,end_row,onset,direction,amplitude,rms,max_error,peak_velocity_data,peak_velocity_fit,duration_data,duration_fit,iterations,simulations,input.pulse_ag,input.pulse_ag_se,input.pulse_width,input.pulse_width_se,input.amplitude,input.amplitude_se,input.pulse_onset,input.pulse_onset_se'
"$S" fit "$D" --rate 1000 --x x --labels lab=2 -j 2 >"$tmp/j2.csv" 2>"$tmp/err"; rc=$?
check "GazeBase fit exits 0 (got $rc: $(head -2 "$tmp/err"))" '[ $rc = 0 ]'
check "fits.csv header in the issue's order" '[ "$(head -1 "$tmp/j2.csv")" = "$hdr" ]'
# the README lists 8 labelled saccades: 276-306, 1301-1356, ..., 3598-3605
check "8 saccades x 2 models" '[ $(tail -n +2 "$tmp/j2.csv" | wc -l) = 16 ]'
check "both models for every saccade" '[ "$(tail -n +2 "$tmp/j2.csv" | cut -d, -f1,2 | tr "\n" " ")" = "1,complete 1,reduced 2,complete 2,reduced 3,complete 3,reduced 4,complete 4,reduced 5,complete 5,reduced 6,complete 6,reduced 7,complete 7,reduced 8,complete 8,reduced " ]'
check "every fit ok or at a bound" '[ -z "$(tail -n +2 "$tmp/j2.csv" | cut -d, -f3 | grep -v -x -e ok -e bound)" ]'
check "onsets of the labelled rows" '[ "$(awk -F, "NR > 1 && \$2 == \"complete\" {printf \"%s \", \$6}" "$tmp/j2.csv")" = "0.276 1.301 1.581 2.184 2.44 3.183 3.413 3.598 " ]'
check "directions from the README (-3, -15.6, +0.3, +30.6, -1.7, -31.1, +0.4, -0.3 deg)" '[ "$(awk -F, "NR > 1 && \$2 == \"complete\" {printf \"%s \", \$7}" "$tmp/j2.csv")" = "-1 -1 1 1 -1 -1 1 -1 " ]'
# the 15 deg saccade: the issue's guide is about 0.1 deg RMS (complete model)
check "15 deg saccade, complete: rms <= 0.12 deg" 'awk -F, "NR > 1 && \$1 == 2 && \$2 == \"complete\" { exit !(\$9 <= 0.12 && \$8 > 15 && \$8 < 16) }" "$tmp/j2.csv"'
check "every rms below 0.3 deg" 'awk -F, "NR > 1 && !(\$9 < 0.3) { bad = 1 } END { exit bad }" "$tmp/j2.csv"'
check "standard errors present" 'awk -F, "NR > 1 && (\$18 == \"\" || \$24 == \"\") { bad = 1 } END { exit bad }" "$tmp/j2.csv"'
# determinism: the complete model's rows alone at -j 1 and -j 3 (other fits
# before each in its worker) equal those of the run above
"$S" fit "$D" --rate 1000 --x x --labels lab=2 --model complete -j 1 >"$tmp/j1.csv" 2>/dev/null
"$S" fit "$D" --rate 1000 --x x --labels lab=2 --model complete -j 3 >"$tmp/j3.csv" 2>/dev/null
grep -v ',reduced,' "$tmp/j2.csv" >"$tmp/j2c.csv"
check "byte-identical at -j 1, 2, 3" 'cmp -s "$tmp/j1.csv" "$tmp/j2c.csv" && cmp -s "$tmp/j1.csv" "$tmp/j3.csv"'

# the same recording with a time column in ms, semicolons, columns moved
awk -F, 'BEGIN { OFS = ";" } NR == 1 { print "lab", "xpos", "t_ms"; next } { sub("\r", "", $8); print $8, $2, $1 }' "$D" >"$tmp/semi.csv"
"$S" fit "$tmp/semi.csv" --time t_ms --time-unit ms --x xpos --labels lab=2 --model complete \
    --free input.pulse_width,input.amplitude,input.pulse_onset >"$tmp/semi.out" 2>"$tmp/err"; rc=$?
check "semicolons, time in ms, other order: exit 0 ($(head -1 "$tmp/err"))" '[ $rc = 0 ]'
check "three free settings: their columns" '[ "$(head -1 "$tmp/semi.out" | cut -d, -f17-)" = "input.pulse_width,input.pulse_width_se,input.amplitude,input.amplitude_se,input.pulse_onset,input.pulse_onset_se" ]'
check "8 complete-model rows" '[ $(tail -n +2 "$tmp/semi.out" | wc -l) = 8 ]'
# detection without labels finds the large saccades
"$S" fit "$D" --rate 1000 --x x --model complete >"$tmp/det.csv" 2>"$tmp/err"; rc=$?
check "detector run exits 0 or 1 ($rc)" '[ $rc = 0 ] || [ $rc = 1 ]'
check "the detector finds the four saccades over 1 deg (and no more than the 8 labelled)" '[ $(awk -F, "NR > 1 && \$8 > 1" "$tmp/det.csv" | wc -l) -ge 4 ] && [ $(tail -n +2 "$tmp/det.csv" | wc -l) -le 8 ]'

expect2() { # name, text to be named, args...
    name=$1; key=$2; shift 2
    "$S" fit "$@" >"$tmp/o" 2>"$tmp/e"; rc=$?
    check "$name: exit 2 (got $rc)" '[ $rc = 2 ]'
    check "$name: one line" '[ $(wc -l <"$tmp/e") = 1 ]'
    check "$name: names '$key' ($(cat "$tmp/e"))" 'grep -q -F -e "$key" "$tmp/e"'
    check "$name: nothing on stdout" '[ ! -s "$tmp/o" ]'
}
printf 'n,x\n0,1\n1,2\n' >"$tmp/nocol.csv"
expect2 "missing column" "no column 'lab'" "$tmp/nocol.csv" --rate 1000 --x x --labels lab=2
printf 'n,x,lab\n0,1,1\n1,2,1\n2,abc,2\n' >"$tmp/text.csv"
expect2 "text in a number column" "text.csv:4 (row 2): column 'x': 'abc'" "$tmp/text.csv" --rate 1000 --x x --labels lab=2
: >"$tmp/empty.csv"
expect2 "empty file" "empty.csv: empty file" "$tmp/empty.csv" --rate 1000 --x x
awk -F, 'NR == 1 || NR < 200' "$D" | sed 's/,2\r$/,1\r/' >"$tmp/nosac.csv"
expect2 "no saccade" "no saccade" "$tmp/nosac.csv" --rate 1000 --x x --labels lab=2
awk -F, 'BEGIN { OFS = "," } NR > 1 { sub("\r", "", $8); if ($8 == 2) $8 = 1; if (NR == 1000) $8 = 2 } { print }' "$D" >"$tmp/one.csv"
expect2 "1-sample saccade" "row 998" "$tmp/one.csv" --rate 1000 --x x --labels lab=2
printf 't,x\n0,1\n0.001,1\n0.003,1\n0.002,1\n' >"$tmp/back.csv"
expect2 "time going backwards" "back.csv:5 (row 3): column 't': time goes backwards" "$tmp/back.csv" --time t --x x
head -3640 "$D" >"$tmp/short.csv"
expect2 "window past the end of the file" "rows 3598-3605" "$tmp/short.csv" --rate 1000 --x x --labels lab=2
expect2 "unknown free setting" "input.pulse_hight" "$D" --rate 1000 --x x --labels lab=2 --free input.pulse_hight
expect2 "bounds lo >= hi" "lo 0.9 >= hi 0.5" "$D" --rate 1000 --x x --labels lab=2 --free input.pulse_ag=0.9:0.5
expect2 "no --x" "--x" "$D" --rate 1000
expect2 "neither --time nor --rate" "--rate" "$D" --x x
expect2 "px without screen" "--screen" "$D" --rate 1000 --x x --unit px --distance 60
expect2 "bad model" "--model" "$D" --rate 1000 --x x --model neither
expect2 "unknown --set key" "'Fmaxx'" "$D" --rate 1000 --x x --set Fmaxx=1
expect2 "missing file" "nofile.csv" "$tmp/nofile.csv" --rate 1000 --x x
expect2 "unknown option" "--frobnicate" "$D" --frobnicate

"$S" fit --help >"$tmp/h"; rc=$?
check "help exits 0" '[ $rc = 0 ]'
for o in --time --rate --time-unit --x --unit --screen --distance --labels --threshold --model --free --set -j; do
    check "help documents $o" 'grep -q -- "$o " "$tmp/h"'
done
"$S" --help | grep -q "^  fit "; check "saccade --help lists fit" '[ $? = 0 ]'

echo "cli_fit: $pass passed, $fail failed"
[ $fail = 0 ]
