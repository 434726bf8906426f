#!/bin/sh
# tests/cli_mpi.sh - run --mpi (the MPI build): under
# mpirun -np 3 --oversubscribe on localhost, summary.csv and every trajectory
# equal a local -j 2 run byte for byte (a 6-job and a 400-job study); a rank
# that hangs is reported and its job gets the row a local run gives; a rank
# that crashes makes Open MPI end the job, and --mpi --resume then completes
# it to the local outputs; with orte_abort_on_non_zero_status 0 a crashed rank
# is reported and the outputs still equal the local run; --mpi --shard is
# refused.  Looks for build/mpi/saccade itself (MPI_SACCADE overrides); without
# it (or without mpirun) nothing runs: "mpi: 0 passed, 0 failed".
MPIS=${MPI_SACCADE:-build/mpi/saccade}
LOCAL=${SACCADE:-build/saccade}
if [ ! -x "$MPIS" ] || ! command -v mpirun >/dev/null 2>&1; then
    echo "mpi: skipped: no $MPIS or no mpirun (make MPI=1 with Open MPI installed)" >&2
    echo "mpi: 0 passed, 0 failed"
    exit 0
fi
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "mpi: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
same_outputs() {
    cmp -s "$1/summary.csv" "$2/summary.csv" || return 1
    [ -d "$1/trajectories" ] || return 0
    diff -r "$1/trajectories" "$2/trajectories" >/dev/null
}
mpi() { # mpi [mpirun options --] saccade-run-args...
    mo=""
    while [ "$1" != "--" ]; do mo="$mo $1"; shift; done
    shift
    # shellcheck disable=SC2086
    timeout 300 mpirun --allow-run-as-root --oversubscribe $mo -np 3 \
        ${SACCADE_TEST_FAULT:+-x SACCADE_TEST_FAULT} "$MPIS" run "$@"
}
# the local reference runs use the MPI binary without --mpi (the same code)
cp $S/run-basic.yaml "$tmp/basic.yaml"
cp $S/run-many.yaml "$tmp/many.yaml"

# ---- equal outputs -----------------------------------------------------------
for st in basic many; do
    name=run-$st
    "$MPIS" run "$tmp/$st.yaml" -j 2 --out "$tmp/local" --quiet
    mpi -- "$tmp/$st.yaml" --mpi --out "$tmp/mpi" --quiet 2>"$tmp/$st.err"; rc=$?
    check "$name: mpirun exit 0 (got $rc: $(tail -3 "$tmp/$st.err"))" [ "$rc" = 0 ]
    check "$name: summary.csv and trajectories equal the local -j 2 run" \
        same_outputs "$tmp/local/$name" "$tmp/mpi/$name"
    check "$name: study.json says 2 worker ranks" grep -q '"workers": 2,' "$tmp/mpi/$name/study.json"
    check "$name: study.json: nothing reused" grep -q '"reused": 0,' "$tmp/mpi/$name/study.json"
done
# the normal build's binary gives the same bytes too
"$LOCAL" run "$tmp/basic.yaml" -j 2 --out "$tmp/plain" --quiet 2>/dev/null
if [ -x "$LOCAL" ]; then
    check "run-basic: equal to build/saccade's local run" same_outputs "$tmp/plain/run-basic" "$tmp/mpi/run-basic"
fi

# ---- a rank that hangs: reported, its job a timeout row as in a local run ------
export SACCADE_TEST_FAULT=3:3,5:1
rm -rf "$tmp/local" "$tmp/mpi"
"$MPIS" run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet --job-timeout 1 2>/dev/null
mpi -- "$tmp/basic.yaml" --mpi --out "$tmp/mpi" --quiet --job-timeout 1 >"$tmp/hang.err" 2>&1; rc=$?
check "hang: exit 1 (failed rows), got $rc" [ "$rc" = 1 ]
check "hang: the rank is reported" grep -q "rank [12] lost (no answer for 1 s" "$tmp/hang.err"
check "hang: outputs equal the local run with the same faults" same_outputs "$tmp/local/run-basic" "$tmp/mpi/run-basic"
check "hang: job 003 is a timeout row" grep -q '^003,.*,timeout,' "$tmp/mpi/run-basic/summary.csv"

