#!/bin/sh
# tests/cli_run.sh - the run, validate and list commands: determinism across
# -j, fault isolation (solver failure, segfault, hang, early exit), SIGINT
# mid-run, bad study files, validate and list.  Prints
# "cli_run: N passed, N failed"; exits non-zero on failure.
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_run: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
# no temporary file anywhere under a directory
no_tmp() { [ -z "$(find "$1" -name '*.tmp*' 2>/dev/null)" ]; }

# ---- -j 1 and -j 4 give the same files, byte for byte -----------------------
$SACCADE run $S/run-basic.yaml -j 1 --out "$tmp/j1" --quiet; rc1=$?
$SACCADE run $S/run-basic.yaml -j 4 --out "$tmp/j4" --quiet; rc4=$?
check "-j 1 exit 0" [ "$rc1" = 0 ]
check "-j 4 exit 0" [ "$rc4" = 0 ]
check "summary.csv identical for -j 1 and -j 4" cmp -s "$tmp/j1/run-basic/summary.csv" "$tmp/j4/run-basic/summary.csv"
n=0
for f in "$tmp"/j1/run-basic/trajectories/*.csv; do
    n=$((n + 1))
    cmp -s "$f" "$tmp/j4/run-basic/trajectories/${f##*/}" || no "trajectory ${f##*/} differs between -j 1 and -j 4"
done
check "12 trajectory files (6 jobs x 2 models), got $n" [ "$n" = 12 ]
check "summary.csv has a header and 12 rows" [ "$(wc -l < "$tmp/j1/run-basic/summary.csv")" = 13 ]
check "summary.csv header" [ "$(head -1 "$tmp/j1/run-basic/summary.csv" | cut -d, -f1-7)" = "job,input.amplitude,params.M,model,status,message,amplitude_target" ]
check "rows in job then model order" [ "$(sed -n '2,5p' "$tmp/j4/run-basic/summary.csv" | cut -d, -f1,4 | tr '\n' ' ')" = "001,complete 001,reduced 002,complete 002,reduced " ]
check "every row ok" [ "$(cut -d, -f5 "$tmp/j1/run-basic/summary.csv" | grep -c '^ok$')" = 12 ]
check "trajectory header" [ "$(head -1 "$tmp/j1/run-basic/trajectories/003-reduced.csv")" = "model,t,theta,dtheta,lm1,dlm1,lm2,dlm2,Ft1,Ft2,a1,a2,n1,n2,Fact1,Fact2,Fpe1,Fpe2" ]
check "study.json written" [ -s "$tmp/j1/run-basic/study.json" ]
check "figures/ created" [ -d "$tmp/j1/run-basic/figures" ]
check "no temporary files left" no_tmp "$tmp/j4"
if command -v python3 >/dev/null 2>&1; then
    check "study.json is valid JSON with 6 jobs and the parameters" python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["name"] == "run-basic" and d["workers"] == 4 and len(d["jobs"]) == 6
j = d["jobs"][1]
assert j["id"] == "002" and j["swept"] == {"input.amplitude": 5, "params.M": 1}
assert j["models"]["complete"]["params"]["M"] == 1 and j["input"]["pulse_width"] == 0.01
assert j["models"]["reduced"]["status"] == "ok" and j["models"]["reduced"]["cpu_seconds"] > 0
' "$tmp/j4/run-basic/study.json"
fi

# ---- fault isolation: each kind of failure is a row; the rest complete ------
# job 2 fails (kind 1 solver, 2 segfault, 3 hang, 4 early exit)
for k in 1 2 3 4; do
    case $k in
    1) want=solver-failed ;; 2) want=crashed ;; 3) want=timeout ;; 4) want=exited ;;
    esac
    SACCADE_TEST_FAULT=2:$k $SACCADE run $S/run-basic.yaml -j 2 --job-timeout 1 \
        --out "$tmp/f$k" --quiet 2>"$tmp/f$k.err"; rc=$?
    sum="$tmp/f$k/run-basic/summary.csv"
    check "fault $k: exit status 1 (got $rc)" [ "$rc" = 1 ]
    check "fault $k: job 002 is $want" [ "$(grep '^002,' "$sum" | cut -d, -f5 | sort -u)" = "$want" ]
    check "fault $k: the 10 other rows are ok" [ "$(grep -v '^002,' "$sum" | cut -d, -f5 | grep -c '^ok$')" = 10 ]
    check "fault $k: failed job listed on stderr" grep -q "job 002 complete: $want" "$tmp/f$k.err"
    check "fault $k: no trajectory for the failed job" [ ! -e "$tmp/f$k/run-basic/trajectories/002-complete.csv" ]
    check "fault $k: no temporary files" no_tmp "$tmp/f$k"
