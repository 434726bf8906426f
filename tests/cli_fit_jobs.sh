#!/bin/sh
# tests/cli_fit_jobs.sh - a fit study's fits as jobs of the runner (issue 14,
# item 3): on the shipped GazeBase excerpt (tests/data/gazebase/, CC BY 4.0,
# attribution in its README), fits.csv and models.csv byte-identical at -j 1
# and -j 2, after kill -9 mid-study then --resume (finished fits reused, a
# crashed and a hung one fitted again), and from shards 1/2 + 2/2 merged; the
# outputs behind the generation switch (a run killed mid-jobs or mid-commit
# leaves the previous outputs whole); validate's job count; study.json's
# provenance; a subject fit refits on --resume.  Deterministic crashes and
# hangs come from SACCADE_TEST_FAULT (runner.h), the mid-commit kill from
# SACCADE_TEST_COMMIT (outputs.c).  Also: the derive switches in a fit's key, and
# a derived constant refused as a free setting.  Prints "cli_fit_jobs: N passed,
# N failed".
SACCADE=${SACCADE:-build/saccade}
ST=studies/fit-gazebase.yaml
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
here=$(pwd)
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_fit_jobs: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
# same_tables A B: fits.csv and models.csv of two run directories identical
same_tables() { cmp -s "$1/fits.csv" "$2/fits.csv" && cmp -s "$1/models.csv" "$2/models.csv"; }
no_tmp() { [ -z "$(find "$1" -name '*.tmp*' 2>/dev/null)" ]; }
# resume counts "REUSED RECOMPUTED REJECTED STALE" from the resume line
reused() { sed -n 's/.*resume: \([0-9]*\) jobs\{0,1\} reused, \([0-9]*\) recomputed, \([0-9]*\) records\{0,1\} rejected.*, \([0-9]*\) not of this study.*/\1 \2 \3 \4/p' "$1"; }

# ---- validate counts the fits -----------------------------------------------------
out=$($SACCADE validate $ST 2>&1); rc=$?
check "validate: 16 jobs, fits of 8 saccades x 2 models (got: $out)" [ "$rc" = 0 -a "$out" = "$ST: ok, 16 jobs (fits of 8 saccades x 2 models)" ]
out=$($SACCADE validate studies/fit-gazebase-subject.yaml 2>&1)
check "validate: a subject fit is one job per model (got: $out)" [ "$out" = "studies/fit-gazebase-subject.yaml: ok, 2 jobs (subject fits of 8 saccades, one per model)" ]

# ---- -j 2 and -j 1 -------------------------------------------------------------
$SACCADE run $ST -j 2 --out "$tmp/a" --quiet; rc=$?
A=$tmp/a/fit-gazebase
check "reference run -j 2: exit 0 (got $rc)" [ "$rc" = 0 ]
check "16 fit rows" [ "$(tail -n +2 "$A/fits.csv" | wc -l)" = 16 ]
recsize=$(( $(wc -c < "$A/.results") / 16 ))
check "every fit recorded in .results (16 records of $recsize bytes)" [ "$(wc -c < "$A/.results")" = $((recsize * 16)) ]
check "outputs are links into the current generation" sh -c "[ -L '$A/fits.csv' ] && [ -L '$A/models.csv' ] && [ -L '$A/study.json' ] && [ -L '$A/figures' ] && [ \"\$(readlink '$A/fits.csv')\" = .current/fits.csv ]"
for k in git_commit started host engine_version workers wall_seconds; do
    check "study.json has $k" grep -q "\"$k\": " "$A/study.json"
done
check "study.json: started is an ISO 8601 UTC time" grep -q '"started": "[0-9-]*T[0-9:]*Z"' "$A/study.json"
mkdir -p "$tmp/keep"
cp "$A/fits.csv" "$A/models.csv" "$A/study.json" "$tmp/keep/"
cur=$(readlink "$A/.current")
$SACCADE run $ST -j 1 --out "$tmp/b" --quiet; rc=$?
check "-j 1: exit 0 (got $rc)" [ "$rc" = 0 ]
check "-j 1 and -j 2: fits.csv and models.csv byte-identical" same_tables "$A" "$tmp/b/fit-gazebase"

