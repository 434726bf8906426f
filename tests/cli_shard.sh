#!/bin/sh
# tests/cli_shard.sh - run --shard I/N and merge (without MPI):
# shards 1..3 merged equal the local run (summary.csv and every trajectory
# byte for byte); Slurm's array variables pick the shard (ids from 1 and
# from 0); merge refuses, naming them, shards of another study, of another
# version of the study file, of another engine version, of another split,
# a duplicate, a missing shard and a damaged result, each with exit 2; a
# study path with a newline (escaped in the manifest) and a merge from
# another working directory (the manifest's absolute path) merge.
# Prints "cli_shard: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_shard: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
same_outputs() {
    cmp -s "$1/summary.csv" "$2/summary.csv" || return 1
    [ -d "$1/trajectories" ] || return 0
    diff -r "$1/trajectories" "$2/trajectories" >/dev/null
}
# refused DESCRIPTION PATTERN merge-args...: exit 2 and the message matches
refused() {
    d=$1; pat=$2; shift 2
    $SACCADE merge "$@" 2>"$tmp/m.err"; rc=$?
    if [ "$rc" = 2 ] && grep -q -- "$pat" "$tmp/m.err"; then ok; else no "$d (exit $rc: $(cat "$tmp/m.err"))"; fi
}

# ---- the local run and three shards ------------------------------------------
cp $S/run-basic.yaml "$tmp/basic.yaml"
$SACCADE run "$tmp/basic.yaml" -j 2 --out "$tmp/local" --quiet
L=$tmp/local/run-basic
for i in 1 2 3; do
    $SACCADE run "$tmp/basic.yaml" -j 2 --shard $i/3 --out "$tmp/sh" --quiet; rc=$?
    check "shard $i/3: exit 0" [ "$rc" = 0 ]
done
SH=$tmp/sh/run-basic/shards
check "shard dirs 1-of-3 2-of-3 3-of-3" [ "$(ls "$SH" | tr '\n' ' ')" = "1-of-3 2-of-3 3-of-3 " ]
check "shard 1 has jobs 001 and 004 (i mod 3 == 0)" [ "$(grep '^job' "$SH/1-of-3/manifest.txt" | cut -d' ' -f3 | tr '\n' ' ')" = "001 004 " ]
check "shard 2's summary.csv: header + its 2 jobs x 2 models" [ "$(wc -l < "$SH/2-of-3/summary.csv")" = 5 ]
check "shard 3's trajectories: 003 and 006" [ "$(ls "$SH/3-of-3/trajectories" | tr '\n' ' ')" = "003-complete.csv 003-reduced.csv 006-complete.csv 006-reduced.csv " ]
check "manifest names study, file hash, engine, split" sh -c "grep -q '^study run-basic$' '$SH/1-of-3/manifest.txt' && grep -q '^study_hash [0-9a-f]\{16\}$' '$SH/1-of-3/manifest.txt' && grep -q '^engine ' '$SH/1-of-3/manifest.txt' && grep -q '^shard 1 3$' '$SH/1-of-3/manifest.txt'"
check "nothing written outside shards/" [ "$(ls "$tmp/sh/run-basic")" = "shards" ]

$SACCADE merge --out "$tmp/merged" "$SH/3-of-3" "$SH/1-of-3" "$SH/2-of-3" 2>"$tmp/merge.err"; rc=$?
check "merge: exit 0 (got $rc: $(cat "$tmp/merge.err"))" [ "$rc" = 0 ]
check "merge: summary.csv and all 12 trajectories identical to the local run" same_outputs "$L" "$tmp/merged/run-basic"
check "merge: 12 trajectories" [ "$(ls "$tmp/merged/run-basic/trajectories" | wc -l)" = 12 ]
if command -v python3 >/dev/null 2>&1; then
    check "merge: study.json equivalent (wall and CPU times, workers, host aside)" python3 -c '
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
drop = ("started", "host", "workers", "wall_seconds", "reused")
for d in (a, b):
    for k in drop: d.pop(k, None)
    for j in d["jobs"]:
        j.pop("wall_seconds", None)
        for m in j["models"].values():
            m.pop("cpu_seconds", None)
assert a == b, "differ"
' "$L/study.json" "$tmp/merged/run-basic/study.json"
fi
# a directory of shards stands for all of them
$SACCADE merge --out "$tmp/merged2" "$SH" --quiet 2>/dev/null; rc=$?
check "merge of the shards/ directory: exit 0, identical" sh -c "[ $rc = 0 ]" && check "merge of shards/: outputs identical" same_outputs "$L" "$tmp/merged2/run-basic"
# a merged directory resumes like a local run
$SACCADE run "$tmp/basic.yaml" --out "$tmp/merged" --resume 2>"$tmp/mr.err"
check "the merged directory resumes with every job reused" grep -q 'resume: 6 jobs reused, 0 recomputed' "$tmp/mr.err"