done
check "segfault message names the signal" grep -q '^002,5,1,complete,crashed,worker killed by signal 11 (Segmentation fault),' "$tmp/f2/run-basic/summary.csv"
check "early exit message gives the status" grep -q 'worker exited with status 3' "$tmp/f4/run-basic/summary.csv"
# several faults at once, the first and the last job, one worker
SACCADE_TEST_FAULT=001:2,6:4 $SACCADE run $S/run-basic.yaml -j 1 --out "$tmp/f5" --quiet 2>/dev/null; rc=$?
check "two faults, -j 1: exit 1" [ "$rc" = 1 ]
check "two faults, -j 1: 8 ok rows" [ "$(cut -d, -f5 "$tmp/f5/run-basic/summary.csv" | grep -c '^ok$')" = 8 ]
# a failed job's rows are the same whatever -j is
SACCADE_TEST_FAULT=2:1 $SACCADE run $S/run-basic.yaml -j 1 --out "$tmp/f1j1" --quiet 2>/dev/null
check "solver failure rows identical for -j 1 and -j 2" cmp -s "$tmp/f1j1/run-basic/summary.csv" "$tmp/f1/run-basic/summary.csv"

# ---- SIGINT mid-run: exit 130, no partial or temporary file -----------------
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/int" --quiet 2>"$tmp/int.err" &
pid=$!
sleep 0.3
kill -INT $pid
wait $pid; rc=$?
check "SIGINT: exit status 130 (got $rc)" [ "$rc" = 130 ]
check "SIGINT: no temporary files" no_tmp "$tmp/int"
check "SIGINT: no summary.csv" [ ! -e "$tmp/int/run-many/summary.csv" ]
check "SIGINT: no trajectory file" [ -z "$(ls "$tmp/int/run-many/trajectories" 2>/dev/null)" ]
check "SIGINT: says it was interrupted" grep -q 'interrupted' "$tmp/int.err"
# SIGTERM over a previous complete run: 143, and the old outputs intact
mkdir -p "$tmp/term" && cp -R "$tmp/j1/run-basic" "$tmp/term/run-many" 2>/dev/null
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/term" --quiet 2>/dev/null &
pid=$!
sleep 0.3
kill -TERM $pid
wait $pid; rc=$?
check "SIGTERM: exit status 143 (got $rc)" [ "$rc" = 143 ]
check "SIGTERM: the previous summary.csv untouched" cmp -s "$tmp/term/run-many/summary.csv" "$tmp/j1/run-basic/summary.csv"
check "SIGTERM: no temporary files" no_tmp "$tmp/term"

# ---- bad study: exit 2, FILE:LINE, nothing created -------------------------
$SACCADE run $S/run-bad.yaml --out "$tmp/bad/out" 2>"$tmp/bad.err"; rc=$?
check "bad study: exit 2 (got $rc)" [ "$rc" = 2 ]
check "bad study: message names file:line:col" grep -q "^$S/run-bad.yaml:6:3: key 'params.Mass'" "$tmp/bad.err"
check "bad study: nothing created under --out" [ ! -e "$tmp/bad" ]
$SACCADE run $S/no-such-study.yaml --out "$tmp/bad/out" 2>/dev/null; rc=$?
check "missing study: exit 2" [ "$rc" = 2 ]
check "missing study: nothing created" [ ! -e "$tmp/bad" ]
$SACCADE run $S/run-basic.yaml -j 0 --out "$tmp/bad/out" 2>/dev/null; rc=$?
check "-j 0: exit 2" [ "$rc" = 2 ]
$SACCADE run $S/run-basic.yaml --job-timeout -1 --out "$tmp/bad/out" 2>/dev/null; rc=$?
check "--job-timeout -1: exit 2" [ "$rc" = 2 ]
$SACCADE run $S/run-basic.yaml --bogus --out "$tmp/bad/out" 2>/dev/null; rc=$?
check "unknown option: exit 2" [ "$rc" = 2 ]
check "bad arguments: nothing created" [ ! -e "$tmp/bad" ]
: > "$tmp/file"
$SACCADE run $S/run-one.yaml --out "$tmp/file" --quiet 2>/dev/null; rc=$?
check "--out is a file: exit 2" [ "$rc" = 2 ]

