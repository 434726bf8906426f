#!/bin/sh
# tests/cli_sens.sh - the sensitivity designs end to end (issue 13): the
# same study gives the same jobs and a byte-identical sensitivity.csv at
# -j 1 and -j 2, through shards and merge, and through --resume after
# kill -9; the exact columns; exact zeros for a parameter a model does not
# have (M in the reduced model); a failed job refused unless drop_failed;
# bad designs exit 2 with nothing written.  Prints "cli_sens: N passed,
# N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_sens: FAIL: $*" >&2; }
check() { d=$1; shift; if "$@"; then ok; else no "$d"; fi; }
same() { cmp -s "$1/summary.csv" "$2/summary.csv" && cmp -s "$1/sensitivity.csv" "$2/sensitivity.csv"; }

# ---- -j 1 against -j 2 -------------------------------------------------------
$SACCADE run $S/sens-small.yaml -j 1 --out "$tmp/j1" --quiet; rc=$?
R=$tmp/j1/sens-small
check "-j 1: exit 0 (got $rc)" [ "$rc" = 0 ]
check "-j 1: 80 jobs x 2 models in summary.csv" [ "$(wc -l < "$R/summary.csv")" = 161 ]
check "sobol header, exactly" [ "$(head -1 "$R/sensitivity.csv")" = "model,metric,param,param2,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,S2,S2_lo,S2_hi" ]
check "2 models x 2 metrics x 3 parameters" [ "$(wc -l < "$R/sensitivity.csv")" = 13 ]
check "the reduced model has no M: indices exactly 0" \
    [ "$(grep -c '^reduced,[a-z_]*,params.M,,0,0,0,0,0,0,,,$' "$R/sensitivity.csv")" = 2 ]
check "the complete model has M: not 0" [ "$(grep -c '^complete,[a-z_]*,params.M,,0,0,0,0,0,0' "$R/sensitivity.csv")" = 0 ]
$SACCADE run $S/sens-small.yaml -j 2 --out "$tmp/j2" --quiet; rc=$?
check "-j 2: exit 0" [ "$rc" = 0 ]
check "-j 2: summary.csv and sensitivity.csv identical to -j 1" same "$R" "$tmp/j2/sens-small"
# sensitivity.csv is part of the output set, switched with summary.csv in
# one rename (it was written beside the set, outside the all-or-nothing)
check "sensitivity.csv is the set's (a link into .current)" \
    sh -c "[ -L '$R/sensitivity.csv' ] && [ \"\$(readlink '$R/sensitivity.csv')\" = .current/sensitivity.csv ]"
cp -r "$tmp/j2" "$tmp/j2f"
SACCADE_TEST_FAULT=3:1 $SACCADE run $S/sens-small.yaml -j 2 --out "$tmp/j2f" --quiet 2>/dev/null
check "a refused analysis: the new set has no sensitivity.csv, not the old one" \
    sh -c "[ ! -e '$tmp/j2f/sens-small/sensitivity.csv' ] && [ ! -L '$tmp/j2f/sens-small/sensitivity.csv' ]"
check "and one output set is left" sh -c "[ \$(ls -a '$tmp/j2f/sens-small' | grep -c '^\.gen-') = 1 ]"

# ---- the report shows the table -------------------------------------------------
$SACCADE report --out "$tmp/j1" >/dev/null 2>&1; rc=$?
check "report: exit 0 (got $rc)" [ "$rc" = 0 ]
check "report: a Global sensitivity section with the table" \
    grep -q '<h2>Global sensitivity</h2>' "$R/report.html"
check "report: the table's rows (13 with the header)" \
    [ "$(sed -n '/<h2>Global sensitivity<\/h2>/,/<\/table>/p' "$R/report.html" | grep -c '<tr>')" = 13 ]

# ---- shards and merge --------------------------------------------------------
for i in 1 2 3; do $SACCADE run $S/sens-small.yaml -j 1 --shard $i/3 --out "$tmp/sh" --quiet || no "shard $i/3"; done
check "a shard writes no sensitivity.csv (merge does)" [ ! -e "$tmp/sh/sens-small/shards/1-of-3/sensitivity.csv" ]
$SACCADE merge --out "$tmp/m" --quiet "$tmp/sh/sens-small/shards"; rc=$?
check "merge: exit 0 (got $rc)" [ "$rc" = 0 ]
check "merge: summary.csv and sensitivity.csv identical to a local run" same "$R" "$tmp/m/sens-small"