# ---- a shard with a crashed job merges into the local run's failed row -------
SACCADE_TEST_FAULT=2:2 $SACCADE run "$tmp/basic.yaml" -j 2 --out "$tmp/flocal" --quiet 2>/dev/null; rc=$?
check "local run with job 002 crashing: exit 1 (got $rc)" [ "$rc" = 1 ]
for i in 1 2; do
    SACCADE_TEST_FAULT=2:2 $SACCADE run "$tmp/basic.yaml" -j 2 --shard $i/2 --out "$tmp/fsh" --quiet 2>/dev/null
done
$SACCADE merge --out "$tmp/fmerged" "$tmp/fsh/run-basic/shards" 2>"$tmp/fm.err"; rc=$?
check "merge of a shard with a crashed job: exit 1, the failed row (got $rc: $(cat "$tmp/fm.err"))" [ "$rc" = 1 ]
check "merge with a crashed job: outputs identical to the local run" same_outputs "$tmp/flocal/run-basic" "$tmp/fmerged/run-basic"
# a timeout as well (a hang, killed after --job-timeout)
SACCADE_TEST_FAULT=3:3 $SACCADE run "$tmp/basic.yaml" -j 2 --job-timeout 0.5 --out "$tmp/tlocal" --quiet 2>/dev/null
SACCADE_TEST_FAULT=3:3 $SACCADE run "$tmp/basic.yaml" -j 2 --job-timeout 0.5 --shard 1/2 --out "$tmp/tsh" --quiet 2>/dev/null
$SACCADE merge --out "$tmp/tmerged" "$tmp/tsh/run-basic/shards/1-of-2" "$tmp/fsh/run-basic/shards/2-of-2" 2>/dev/null
check "merge with a timed-out job: summary.csv has the timeout row" grep -q '^003,.*,timeout,' "$tmp/tmerged/run-basic/summary.csv"
# --resume still runs a crashed job again
$SACCADE run "$tmp/basic.yaml" -j 2 --shard 2/2 --out "$tmp/fsh" --resume 2>"$tmp/fr.err"; rc=$?
check "--resume of the shard recomputes the crashed job (exit $rc: $(cat "$tmp/fr.err"))" sh -c "[ $rc = 0 ] && grep -q 'resume: 2 jobs reused, 1 recomputed, 0 records rejected' '$tmp/fr.err'"

# ---- Slurm job arrays ---------------------------------------------------------
for id in 1 2 3; do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 \
        $SACCADE run "$tmp/basic.yaml" --out "$tmp/slurm1" --quiet
done
check "Slurm --array=1-3: shards 1..3 of 3" [ "$(ls "$tmp/slurm1/run-basic/shards" | tr '\n' ' ')" = "1-of-3 2-of-3 3-of-3 " ]
check "Slurm shard 2 = --shard 2/3" cmp -s "$tmp/slurm1/run-basic/shards/2-of-3/summary.csv" "$SH/2-of-3/summary.csv"
for id in 0 1 2; do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=3 \
        $SACCADE run "$tmp/basic.yaml" --out "$tmp/slurm0" --quiet
done
check "Slurm --array=0-2: task 0 is shard 1" cmp -s "$tmp/slurm0/run-basic/shards/1-of-3/summary.csv" "$SH/1-of-3/summary.csv"
$SACCADE merge --out "$tmp/slurm-merged" "$tmp/slurm0/run-basic/shards" --quiet; rc=$?
check "Slurm shards merged: identical to the local run" sh -c "[ $rc = 0 ]" && check "Slurm merge outputs" same_outputs "$L" "$tmp/slurm-merged/run-basic"
SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3 $SACCADE run "$tmp/basic.yaml" --shard 1/2 --out "$tmp/slx" --quiet
check "--shard wins over the Slurm variables" [ -d "$tmp/slx/run-basic/shards/1-of-2" ]
SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3 $SACCADE run "$tmp/basic.yaml" --no-shard --out "$tmp/sly" --quiet
check "--no-shard runs the whole study in an array task" cmp -s "$tmp/sly/run-basic/summary.csv" "$L/summary.csv"
SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 $SACCADE run "$tmp/basic.yaml" --out "$tmp/slz" --quiet 2>"$tmp/slz.err"; rc=$?
check "a task id outside the array: exit 2, says why, nothing created" sh -c "[ $rc = 2 ] && grep -q 'does not map to a shard' '$tmp/slz.err' && [ ! -e '$tmp/slz' ]"
$SACCADE run "$tmp/basic.yaml" --shard 4/3 --out "$tmp/bad" 2>/dev/null; rc=$?
check "--shard 4/3: exit 2" [ "$rc" = 2 ]