# ---- kill -9 mid-study, then --resume, in the directory of the reference ------------
# job 3 crashes (a row, recorded as the runner's failure) and job 16 hangs (the
# last one handed out, so that none waits behind it), so that the runner is
# deterministically mid-study once the other 15 are recorded
ino=$(stat -c %i "$A/.results")
SACCADE_TEST_FAULT=3:2,16:3 $SACCADE run $ST -j 2 --job-timeout 600 --out "$tmp/a" --quiet 2>/dev/null &
pid=$!
n=0; i=0
while [ $i -lt 1200 ]; do
    # the new run's .results (a run without --resume starts a new one)
    [ "$(stat -c %i "$A/.results")" != "$ino" ] &&
        n=$(( $(wc -c < "$A/.results" 2>/dev/null || echo 0) / recsize ))
    [ "$n" -ge 15 ] && break
    sleep 0.1; i=$((i + 1))
done
check "kill -9 run: 15 of 16 jobs recorded while job 16 hangs (got $n)" [ "$n" = 15 ]
kill -KILL $pid
wait $pid 2>/dev/null
sleep 0.2
check "kill -9: no worker left behind" [ -z "$(ps -eo args | grep -F "$tmp/a" | grep -v grep)" ]
check "kill -9 mid-study: the previous outputs intact" sh -c "cmp -s '$tmp/keep/fits.csv' '$A/fits.csv' && cmp -s '$tmp/keep/models.csv' '$A/models.csv' && cmp -s '$tmp/keep/study.json' '$A/study.json'"
check "kill -9 mid-study: .current unchanged" [ "$(readlink "$A/.current")" = "$cur" ]
$SACCADE run $ST -j 2 --out "$tmp/a" --resume 2>"$tmp/resume.err"; rc=$?
set -- $(reused "$tmp/resume.err")
check "--resume: exit 0 (got $rc: $(tail -1 "$tmp/resume.err"))" [ "$rc" = 0 ]
check "--resume: 14 fits reused, the crashed and the hung one fitted again ($*)" [ "${1:-x}" = 14 ] && [ "${2:-x}" = 2 ] && [ "${3:-x}" = 0 ]
check "--resume after kill -9: fits.csv and models.csv byte-identical" same_tables "$tmp/keep" "$A"
check "--resume: study.json says 14 reused" grep -q '"reused": 14,' "$A/study.json"
check "--resume: no temporary, one generation" sh -c "[ -z \"\$(find '$tmp/a' -name '*.tmp*')\" ] && [ \$(ls -d '$A'/.gen-* | wc -l) = 1 ]"
$SACCADE run $ST -j 2 --out "$tmp/a" --resume 2>"$tmp/resume2.err"; rc=$?
set -- $(reused "$tmp/resume2.err")
check "--resume of a finished study: all 16 reused, identical ($*)" [ "$rc" = 0 ] && [ "${1:-x}" = 16 ] && same_tables "$tmp/keep" "$A"

# ---- a crashed fit without --resume is a row; a changed setting is a new key --------
SACCADE_TEST_FAULT=2:2 $SACCADE run $ST -j 2 --out "$tmp/c" --quiet 2>"$tmp/c.err"; rc=$?
C=$tmp/c/fit-gazebase
check "a crashed fit: exit 1 (got $rc)" [ "$rc" = 1 ]
check "a crashed fit: its row solver-failed, the others fitted" sh -c "[ \"\$(sed -n 3p '$C/fits.csv' | cut -d, -f1-3)\" = '1,reduced,solver-failed' ] && [ \$(grep -c ',ok,\|,bound,' '$C/fits.csv') = 15 ]"
check "a crashed fit: the message names the crash" grep -q "saccade 1 reduced: solver-failed: crashed: worker killed by signal" "$tmp/c.err"
sed -e 's/input.pulse_ag: \[0.05, 1.5\]/input.pulse_ag: [0.05, 1.4]/' \
    -e "s|file: ../tests/|file: $here/tests/|" $ST > "$tmp/changed.yaml"
$SACCADE run "$tmp/changed.yaml" -j 2 --out "$tmp/c" --resume 2>"$tmp/c2.err"; rc=$?
set -- $(reused "$tmp/c2.err")
check "changed bounds: no record reused, all 16 not of this study (a fit's key holds its bounds: $*)" [ "${1:-x}" = 0 ] && [ "${4:-x}" = 16 ]

# ---- shards 1/2 + 2/2 and merge ------------------------------------------------------
for i in 1 2; do
    $SACCADE run $ST -j 2 --shard $i/2 --out "$tmp/sh" --quiet; rc=$?
    check "shard $i/2: exit 0 (got $rc)" [ "$rc" = 0 ]