# ---- a one-model study; progress lines off a terminal ---------------------
$SACCADE run $S/run-one.yaml --out "$tmp/one" 2>"$tmp/one.err"; rc=$?
check "one-model study: exit 0" [ "$rc" = 0 ]
check "one-model study: one row" [ "$(wc -l < "$tmp/one/run-one/summary.csv")" = 2 ]
check "one-model study: no trajectories/ when not asked" [ ! -e "$tmp/one/run-one/trajectories" ]
check "plain progress line off a terminal" grep -q '^run-one: 1/1 jobs (100%)' "$tmp/one.err"
check "closing account" grep -q '1 job, 1 ok, 0 failed' "$tmp/one.err"
$SACCADE run $S/run-one.yaml --out "$tmp/q" --quiet 2>"$tmp/q.err"
check "--quiet prints nothing" [ ! -s "$tmp/q.err" ]

# ---- validate and list -------------------------------------------------------
out=$($SACCADE validate $S/run-basic.yaml); rc=$?
check "validate: exit 0" [ "$rc" = 0 ]
check "validate: job count ($out)" [ "$out" = "$S/run-basic.yaml: ok, 6 jobs (12 runs of 2 models)" ]
$SACCADE validate $S/run-bad.yaml 2>"$tmp/v.err"; rc=$?
check "validate bad: exit 2" [ "$rc" = 2 ]
check "validate bad: file:line" grep -q "^$S/run-bad.yaml:6:3:" "$tmp/v.err"
mkdir "$tmp/list" && cp $S/run-basic.yaml $S/run-one.yaml "$tmp/list/"
out=$($SACCADE list "$tmp/list"); rc=$?
check "list: exit 0" [ "$rc" = 0 ]
check "list: names and titles" [ "$(printf '%s\n' "$out" | sed 's/  */ /g')" = "$(printf 'run-basic runner test: 6 short jobs of both models\nrun-one runner test: one job, complete model')" ]
$SACCADE list "$tmp/nope" 2>/dev/null; rc=$?
check "list of a missing directory: exit 2" [ "$rc" = 2 ]
for c in run validate list; do
    $SACCADE $c --help > "$tmp/help" 2>&1; rc=$?
    check "$c --help: exit 0 and usage" sh -c "[ $rc = 0 ] && grep -q '^usage: saccade $c' '$tmp/help'"
done

# ---- one runner per output directory: OUT/<name>/.lock -----------------------
$SACCADE run $S/run-many.yaml -j 1 --out "$tmp/lock" --quiet 2>"$tmp/lock1.err" &
pid=$!
sleep 0.5
$SACCADE run $S/run-many.yaml -j 1 --out "$tmp/lock" --quiet 2>"$tmp/lock2.err"; rc=$?
check "a second runner on a busy directory: exit 2 (got $rc)" [ "$rc" = 2 ]
check "a second runner: one line saying it is in use" sh -c "[ \$(wc -l < '$tmp/lock2.err') = 1 ] && grep -q 'in use by another run' '$tmp/lock2.err'"
wait $pid; rc=$?
check "the first runner completes normally (exit $rc: $(cat "$tmp/lock1.err"))" [ "$rc" = 0 ]
check "the first runner's outputs are whole" sh -c "[ \$(wc -l < '$tmp/lock/run-many/summary.csv') = 801 ] && [ \$(ls '$tmp/lock/run-many/trajectories' | wc -l) = 800 ]"
check "the first runner: no temporary files" no_tmp "$tmp/lock"
if command -v flock >/dev/null 2>&1; then
    # merge takes the same lock on its output directory
    $SACCADE run $S/run-basic.yaml -j 2 --shard 1/1 --out "$tmp/lm" --quiet
    mkdir -p "$tmp/lmo/run-basic"
    flock "$tmp/lmo/run-basic/.lock" sleep 3 &
    fpid=$!
    sleep 0.3
    $SACCADE merge --out "$tmp/lmo" "$tmp/lm/run-basic/shards" 2>"$tmp/lm.err"; rc=$?
    check "merge into a busy directory: exit 2, in use (got $rc)" sh -c "[ $rc = 2 ] && grep -q 'in use by another run' '$tmp/lm.err'"
    check "merge into a busy directory: nothing written" [ ! -e "$tmp/lmo/run-basic/summary.csv" ]
    kill $fpid 2>/dev/null; wait $fpid 2>/dev/null
fi

echo "cli_run: $pass passed, $fail failed"
[ "$fail" = 0 ]
