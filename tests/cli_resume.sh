#!/bin/sh
# tests/cli_resume.sh - the results cache and run --resume: SIGINT
# and kill -9 mid-run then --resume give the outputs of an uninterrupted run,
# byte for byte; a damaged cache record and a truncated trajectory file are
# detected and recomputed; a changed parameter recomputes its jobs (new key);
# outputs that cannot be written (a file where the directory should be, a
# path under /proc, a file size limit) fail with a message naming the path
# and leave what was there.  Tests run as root, where chmod does not stop
# writes: the unwritable cases use those three instead of a read-only
# directory.  Prints "cli_resume: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_resume: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
no_tmp() { [ -z "$(find "$1" -name '*.tmp.*' 2>/dev/null)" ]; }
# same_outputs REF DIR: summary.csv and every trajectory identical, no extra file
same_outputs() {
    cmp -s "$1/summary.csv" "$2/summary.csv" || return 1
    [ -d "$1/trajectories" ] || return 0
    diff -r "$1/trajectories" "$2/trajectories" >/dev/null # the same names, each the same bytes
}
# reused COUNT from the resume line on stderr
reused() { sed -n 's/.*resume: \([0-9]*\) jobs\{0,1\} reused, \([0-9]*\) recomputed, \([0-9]*\) records\{0,1\} rejected.*, \([0-9]*\) not of this study/\1 \2 \3 \4/p' "$1"; }

# ---- the reference: an uninterrupted run -----------------------------------
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/ref" --quiet; rc=$?
check "reference run: exit 0" [ "$rc" = 0 ]
R=$tmp/ref/run-many
recsize=$(( $(wc -c < "$R/.results") / 400 ))
check "reference: .results holds 400 records of one size" [ "$(wc -c < "$R/.results")" = $((recsize * 400)) ]
check "reference: a cache file per trajectory" [ "$(ls "$R/.cache" | wc -l)" = 800 ]

# ---- SIGINT mid-run, then --resume ------------------------------------------
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/int" --quiet 2>/dev/null &
pid=$!
sleep 0.5
kill -INT $pid
wait $pid; rc=$?
check "SIGINT: exit 130 (got $rc)" [ "$rc" = 130 ]
check "SIGINT: no summary.csv" [ ! -e "$tmp/int/run-many/summary.csv" ]
n=$(( $(wc -c < "$tmp/int/run-many/.results") / recsize ))
check "SIGINT: finished jobs recorded ($n)" [ "$n" -gt 0 ]
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/int" --resume 2>"$tmp/int.err"; rc=$?
set -- $(reused "$tmp/int.err")
check "SIGINT + --resume: exit 0 (got $rc)" [ "$rc" = 0 ]
check "SIGINT + --resume: $n recorded jobs reused, the rest recomputed ($*)" [ "${1:-x}" = "$n" ] && [ "$(( $1 + $2 ))" = 400 ] && [ "$3" = 0 ]
check "SIGINT + --resume: outputs identical to the uninterrupted run" same_outputs "$R" "$tmp/int/run-many"
check "SIGINT + --resume: no temporary files" no_tmp "$tmp/int"

# ---- kill -9 of the runner mid-run, then --resume ---------------------------
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/k9" --quiet 2>/dev/null &
pid=$!
sleep 0.5
kill -KILL $pid
wait $pid 2>/dev/null
sleep 0.2
# the workers die with the runner (PR_SET_PDEATHSIG): none may be left
check "kill -9: no worker left behind" [ -z "$(ps -eo args | grep -F "$tmp/k9" | grep -v grep)" ]
check "kill -9: no summary.csv" [ ! -e "$tmp/k9/run-many/summary.csv" ]
# leftovers of a killed runner, as its temporary names look (and an
# earlier build's): a generation its commit never switched to, and a
# bystander file that is none of the engine's and must stay
: > "$tmp/k9/run-many/summary.csv.tmp.99999"
: > "$tmp/k9/run-many/.results.tmp.99999.3"
mkdir -p "$tmp/k9/run-many/.gen-1-99999-0/trajectories" "$tmp/k9/run-many/.gen-1-99999-0/figures"
: > "$tmp/k9/run-many/.gen-1-99999-0/summary.csv"
: > "$tmp/k9/run-many/.gen-1-99999-0/trajectories/001-complete.csv"
: > "$tmp/k9/run-many/.gen-1-99999-0/trajectories/001-complete.csv.tmp.99999.0"
: > "$tmp/k9/run-many/.gen-1-99999-0/figures/fig.png.tmp99999.0"
: > "$tmp/k9/run-many/.cache/0123456789abcdef-complete.csv.tmp.99998"
: > "$tmp/k9/run-many/.cache/0123456789abcdef-complete.csv.tmp.99998.1"
: > "$tmp/k9/run-many/.cache/notes.tmp.txt"
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/k9" --resume 2>"$tmp/k9.err"; rc=$?
set -- $(reused "$tmp/k9.err")
check "kill -9 + --resume: exit 0 (got $rc)" [ "$rc" = 0 ]
check "kill -9 + --resume: some jobs reused ($*)" [ "${1:-0}" -gt 0 ] && [ "$(( $1 + $2 ))" = 400 ]
check "kill -9 + --resume: outputs identical to the uninterrupted run" same_outputs "$R" "$tmp/k9/run-many"
check "kill -9 + --resume: the stale *.tmp.* files are gone" sh -c "[ -z \"\$(find '$tmp/k9' -name '*.tmp*' ! -name notes.tmp.txt)\" ]"
check "kill -9 + --resume: the generation never switched to is gone" [ ! -e "$tmp/k9/run-many/.gen-1-99999-0" ]
check "kill -9 + --resume: a file none of the engine's stays" [ -e "$tmp/k9/run-many/.cache/notes.tmp.txt" ]