done
SH=$tmp/sh/fit-gazebase/shards
check "shard 1/2: its 8 rows and a manifest of 8 jobs" sh -c "[ \$(tail -n +2 '$SH/1-of-2/fits.csv' | wc -l) = 8 ] && [ \$(grep -c '^job ' '$SH/1-of-2/manifest.txt') = 8 ]"
check "nothing written outside shards/" [ "$(ls "$tmp/sh/fit-gazebase")" = shards ]
$SACCADE merge --out "$tmp/m" "$SH" 2>"$tmp/m.err"; rc=$?
M=$tmp/m/fit-gazebase
check "merge: exit 0 (got $rc: $(head -1 "$tmp/m.err"))" [ "$rc" = 0 ]
check "merge: fits.csv and models.csv byte-identical to the local run" same_tables "$tmp/keep" "$M"
check "merge: the three figures" sh -c "[ -s '$M/figures/fit-overlay.png' ] && [ -s '$M/figures/fit-main-sequence.png' ] && [ -s '$M/figures/fit-params.png' ]"
$SACCADE merge --out "$tmp/m2" "$SH/1-of-2" 2>"$tmp/m2.err"; rc=$?
check "merge of one shard of two: refused, naming the missing one" [ "$rc" = 2 ] && grep -q "missing shard 2 of 2" "$tmp/m2.err"

# ---- the generation switch: a run killed in its commit leaves the old set -----------
cur=$(readlink "$A/.current")
cp "$A/study.json" "$tmp/keep/study.json"
SACCADE_TEST_COMMIT=1 $SACCADE run $ST -j 2 --out "$tmp/a" --resume --quiet 2>/dev/null; rc=$?
check "killed after writing the new tables (exit $rc): old outputs and .current intact" sh -c "[ '$rc' = 137 ] && [ \"\$(readlink '$A/.current')\" = '$cur' ] && cmp -s '$tmp/keep/fits.csv' '$A/fits.csv' && cmp -s '$tmp/keep/study.json' '$A/study.json'"
$SACCADE run $ST -j 2 --out "$tmp/a" --resume --quiet; rc=$?
check "the next run: exit 0, a new generation, the killed one's swept" sh -c "[ '$rc' = 0 ] && [ \"\$(readlink '$A/.current')\" != '$cur' ] && [ \$(ls -d '$A'/.gen-* | wc -l) = 1 ]"
check "the next run: fits.csv byte-identical" same_tables "$tmp/keep" "$A"
check "no temporary names left" no_tmp "$tmp/a"

# ---- an earlier build's flat outputs are adopted, not mixed -----------------------------
mkdir -p "$tmp/flat/fit-gazebase/figures"
echo old > "$tmp/flat/fit-gazebase/fits.csv"; echo old > "$tmp/flat/fit-gazebase/models.csv"
echo old > "$tmp/flat/fit-gazebase/shared.csv"; echo '{}' > "$tmp/flat/fit-gazebase/study.json"
cp -r "$A/.results" "$tmp/flat/fit-gazebase/"
$SACCADE run $ST -j 2 --out "$tmp/flat" --resume --quiet; rc=$?
F=$tmp/flat/fit-gazebase
check "flat layout adopted: exit 0, links, identical tables" sh -c "[ '$rc' = 0 ] && [ -L '$F/fits.csv' ] && cmp -s '$tmp/keep/fits.csv' '$F/fits.csv'"
check "flat layout: a per-saccade set has no shared.csv" [ ! -e "$F/shared.csv" ]

# ---- a subject fit: --resume fits it again, identically ---------------------------------
SUB=tests/studies/fit-subject-fmax.yaml
$SACCADE run $SUB -j 2 --out "$tmp/s" --quiet; rc=$?
check "subject fit: exit 0 (got $rc)" [ "$rc" = 0 ]
cp "$tmp/s/sub/fits.csv" "$tmp/s/sub/shared.csv" "$tmp/keep/" 2>/dev/null
$SACCADE run $SUB -j 1 --out "$tmp/s" --resume 2>"$tmp/s.err"; rc=$?
set -- $(reused "$tmp/s.err")
check "subject fit --resume: fitted again (0 reused, 1 recomputed: $*)" [ "$rc" = 0 ] && [ "${1:-x}" = 0 ] && [ "${2:-x}" = 1 ]
check "subject fit --resume -j 1: fits.csv and shared.csv byte-identical" sh -c "cmp -s '$tmp/keep/fits.csv' '$tmp/s/sub/fits.csv' && cmp -s '$tmp/keep/shared.csv' '$tmp/s/sub/shared.csv'"
$SACCADE run $SUB --shard 1/2 --out "$tmp/s" 2>"$tmp/s2.err"; rc=$?
check "subject fit --shard: exit 2 with the reason" [ "$rc" = 2 ] && grep -q "subject fit is one joint problem per model" "$tmp/s2.err"

