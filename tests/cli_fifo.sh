#!/bin/sh
# tests/cli_fifo.sh - a study file that can be read only once (a FIFO, as
# <(cat s.yaml) gives) works for run, run --shard and merge (--study FIFO,
# or the FIFO a manifest names), because each reads the file once and
# hashes and parses those bytes; list and report skip a FIFO in their
# directory instead of blocking on it.  Every command runs under timeout,
# so a hang is a failure, not a stuck test.
# Prints "cli_fifo: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_fifo: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
T=${T:-30} # seconds before a command counts as hung (exit 124)
# feed FIFO FILE: write FILE into the FIFO once, in the background; the
# writer gives up after T seconds if nobody opens the FIFO
feed() { timeout $T sh -c 'cat "$2" > "$1"' sh "$1" "$2" & }

# ---- run from a FIFO ------------------------------------------------------------
mkfifo "$tmp/s.fifo"
feed "$tmp/s.fifo" $S/run-one.yaml
timeout -s KILL $T $SACCADE run "$tmp/s.fifo" --out "$tmp/o" --quiet 2>"$tmp/run.err"; rc=$?
wait
check "run FIFO: exit 0, not a hang or 'empty study file' (got $rc: $(cat "$tmp/run.err"))" [ "$rc" = 0 ]
check "run FIFO: summary.csv written" [ -s "$tmp/o/run-one/summary.csv" ]
$SACCADE run $S/run-one.yaml --out "$tmp/r" --quiet
check "run FIFO: the same summary.csv as from the file" cmp -s "$tmp/o/run-one/summary.csv" "$tmp/r/run-one/summary.csv"

# ---- shards from a FIFO: the manifest's hash is of the bytes parsed ---------------
cp $S/run-basic.yaml "$tmp/basic.yaml"
for i in 1 2; do
    feed "$tmp/s.fifo" "$tmp/basic.yaml"
    timeout -s KILL $T $SACCADE run "$tmp/s.fifo" --shard $i/2 -j 2 --out "$tmp/sh" --quiet 2>"$tmp/sh.err"; rc=$?
    wait
    check "run --shard $i/2 of a FIFO: exit 0 (got $rc: $(cat "$tmp/sh.err"))" [ "$rc" = 0 ]
done
SH=$tmp/sh/run-basic/shards
for i in 1 2; do
    $SACCADE run "$tmp/basic.yaml" --shard $i/2 -j 2 --out "$tmp/shf" --quiet
done
SHF=$tmp/shf/run-basic/shards
check "the manifest hashes the FIFO's bytes as the file's" [ "$(grep '^study_hash' "$SH/1-of-2/manifest.txt")" = "$(grep '^study_hash' "$SHF/1-of-2/manifest.txt")" ]
# merge, the manifest naming the FIFO: it is read once
feed "$tmp/s.fifo" "$tmp/basic.yaml"
timeout -s KILL $T $SACCADE merge --out "$tmp/m1" "$SH" 2>"$tmp/m1.err"; rc=$?
wait
check "merge, the manifest's study a FIFO: exit 0 (got $rc: $(cat "$tmp/m1.err"))" [ "$rc" = 0 ]
# merge --study FIFO
feed "$tmp/s.fifo" "$tmp/basic.yaml"
timeout -s KILL $T $SACCADE merge --out "$tmp/m2" --study "$tmp/s.fifo" "$SHF" 2>"$tmp/m2.err"; rc=$?
wait
check "merge --study FIFO: exit 0 (got $rc: $(cat "$tmp/m2.err"))" [ "$rc" = 0 ]
$SACCADE run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet
check "merge --study FIFO: summary.csv of the local run" cmp -s "$tmp/m2/run-basic/summary.csv" "$tmp/local/run-basic/summary.csv"
# a FIFO fed something else: refused as another version of the study file
sed 's/amplitude: \[/amplitude: [2, /' "$tmp/basic.yaml" > "$tmp/other.yaml"
feed "$tmp/s.fifo" "$tmp/other.yaml"
timeout -s KILL $T $SACCADE merge --out "$tmp/m3" --study "$tmp/s.fifo" "$SHF" 2>"$tmp/m3.err"; rc=$?
wait
check "merge --study FIFO of other bytes: refused, exit 2 (got $rc: $(cat "$tmp/m3.err"))" [ "$rc" = 2 ]

# ---- list: a FIFO among the studies is skipped -----------------------------------
mkdir "$tmp/list" && cp $S/run-one.yaml "$tmp/list/" && mkfifo "$tmp/list/blocked.yaml"
out=$(timeout -s KILL $T $SACCADE list "$tmp/list" 2>&1); rc=$?
check "list with a FIFO: exit 0, no hang (got $rc: $out)" [ "$rc" = 0 ]
check "list with a FIFO: the regular study listed, the FIFO not" sh -c "printf '%s\n' '$out' | grep -q '^run-one ' && ! printf '%s\n' '$out' | grep -q blocked"

# ---- report: a FIFO where summary.csv or study.json should be -----------------
cp -R "$tmp/r" "$tmp/rep"
mkdir "$tmp/rep/fifo-study" && mkfifo "$tmp/rep/fifo-study/summary.csv"
mkdir -p "$tmp/rep2/run-one"
cp "$tmp/r/run-one/summary.csv" "$tmp/rep2/run-one/summary.csv"
mkfifo "$tmp/rep2/run-one/study.json"
timeout -s KILL $T $SACCADE report --out "$tmp/rep" >/dev/null 2>"$tmp/rep.err"; rc=$?
check "report with a FIFO summary.csv: exit 0, no hang (got $rc: $(cat "$tmp/rep.err"))" [ "$rc" = 0 ]
check "report: the FIFO's directory is not a study page" [ ! -e "$tmp/rep/fifo-study/report.html" ]
check "report: the real study has its page" [ -s "$tmp/rep/run-one/report.html" ]
timeout -s KILL $T $SACCADE report --out "$tmp/rep2" >/dev/null 2>"$tmp/rep2.err"; rc=$?
check "report with a FIFO study.json: no hang (got $rc: $(cat "$tmp/rep2.err"))" [ "$rc" != 124 ]

echo "cli_fifo: $pass passed, $fail failed"
[ "$fail" = 0 ]