# ---- a rank that crashes: Open MPI ends the job; --resume completes it ---------
export SACCADE_TEST_FAULT=3:2
rm -rf "$tmp/mpi"
mpi -- "$tmp/basic.yaml" --mpi --out "$tmp/mpi" --quiet >"$tmp/crash.err" 2>&1; rc=$?
check "crash: mpirun exits non-zero (got $rc)" [ "$rc" != 0 ]
check "crash: no summary.csv written" [ ! -e "$tmp/mpi/run-basic/summary.csv" ]
check "crash: the answered jobs are in .results" [ -s "$tmp/mpi/run-basic/.results" ]
unset SACCADE_TEST_FAULT
rm -rf "$tmp/local"
"$MPIS" run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet
mpi -- "$tmp/basic.yaml" --mpi --resume --out "$tmp/mpi" --quiet 2>"$tmp/resume.err"; rc=$?
check "crash: --mpi --resume exit 0 (got $rc)" [ "$rc" = 0 ]
check "crash: after --resume the outputs equal the local run" same_outputs "$tmp/local/run-basic" "$tmp/mpi/run-basic"
check "crash: study.json counts the reused jobs" grep -q '"reused": [1-5],' "$tmp/mpi/run-basic/study.json"

# ---- the same crash with the runtime told not to abort: reported, complete -----
export SACCADE_TEST_FAULT=3:2
rm -rf "$tmp/local" "$tmp/mpi"
"$MPIS" run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet --job-timeout 1 2>/dev/null
mpi --mca orte_abort_on_non_zero_status 0 -- "$tmp/basic.yaml" --mpi --out "$tmp/mpi" --quiet \
    --job-timeout 1 >"$tmp/crash2.err" 2>&1; rc=$?
check "crash, no abort: mpirun exits non-zero (got $rc)" [ "$rc" != 0 ]
check "crash, no abort: the rank is reported" grep -q "rank [12] lost" "$tmp/crash2.err"
check "crash, no abort: outputs equal the local run" same_outputs "$tmp/local/run-basic" "$tmp/mpi/run-basic"
check "crash, no abort: job 003 is a crashed row" grep -q '^003,.*,crashed,' "$tmp/mpi/run-basic/summary.csv"
unset SACCADE_TEST_FAULT

# ---- --resume after a torn last record: .results cut to whole records ----------
rm -rf "$tmp/local" "$tmp/torn"
"$MPIS" run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet
"$MPIS" run "$tmp/basic.yaml" -j 2 --out "$tmp/torn" --quiet
T=$tmp/torn/run-basic
rs=$(( $(wc -c < "$T/.results") / 6 ))
head -c $((rs * 2 + rs / 2)) "$T/.results" > "$tmp/cut" && cat "$tmp/cut" > "$T/.results"
rm "$T/summary.csv"
mpi -- "$tmp/basic.yaml" --mpi --resume --out "$tmp/torn" 2>"$tmp/torn.err"; rc=$?
check "torn record: --mpi --resume exit 0 (got $rc)" [ "$rc" = 0 ]
check "torn record: every answer of the ranks accepted" sh -c "! grep -q 'did not accept' '$tmp/torn.err'"
check "torn record: outputs equal the local run" same_outputs "$tmp/local/run-basic" "$T"
check "torn record: .results holds 6 whole records" [ "$(wc -c < "$T/.results")" = $((rs * 6)) ]

# ---- rank 0 holds the directory's lock ---------------------------------------------
if command -v flock >/dev/null 2>&1; then
    flock "$T/.lock" sleep 5 &
    fpid=$!
    sleep 0.3
    mpi -- "$tmp/basic.yaml" --mpi --out "$tmp/torn" >"$tmp/lock.err" 2>&1; rc=$?
    check "--mpi on a busy directory: exit 2 (got $rc)" [ "$rc" = 2 ]
    check "--mpi on a busy directory: says it is in use" grep -q 'in use by another run' "$tmp/lock.err"
    kill $fpid 2>/dev/null; wait $fpid 2>/dev/null
fi

# ---- refused ---------------------------------------------------------------------
mpi -- "$tmp/basic.yaml" --mpi --shard 1/2 --out "$tmp/sh" >"$tmp/shard.err" 2>&1; rc=$?
check "--mpi --shard: exit 2 (got $rc)" [ "$rc" = 2 ]
check "--mpi --shard: says why" grep -q -- "--mpi and --shard together" "$tmp/shard.err"
if [ -x "$LOCAL" ] && [ "$LOCAL" != "$MPIS" ]; then
    "$LOCAL" run "$tmp/basic.yaml" --mpi --out "$tmp/no" 2>"$tmp/nompi.err"; rc=$?
    check "build/saccade --mpi: exit 2" [ "$rc" = 2 ]
    check "build/saccade --mpi: no MPI support message" grep -q "no MPI support (make MPI=1)" "$tmp/nompi.err"
    check "build/saccade --mpi: nothing created" [ ! -e "$tmp/no" ]
fi

echo "mpi: $pass passed, $fail failed"
[ "$fail" = 0 ]