# ---- refusals ------------------------------------------------------------------
refused "a missing shard is named" "missing shard 2 of 3" --out "$tmp/r" "$SH/1-of-3" "$SH/3-of-3"
refused "a duplicate shard is named" "shard 1 of 3 given twice" --out "$tmp/r" "$SH/1-of-3" "$SH/2-of-3" "$SH/3-of-3" "$tmp/slurm1/run-basic/shards/1-of-3"
$SACCADE run "$tmp/basic.yaml" --shard 1/2 --out "$tmp/two" --quiet
refused "shards of two splits overlap" "different splits" --out "$tmp/r" "$SH/1-of-3" "$SH/2-of-3" "$SH/3-of-3" "$tmp/two/run-basic/shards/1-of-2"
$SACCADE run $S/run-one.yaml --shard 1/3 --out "$tmp/other" --quiet
refused "a shard of another study" "different studies" --out "$tmp/r" "$SH/1-of-3" "$SH/2-of-3" "$tmp/other/run-one/shards/1-of-3"
# another version of the study file: a comment changes the bytes, not the jobs
cp "$tmp/basic.yaml" "$tmp/basic2.yaml" && echo "# edited" >> "$tmp/basic2.yaml"
$SACCADE run "$tmp/basic2.yaml" --shard 2/3 --out "$tmp/v2" --quiet
refused "a shard of another version of the study file" "different versions of the study file" --out "$tmp/r" "$SH/1-of-3" "$tmp/v2/run-basic/shards/2-of-3" "$SH/3-of-3"
# the study file changed after the shards ran
cp -R "$SH" "$tmp/moved" && cp "$tmp/basic.yaml" "$tmp/keep.yaml" && echo "# later" >> "$tmp/basic.yaml"
refused "the study file changed since" "has changed since the shards were run" --out "$tmp/r" "$tmp/moved"
$SACCADE merge --out "$tmp/r2" --study "$tmp/keep.yaml" "$tmp/moved" --quiet; rc=$?
check "--study gives the file the shards ran with: merged" sh -c "[ $rc = 0 ]" && check "--study merge outputs" same_outputs "$L" "$tmp/r2/run-basic"
cp "$tmp/keep.yaml" "$tmp/basic.yaml"
# another engine version (as a shard copied from an older install would say)
cp -R "$SH" "$tmp/eng" && sed -i 's/^engine .*/engine 0.0.1-old/' "$tmp/eng/2-of-3/manifest.txt"
refused "a shard of another engine version" "run by engine version 0.0.1-old" --out "$tmp/r" "$tmp/eng"
# a damaged result inside a shard: refused, the job named, nothing recomputed
cp -R "$SH" "$tmp/dmg"
printf 'X' | dd of="$tmp/dmg/2-of-3/.results" bs=1 seek=100 conv=notrunc 2>/dev/null
refused "a damaged result in a shard names the job" "without a valid result in the shards (00[25])" --out "$tmp/r" "$tmp/dmg"
cp -R "$SH" "$tmp/cut" && : > "$tmp/cut/3-of-3/trajectories/006-reduced.csv"
refused "a truncated trajectory in a shard names the job" "(006)" --out "$tmp/r" "$tmp/cut"
refused "not a shard directory" "not a shard directory" --out "$tmp/r" "$tmp/local"
check "no refused merge wrote summary.csv" [ ! -e "$tmp/r/run-basic/summary.csv" ]
# ---- a study path with a newline: escaped in the manifest, merged --------------
nl="$tmp/new
line"
mkdir "$nl" && cp "$tmp/basic.yaml" "$nl/s.yaml"
for i in 1 2; do $SACCADE run "$nl/s.yaml" -j 2 --shard $i/2 --out "$tmp/nl" --quiet; done
check "a path with a newline: the manifest keeps it on one escaped line" \
    sh -c "grep -qx 'study_file $tmp/new\\\\nline/s.yaml' '$tmp/nl/run-basic/shards/1-of-2/manifest.txt'"
$SACCADE merge --out "$tmp/nlm" "$tmp/nl/run-basic/shards" 2>"$tmp/nlm.err"; rc=$?
check "a path with a newline: merged (exit $rc: $(cat "$tmp/nlm.err"))" [ "$rc" = 0 ]
check "a path with a newline: outputs of the local run" same_outputs "$L" "$tmp/nlm/run-basic"
$SACCADE merge --out "$tmp/nlm2" --study "$nl/s.yaml" "$tmp/nl/run-basic/shards" --quiet; rc=$?
check "a path with a newline and --study: merged (exit $rc)" [ "$rc" = 0 ]