# ---- kill -9 mid-run, then --resume --------------------------------------------
$SACCADE run $S/sens-kill.yaml -j 2 --out "$tmp/ref" --quiet || no "sens-kill reference"
$SACCADE run $S/sens-kill.yaml -j 1 --out "$tmp/k9" --quiet 2>/dev/null &
pid=$!
sleep 0.4
kill -KILL $pid
wait $pid; rc=$?
check "kill -9: the runner died (got $rc)" [ "$rc" = 137 ]
$SACCADE run $S/sens-kill.yaml -j 2 --out "$tmp/k9" --resume 2>"$tmp/k9.err"; rc=$?
check "kill -9 + --resume: exit 0 (got $rc)" [ "$rc" = 0 ]
check "kill -9 + --resume: some jobs reused" grep -q 'resume: [1-9][0-9]* jobs\{0,1\} reused' "$tmp/k9.err"
check "kill -9 + --resume: summary.csv and sensitivity.csv identical" same "$tmp/ref/sens-kill" "$tmp/k9/sens-kill"

# ---- Morris --------------------------------------------------------------------
$SACCADE run $S/sens-morris.yaml -j 1 --out "$tmp/mo1" --quiet; rc1=$?
$SACCADE run $S/sens-morris.yaml -j 2 --out "$tmp/mo2" --quiet; rc2=$?
check "morris: exit 0 twice" [ "$rc1$rc2" = 00 ]
check "morris header, exactly" [ "$(head -1 "$tmp/mo1/sens-morris/sensitivity.csv")" = "model,metric,param,mu,mu_star,mu_star_lo,mu_star_hi,sigma" ]
check "morris: 12 jobs x 2 models... 6 trajectories x 4 rows" [ "$(wc -l < "$tmp/mo1/sens-morris/summary.csv")" = 49 ]
check "morris: -j 1 and -j 2 identical" same "$tmp/mo1/sens-morris" "$tmp/mo2/sens-morris"
check "morris: reduced M exactly 0" [ "$(grep -c '^reduced,[a-z_]*,params.M,0,0,0,0,0$' "$tmp/mo1/sens-morris/sensitivity.csv")" = 2 ]

# ---- a failed job: refused, unless drop_failed ------------------------------------
cp -r "$tmp/j1" "$tmp/f"
SACCADE_TEST_FAULT=3:1 $SACCADE run $S/sens-small.yaml -j 2 --out "$tmp/f" --quiet 2>"$tmp/f.err"; rc=$?
check "failed job: exit 1 (got $rc)" [ "$rc" = 1 ]
check "failed job: the refusal counts the rows" grep -q 'sensitivity: refused: model complete, metric peak_velocity: 1 of 16 base rows unusable (1 with a failed run, 0 with the metric undefined)' "$tmp/f.err"
check "failed job: no sensitivity.csv (the old one removed)" [ ! -e "$tmp/f/sens-small/sensitivity.csv" ]
check "failed job: summary.csv still written" grep -q '^003,.*,complete,solver-failed' "$tmp/f/sens-small/summary.csv"
sed 's/  bootstrap: 200/  bootstrap: 200\n  drop_failed: true/' $S/sens-small.yaml > "$tmp/drop.yaml"
SACCADE_TEST_FAULT=3:1 $SACCADE run "$tmp/drop.yaml" -j 2 --out "$tmp/d" 2>"$tmp/d.err"; rc=$?
check "drop_failed: exit 1 (a job failed; got $rc)" [ "$rc" = 1 ]
check "drop_failed: the dropped rows said" grep -q 'model complete, metric peak_velocity: 1 of 16 base rows dropped' "$tmp/d.err"
check "drop_failed: sensitivity.csv written" [ -s "$tmp/d/sens-small/sensitivity.csv" ]

# ---- bad designs: exit 2, file:line:column and the key, nothing written ----------------
for f in bad-sobol-dim bad-sobol-n bad-sobol-range bad-sobol-log bad-sobol-param bad-analysis-metric; do
    $SACCADE run $S/$f.yaml --out "$tmp/bad" --quiet 2>"$tmp/bad.err"; rc=$?
    check "$f: exit 2 (got $rc)" [ "$rc" = 2 ]
    check "$f: FILE:LINE:COL: key" grep -q "^$S/$f.yaml:[0-9]*:[0-9]*: key '" "$tmp/bad.err"
    check "$f: nothing written" [ ! -e "$tmp/bad" ]
done
sed 's/N: 16/N: 12/' $S/sens-small.yaml > "$tmp/n12.yaml"
$SACCADE validate "$tmp/n12.yaml" >/dev/null 2>"$tmp/n12.err"; rc=$?
check "N 12: valid, with a warning (got $rc)" [ "$rc" = 0 ] && grep -q "warning: N = 12 is not a power of two" "$tmp/n12.err"

echo "cli_sens: $pass passed, $fail failed"
[ "$fail" = 0 ]