# ---- a damaged record and a truncated trajectory: rejected, recomputed -----
cp -a "$R" "$tmp/dmg" 2>/dev/null || cp -R "$R" "$tmp/dmg"
mkdir -p "$tmp/d" && mv "$tmp/dmg" "$tmp/d/run-many"
D=$tmp/d/run-many
# flip a byte in the middle of record 3 (its sim_result), as a disk might
off=$((recsize * 2 + recsize / 2))
b=$(od -An -tu1 -j "$off" -N1 "$D/.results" | tr -d ' ')
printf "$(printf '\\%03o' $(( (b + 1) % 256 )))" | dd of="$D/.results" bs=1 seek="$off" conv=notrunc 2>/dev/null
check "damage: the byte was changed" [ "$(od -An -tu1 -j "$off" -N1 "$D/.results" | tr -d ' ')" != "$b" ]
# cut a trajectory short (the cache's copy and the final file are one inode),
# of another job than record 3's: records come in completion order, so pick
# by key (bytes 32-39 of a record), not by position, or both may hit one job
k3=$(od -An -tx8 -j $((recsize * 2 + 32)) -N8 "$D/.results" | tr -d ' ')
t=$(ls "$D/.cache" | grep -v "^$k3" | sed -n 10p)
head -c 1000 "$D/.cache/$t" > "$tmp/cut" && cat "$tmp/cut" > "$D/.cache/$t"
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/d" --resume 2>"$tmp/d.err"; rc=$?
set -- $(reused "$tmp/d.err")
check "damage + --resume: exit 0 (got $rc)" [ "$rc" = 0 ]
check "damage + --resume: 398 reused, 2 recomputed, 2 rejected ($*)" [ "$*" = "398 2 2 0" ]
check "damage: the rejection is reported even with other output" grep -q 'rejected (damaged)' "$tmp/d.err"
check "damage + --resume: outputs identical to the uninterrupted run" same_outputs "$R" "$D"
$SACCADE run $S/run-many.yaml -j 2 --out "$tmp/d" --resume 2>"$tmp/d2.err"
set -- $(reused "$tmp/d2.err")
check "a second --resume reuses all 400 ($*)" [ "$*" = "400 0 0 0" ]
check "--resume compacts .results to 400 records" [ "$(wc -c < "$D/.results")" = $((recsize * 400)) ]

# ---- a changed parameter: its jobs get new keys and are recomputed ----------
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/chg" --quiet
sed 's/input.amplitude: \[5, 10, 15\]/input.amplitude: [5, 10, 16]/' $S/run-basic.yaml > "$tmp/changed.yaml"
check "the changed study differs" [ "$(cmp -s $S/run-basic.yaml "$tmp/changed.yaml"; echo $?)" = 1 ]
$SACCADE run "$tmp/changed.yaml" -j 2 --out "$tmp/chgref" --quiet
$SACCADE run "$tmp/changed.yaml" -j 2 --out "$tmp/chg" --resume 2>"$tmp/chg.err"; rc=$?
set -- $(reused "$tmp/chg.err")
check "changed parameter + --resume: exit 0" [ "$rc" = 0 ]
check "changed parameter: 4 reused, 2 recomputed, 2 records not of this study ($*)" [ "$*" = "4 2 0 2" ]
check "changed parameter: outputs identical to a fresh run of the changed study" same_outputs "$tmp/chgref/run-basic" "$tmp/chg/run-basic"
# without --resume everything is computed again and the cache replaced
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/chg" --quiet
check "a fresh run replaces the cache (6 records)" [ "$(wc -c < "$tmp/chg/run-basic/.results")" = $(( $(wc -c < "$tmp/chgref/run-basic/.results") )) ]
check "a fresh run keeps only its own cache files (12)" [ "$(ls "$tmp/chg/run-basic/.cache" | wc -l)" = 12 ]