# ---- merge from another working directory: the absolute path is kept -----------
mkdir "$tmp/w" && cp "$tmp/basic.yaml" "$tmp/w/s.yaml"
top=$(pwd)
SAC=$(cd "$(dirname "$SACCADE")" && pwd)/$(basename "$SACCADE")
(cd "$tmp/w" && for i in 1 2; do "$SAC" run s.yaml -j 2 --shard $i/2 --out o --quiet; done)
check "the manifest keeps the path as given and its absolute form" \
    sh -c "grep -qx 'study_file s.yaml' '$tmp/w/o/run-basic/shards/1-of-2/manifest.txt' && grep -qx 'study_abs $tmp/w/s.yaml' '$tmp/w/o/run-basic/shards/1-of-2/manifest.txt'"
(cd / && "$SAC" merge --out "$tmp/wm" "$tmp/w/o/run-basic/shards" 2>"$tmp/wm.err"); rc=$?
check "merge from another directory: exit 0 (got $rc: $(cat "$tmp/wm.err"))" [ "$rc" = 0 ]
check "merge from another directory: outputs of the local run" same_outputs "$L" "$tmp/wm/run-basic"
# the study gone: the message names the manifest, both paths and --study
mv "$tmp/w/s.yaml" "$tmp/w/gone.yaml"
(cd / && "$SAC" merge --out "$tmp/wm2" "$tmp/w/o/run-basic/shards" 2>"$tmp/wm2.err"); rc=$?
check "the study file gone: exit 2, naming the manifest, the paths and --study ($(cat "$tmp/wm2.err"))" \
    sh -c "[ $rc = 2 ] && grep -q \"s.yaml: cannot read: No such file or directory (the study file named by '$tmp/w/o/run-basic/shards/1-of-2/manifest.txt', also as '$tmp/w/s.yaml'): give it with --study FILE\" '$tmp/wm2.err'"
"$SAC" merge --out "$tmp/wm3" --study "$tmp/w/nope.yaml" "$tmp/w/o/run-basic/shards" 2>"$tmp/wm3.err"; rc=$?
check "--study that cannot be read: exit 2, named as --study" \
    sh -c "[ $rc = 2 ] && grep -q \"^saccade: merge: --study: $tmp/w/nope.yaml: cannot read\" '$tmp/wm3.err'"
# a manifest of an earlier build (version 1: no study_abs, paths as given)
mv "$tmp/w/gone.yaml" "$tmp/w/s.yaml"
cp -RL "$tmp/w/o/run-basic/shards" "$tmp/w/v1"
for d in "$tmp"/w/v1/*; do
    sed -i -e 's/^saccade-shard 2$/saccade-shard 1/' -e '/^study_abs /d' "$d/manifest.txt"
done
(cd "$tmp/w" && "$SAC" merge --out "$tmp/wm4" v1 2>"$tmp/wm4.err"); rc=$?
check "a version 1 manifest is read as before: merged from the run's directory (exit $rc: $(cat "$tmp/wm4.err"))" [ "$rc" = 0 ]
cd "$top"

# a study with figures: a shard draws none (its part of the runs would give
# partial or failing figures: "no run selected"), merge draws them from all
# the runs, the same bytes as a local run
$SACCADE run studies/saccades.yaml --out "$tmp/fl" --quiet
for i in 1 2; do
    $SACCADE run studies/saccades.yaml --shard $i/2 --out "$tmp/fs" --quiet 2>"$tmp/fs.err"; rc=$?
    check "a shard of a study with figures runs (exit $rc: $(cat "$tmp/fs.err"))" [ "$rc" = 0 ]
    check "shard $i drew no figures" sh -c "! ls '$tmp/fs/saccades/shards/$i-of-2/figures/'*.png 2>/dev/null | grep -q ."
done
$SACCADE merge --out "$tmp/fs" "$tmp"/fs/saccades/shards/* --quiet 2>"$tmp/fs.err"; rc=$?
check "merge of the shards draws the figures (exit $rc)" [ "$rc" = 0 ]
same=0; for f in "$tmp"/fl/saccades/figures/*.png; do
    cmp -s "$f" "$tmp/fs/saccades/figures/$(basename "$f")" || same=1; done
check "merged figures identical to a local run's" [ "$same" = 0 ]

$SACCADE merge --help > "$tmp/help"; rc=$?
check "merge --help: exit 0 and usage" sh -c "[ $rc = 0 ] && grep -q '^usage: saccade merge' '$tmp/help'"

echo "cli_shard: $pass passed, $fail failed"
[ "$fail" = 0 ]
