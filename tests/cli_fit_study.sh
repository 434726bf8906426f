#!/bin/sh
# cli_fit_study.sh - studies with a fit: section (issue 14): saccade run on the
# shipped GazeBase excerpt (tests/data/gazebase/, CC BY 4.0, attribution in
# its README), tables byte-identical at any -j (per-saccade and subject
# fits), the report's fit section, and bad study or recording input: exit 2,
# FILE:LINE:COL with the key (or the recording's file and row), nothing created.
S=${SACCADE:-build/saccade}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
check() { if eval "$2"; then ok; else bad "$1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
here=$(pwd)

hdr='saccade,model,status,start_row,end_row,onset,direction,amplitude,rms,max_error,peak_velocity_data,peak_velocity_fit,duration_data,duration_fit,iterations,simulations,input.pulse_ag,input.pulse_ag_se,input.pulse_width,input.pulse_width_se,input.amplitude,input.amplitude_se,input.pulse_onset,input.pulse_onset_se'

# ---- the shipped per-saccade study, -j 1 and -j 3 ---------------------------
"$S" run studies/fit-gazebase.yaml -q -j 3 --out "$tmp/j3" 2>"$tmp/err"; rc=$?
check "fit-gazebase exits 0 (got $rc: $(head -2 "$tmp/err"))" '[ $rc = 0 ]'
d=$tmp/j3/fit-gazebase
check "fits.csv header in the issue's order" '[ "$(head -1 "$d/fits.csv")" = "$hdr" ]'
check "8 saccades x 2 models" '[ $(tail -n +2 "$d/fits.csv" | wc -l) = 16 ]'
check "models.csv, study.json, three figures" '[ -s "$d/models.csv" ] && [ -s "$d/study.json" ] && [ -s "$d/figures/fit-overlay.png" ] && [ -s "$d/figures/fit-main-sequence.png" ] && [ -s "$d/figures/fit-params.png" ]'
check "no shared.csv without shared settings" '[ ! -e "$d/shared.csv" ]'
check "no temporary left" '[ -z "$(find "$tmp/j3" -name "*.tmp.*")" ]'
# the quick CLI with the same settings prints the same table
"$S" fit tests/data/gazebase/hss-excerpt.csv --time n --time-unit ms --x x --labels lab=2 \
    --free input.pulse_ag=0.05:1.5,input.pulse_width,input.amplitude,input.pulse_onset -j 2 \
    >"$tmp/quick.csv" 2>/dev/null
check "the study's fits.csv is the quick CLI's" 'cmp -s "$tmp/quick.csv" "$d/fits.csv"'
"$S" run studies/fit-gazebase.yaml -q -j 1 --out "$tmp/j1" 2>/dev/null
check "fits.csv byte-identical at -j 1 and -j 3" 'cmp -s "$d/fits.csv" "$tmp/j1/fit-gazebase/fits.csv"'
check "models.csv byte-identical at -j 1 and -j 3" 'cmp -s "$d/models.csv" "$tmp/j1/fit-gazebase/models.csv"'
check "models.csv columns" '[ "$(head -1 "$d/models.csv")" = "model,fits,samples,rms_mean,aic,better_rms,better_aic" ]'

# ---- a subject fit (complete model, shared Fmax), -j 1 and -j 2 ---------------
mkdir -p "$tmp/st"
"$S" run tests/studies/fit-subject-fmax.yaml -q -j 2 --out "$tmp/s2" 2>"$tmp/err"; rc=$?
check "subject fit exits 0 (got $rc: $(head -2 "$tmp/err"))" '[ $rc = 0 ]'
"$S" run tests/studies/fit-subject-fmax.yaml -q -j 1 --out "$tmp/s1" 2>/dev/null
check "subject fits.csv byte-identical at -j 1 and -j 2" 'cmp -s "$tmp/s1/sub/fits.csv" "$tmp/s2/sub/fits.csv"'
check "shared.csv byte-identical at -j 1 and -j 2" 'cmp -s "$tmp/s1/sub/shared.csv" "$tmp/s2/sub/shared.csv"'
check "shared.csv: one row, Fmax with a standard error" 'awk -F, "NR == 2 && \$1 == \"complete\" && \$2 == \"params.Fmax\" && \$3 > 25 && \$3 < 400 && \$4 > 0 { found = 1 } END { exit !(found && NR == 2) }" "$tmp/s2/sub/shared.csv"'
check "subject fits.csv: the shared columns after the own ones" '[ "$(head -1 "$tmp/s2/sub/fits.csv" | cut -d, -f25-)" = "params.Fmax,params.Fmax_se" ]'
check "every row carries the same Fmax" '[ $(tail -n +2 "$tmp/s2/sub/fits.csv" | cut -d, -f25 | sort -u | wc -l) = 1 ]'

# ---- the report's fit section -------------------------------------------------
cp -r "$d" "$tmp/s2/"
"$S" report --out "$tmp/s2" >/dev/null 2>&1; rc=$?
check "report over fit studies exits 0" '[ $rc = 0 ]'
check "report page: the model comparison by RMS and AIC" 'grep -q "by RMS the <b>complete</b> model fits better" "$tmp/s2/fit-gazebase/report.html" && grep -q "by AIC the <b>complete</b>" "$tmp/s2/fit-gazebase/report.html"'
check "report page of the subject fit: shared settings" 'grep -q "Shared settings (subject fit)" "$tmp/s2/sub/report.html"'

# ---- bad input: exit 2, where and which key, nothing created ----------------------
# bad NAME 'FIT SECTION' 'EXPECTED MESSAGE PART'
badstudy() {
    printf 'name: b\ntitle: t\n%s\n' "$2" >"$tmp/st/$1.yaml"
    "$S" run "$tmp/st/$1.yaml" --out "$tmp/bad" >"$tmp/out" 2>"$tmp/err"; rc=$?
    want=$3 # check's eval sees its own positional parameters, not these
    check "$1: exit 2 (got $rc)" '[ $rc = 2 ]'
    check "$1: message '$want' (got: $(head -1 "$tmp/err"))" '[ -n "$want" ] && grep -q -F -- "$want" "$tmp/err"'
    check "$1: nothing created" '[ ! -e "$tmp/bad" ]'
}
R="recording: {file: $here/tests/data/gazebase/hss-excerpt.csv, time: n, time_unit: ms, x: x}"
badstudy lohi "fit:
  $R
  free: {input.pulse_width: [0.05, 0.01]}" "lo must be < hi"
check "lohi: file:line:col and key" 'grep -q -E "lohi.yaml:5:[0-9]+: key .fit.free.input.pulse_width" "$tmp/err"'
badstudy unknown "fit:
  $R
  free: {input.pulse_widht: null}" "unknown setting 'input.pulse_widht' (did you mean"
badstudy notparams "fit:
  $R
  shared: [input.pulse_ag]" "only params.* settings can be shared"
badstudy twice "fit:
  $R
  free: {params.Fmax: null}
  shared: [params.Fmax]" "fitted twice"
badstudy above5 "fit:
  $R
  free: {input.pulse_ag: [0.1, 7]}" "key 'fit.free.input.pulse_ag[1]': bound 7"
badstudy nofile "fit:
  recording: {file: nosuch.csv, rate: 1000, x: x}" "nosuch.csv"
badstudy nocol "fit:
  recording: {file: $here/tests/data/gazebase/hss-excerpt.csv, rate: 1000, x: xpos}" "xpos"
badstudy both "fit:
  recording: {file: x.csv, rate: 1000, time: n, x: x}" "not both"
badstudy sweep "sweep: {grid: {input.amplitude: [1, 2]}}
fit:
  $R" "a fit study has no sweep"
badstudy figkind "fit:
  $R
outputs: {figures: [{kind: trajectory, name: t}]}" "a fit study draws fit-overlay"
badstudy fitfig "outputs: {figures: [{kind: fit-overlay, name: t}]}" "draws the fits of a study with a fit: section"
# a recording with text in a number column: the file and the row named
awk -F, 'NR == 1001 { $2 = "oops" } { print }' OFS=, tests/data/gazebase/hss-excerpt.csv >"$tmp/st/text.csv"
badstudy textcell "fit:
  recording: {file: text.csv, time: n, time_unit: ms, x: x}
  labels: {column: lab, saccade: 2}" "text.csv:1001 (row 999): column 'x'"
check "textcell: the recording's file named" 'grep -q "text.csv" "$tmp/err"'
# a recording whose labels give no saccade
badstudy nosac "fit:
  $R
  labels: {column: lab, saccade: 9}" "no saccade"
# a subject fit is not sharded (resume, shards and merge of fits: cli_fit_jobs.sh)
"$S" run studies/fit-gazebase-subject.yaml --shard 1/2 --out "$tmp/bad" >/dev/null 2>"$tmp/err"; rc=$?
check "--shard refused for a subject fit (exit $rc: $(head -1 "$tmp/err"))" '[ $rc = 2 ] && grep -q "is not sharded" "$tmp/err" && [ ! -e "$tmp/bad" ]'
echo "cli_fit_study: $pass passed, $fail failed"
[ "$fail" = 0 ]