# ---- outputs that cannot be written ------------------------------------------
printf 'keep me\n' > "$tmp/afile"
$SACCADE run $S/run-one.yaml --out "$tmp/afile" --quiet 2>"$tmp/af.err"; rc=$?
check "--out is a file: exit 2 (got $rc)" [ "$rc" = 2 ]
check "--out is a file: one line naming the path" sh -c "[ \$(wc -l < '$tmp/af.err') = 1 ] && grep -q \"'$tmp/afile/run-one'\" '$tmp/af.err'"
check "--out is a file: the file untouched" [ "$(cat "$tmp/afile")" = "keep me" ]
mkdir -p "$tmp/sub" && : > "$tmp/sub/run-one"
$SACCADE run $S/run-one.yaml --out "$tmp/sub" --quiet 2>"$tmp/sf.err"; rc=$?
check "the study's directory is a file: exit 2, path named" sh -c "[ $rc = 2 ] && grep -q 'Not a directory' '$tmp/sf.err'"
$SACCADE run $S/run-one.yaml --out /proc/saccade-no-such-dir --quiet 2>"$tmp/proc.err"; rc=$?
check "unwritable parent (/proc): exit 2, path named" sh -c "[ $rc = 2 ] && grep -q \"cannot create directory '/proc/saccade-no-such-dir\" '$tmp/proc.err'"
# a file size limit (as a full disk): SIGXFSZ is ignored, write fails EFBIG
F=$tmp/full/run-basic
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/full" --quiet
cp "$F/summary.csv" "$tmp/full-summary.csv"
cp "$F/study.json" "$tmp/full-study.json"
( ulimit -f 16; exec $SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/full" --quiet ) 2>"$tmp/fs.err"; rc=$?
check "file size limit: exit 2 (got $rc)" [ "$rc" = 2 ]
check "file size limit: one line saying why, naming the path" sh -c "[ \$(wc -l < '$tmp/fs.err') = 1 ] && grep -q 'File too large' '$tmp/fs.err' && grep -q '$F' '$tmp/fs.err'"
check "file size limit: the previous summary.csv intact" cmp -s "$F/summary.csv" "$tmp/full-summary.csv"
check "file size limit: the previous study.json intact" cmp -s "$F/study.json" "$tmp/full-study.json"
n=0; for f in "$tmp"/chg/run-basic/trajectories/*; do cmp -s "$f" "$F/trajectories/${f##*/}" && n=$((n + 1)); done
check "file size limit: 12 previous trajectories intact ($n)" [ "$n" = 12 ]
check "file size limit: no temporary files" no_tmp "$F"
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/full" --resume 2>/dev/null; rc=$?
check "after the failure, --resume completes (exit $rc)" [ "$rc" = 0 ]
check "after the failure, --resume: outputs as a clean run" same_outputs "$tmp/chg/run-basic" "$F"

# (a commit interrupted at each of its steps: tests/cli_commit.sh)

# ---- a sweep that shrinks: the trajectories of the jobs gone are removed ----
sed 's/input.amplitude: \[5, 10, 15\]/input.amplitude: [5, 10]/' $S/run-basic.yaml > "$tmp/shrunk.yaml"
$SACCADE run "$tmp/shrunk.yaml" -j 2 --out "$tmp/shrref" --quiet
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/shr" --quiet
$SACCADE run "$tmp/shrunk.yaml" -j 2 --out "$tmp/shr" --quiet; rc=$?
check "shrunk sweep: exit 0 (got $rc)" [ "$rc" = 0 ]
check "shrunk sweep: outputs (and no more trajectories) as a fresh run" same_outputs "$tmp/shrref/run-basic" "$tmp/shr/run-basic"
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/shr2" --quiet
$SACCADE run "$tmp/shrunk.yaml" -j 2 --out "$tmp/shr2" --resume --quiet 2>/dev/null; rc=$?
check "shrunk sweep + --resume: outputs as a fresh run (exit $rc)" same_outputs "$tmp/shrref/run-basic" "$tmp/shr2/run-basic"

# ---- records of a run without trajectories, resumed by one with: stale --------
sed 's/trajectories: true/trajectories: false/' $S/run-basic.yaml > "$tmp/notraj.yaml"
$SACCADE run "$tmp/notraj.yaml" -j 2 --out "$tmp/nt" --quiet
$SACCADE run $S/run-basic.yaml -j 2 --out "$tmp/nt" --resume 2>"$tmp/nt.err"; rc=$?
set -- $(reused "$tmp/nt.err")
check "records without the trajectories now wanted: 0 reused, 6 recomputed, 0 damaged, 6 stale ($*)" [ "$*" = "0 6 0 6" ]
check "... and the outputs equal a fresh run (exit $rc)" same_outputs "$tmp/chg/run-basic" "$tmp/nt/run-basic"

echo "cli_resume: $pass passed, $fail failed"
[ "$fail" = 0 ]