# ---- the derive switches are part of a fit's key ---------------------------------
# With derive_tendon on, a fit that frees params.ktl moves kte and ltc with it;
# with the switch off and kte, ltc given as the derived values the start is
# bit-identical but the fits differ, so --resume must not take one for the
# other.  The values below are the derived ones to the bit: a one-job sweep
# (whose key leaves the switches out: the values decide one run) is reused
# across the two forms, which is what makes the fit check below bite.
KV="kte: 0.03333333333333333, ltc: 0.5316599122236565"
printf 'name: dsw\ntitle: t\nmodels: [complete]\nparams: {derive_tendon: true}\n' >"$tmp/dsw1.yaml"
printf 'name: dsw\ntitle: t\nmodels: [complete]\nparams: {%s}\n' "$KV" >"$tmp/dsw2.yaml"
$SACCADE run "$tmp/dsw1.yaml" --out "$tmp/d" --quiet
$SACCADE run "$tmp/dsw2.yaml" --out "$tmp/d" --resume 2>"$tmp/dsw.err"
set -- $(reused "$tmp/dsw.err")
check "a sweep job: derived and hand-set kte, ltc share a key (1 reused: $*)" [ "${1:-x}" = 1 ]
fit_form() { # fit_form PARAMS-LINE > study: complete model, params.ktl free too
    sed -e "s|^models: .*|models: [complete]|" -e "s|^fit:|params: {$1}\nfit:|" \
        -e "s|^    input.pulse_onset: null|    input.pulse_onset: null\n    params.ktl: [1.2, 1.8]|" \
        -e "s|file: ../tests/data|file: $here/tests/data|" -e "/^outputs:/,\$d" $ST
}
fit_form "derive_tendon: true" >"$tmp/dfit1.yaml"
fit_form "$KV" >"$tmp/dfit2.yaml"
$SACCADE run "$tmp/dfit2.yaml" -j 2 --out "$tmp/dfresh" --quiet; rc2=$?
$SACCADE run "$tmp/dfit1.yaml" -j 2 --out "$tmp/df" --quiet; rc1=$?
check "derive fit studies run (exit $rc1, $rc2)" [ "$rc1" = 0 ] && [ "$rc2" = 0 ]
$SACCADE run "$tmp/dfit2.yaml" -j 2 --out "$tmp/df" --resume 2>"$tmp/df.err"
set -- $(reused "$tmp/df.err")
check "fits with derive_tendon on are not reused with it off (0 reused: $*)" [ "${1:-x}" = 0 ]
check "... and the resumed run equals a fresh one" cmp -s "$tmp/dfresh/fit-gazebase/fits.csv" "$tmp/df/fit-gazebase/fits.csv"

# a derived constant cannot be free: refused at its key before any fit, in a
# study (file:line:col, nothing written) and on the command line (--free)
sed -e "s|^    params.ktl: \[1.2, 1.8\]|    params.kte: null|" "$tmp/dfit1.yaml" >"$tmp/dfit3.yaml"
$SACCADE run "$tmp/dfit3.yaml" --out "$tmp/dbad" --quiet 2>"$tmp/dbad.err"; rc=$?
check "a free derived constant: exit 2 (got $rc)" [ "$rc" = 2 ]
check "... named at its line and key: $(cat "$tmp/dbad.err")" grep -q "dfit3.yaml:[0-9]*:[0-9]*: key 'fit.free.params.kte': free setting 'params.kte': parameter 'kte' is set, but derive_tendon derives it" "$tmp/dbad.err"
check "... nothing written" [ ! -e "$tmp/dbad" ]
$SACCADE fit tests/data/gazebase/hss-excerpt.csv --rate 1000 --x x --labels lab=2 --model complete \
    --set derive_tendon=true --free params.ltc >"$tmp/dbad.csv" 2>"$tmp/dbad2.err"; rc=$?
check "saccade fit --free of a derived constant: exit 2 (got $rc), no rows" [ "$rc" = 2 ] && [ ! -s "$tmp/dbad.csv" ]
check "... with the reason: $(cat "$tmp/dbad2.err")" grep -q "free setting 'params.ltc': parameter 'ltc' is set, but derive_tendon derives it" "$tmp/dbad2.err"

echo "cli_fit_jobs: $pass passed, $fail failed"
[ "$fail" = 0 ]
