#!/bin/sh
# tests/cli_commit.sh - the commit of a run's outputs and what the engine
# deletes:
#   - kill -9 after each step of the commit (the test-only hook
#     SACCADE_TEST_COMMIT=K kills the committer after its K-th rename), for
#     every K: the output set (summary.csv, study.json, trajectories/,
#     figures/) is entirely the old one or entirely the new one, and the
#     next run cleans up;
#   - SIGTERM at each step (SACCADE_TEST_COMMIT=K:TERM): before the switch
#     exit 143 and the old set; during the switch the new set, exit 0 and a
#     note;
#   - symlinks the engine did not make (trajectories/, .cache/, figures/,
#     summary.csv to a directory of bystander files or a device) and a FIFO
#     at an output name: refused with a message, every bystander intact;
#   - stale temporaries in figures/ removed by exact pattern, a bystander
#     file there kept;
#   - a directory in the flat layout of earlier versions adopted.
# Prints "cli_commit: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_commit: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}

# two versions of one study, with trajectories and a figure: OLD and NEW
# differ in every output file
cat > "$tmp/old.yaml" <<'EOF'
name: commit
title: "commit test"
time: {end: 0.05, dt: 0.0005}
input: {amplitude: 10, pulse_width: 0.01}
sweep:
  grid:
    input.amplitude: [5, 10, 15]
outputs:
  trajectories: true
  figures:
    - {kind: trajectory, name: fig-t, width: 160, height: 120}
EOF
sed 's/end: 0.05/end: 0.06/' "$tmp/old.yaml" > "$tmp/new.yaml"
$SACCADE run "$tmp/old.yaml" -j 2 --out "$tmp/old" --quiet
$SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/new" --quiet
O=$tmp/old/commit N=$tmp/new/commit
check "old and new summaries differ" sh -c "! cmp -s '$O/summary.csv' '$N/summary.csv'"
check "old and new figures differ" sh -c "! cmp -s '$O/figures/fig-t.png' '$N/figures/fig-t.png'"

# is_set DIR REF: DIR's output set is REF's (study.json: its time.end,
# which differs between the two; its timings differ by design)
is_set() {
    cmp -s "$1/summary.csv" "$2/summary.csv" && diff -r "$1/trajectories" "$2/trajectories" >/dev/null &&
        cmp -s "$1/figures/fig-t.png" "$2/figures/fig-t.png" &&
        [ "$(grep -o '"end":[0-9.]*' "$1/study.json" | sort -u)" = "$(grep -o '"end":[0-9.]*' "$2/study.json" | sort -u)" ]
}
gens() { ls -a "$1" | grep -c '^\.gen-'; }

# ---- kill -9 after every step of the commit -------------------------------------
nold=0 nnew=0 k=1
while [ $k -le 40 ]; do
    rm -rf "$tmp/k" && mkdir "$tmp/k" && cp -R "$O" "$tmp/k/commit"
    SACCADE_TEST_COMMIT=$k $SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/k" --quiet 2>/dev/null; rc=$?
    [ "$rc" = 0 ] && break # past the last step: the commit ran whole
    check "kill after step $k: killed by SIGKILL (exit $rc)" [ "$rc" = 137 ]
    if is_set "$tmp/k/commit" "$O"; then nold=$((nold + 1))
    elif is_set "$tmp/k/commit" "$N"; then nnew=$((nnew + 1))
    else no "kill after step $k: the outputs are neither the old set nor the new"; fi
    # the next run finds what the kill left and cleans it
    $SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/k" --resume --quiet 2>/dev/null; rc=$?
    check "kill after step $k, then --resume: exit 0, the new set, one generation" \
        sh -c "[ $rc = 0 ] && [ \$(ls -a '$tmp/k/commit' | grep -c '^\.gen-') = 1 ]"
    is_set "$tmp/k/commit" "$N" || no "kill after step $k, then --resume: not the new set"
    [ -z "$(find "$tmp/k" -name '*.tmp*')" ] || no "kill after step $k, then --resume: temporaries left"
    k=$((k + 1))
done
check "the commit has steps before and after its switch (old $nold, new $nnew, $((k - 1)) steps)" \
    sh -c "[ $nold -ge 2 ] && [ $nnew -ge 2 ] && [ $k -le 40 ]"
check "the uninterrupted commit: the new set, one generation, no temporaries" \
    sh -c "[ \$(ls -a '$tmp/k/commit' | grep -c '^\.gen-') = 1 ] && [ -z \"\$(find '$tmp/k' -name '*.tmp*')\" ]"
is_set "$tmp/k/commit" "$N" || no "the uninterrupted commit: not the new set"
steps=$((k - 1))

# ---- SIGTERM at every step: before the switch 143 and the old set, ---------------
# ---- during it the new set, exit 0 and a note ----------------------------------
nterm=0 nnote=0 k=1
while [ $k -le $steps ]; do
    rm -rf "$tmp/t" && mkdir "$tmp/t" && cp -R "$O" "$tmp/t/commit"
    SACCADE_TEST_COMMIT=$k:TERM $SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/t" --quiet 2>"$tmp/t.err"; rc=$?
    if [ "$rc" = 143 ]; then
        nterm=$((nterm + 1))
        is_set "$tmp/t/commit" "$O" || no "SIGTERM at step $k, exit 143: not the old set"
        grep -q 'not written' "$tmp/t.err" || no "SIGTERM at step $k, exit 143: no message ($(cat "$tmp/t.err"))"
    elif [ "$rc" = 0 ]; then
        nnote=$((nnote + 1))
        is_set "$tmp/t/commit" "$N" || no "SIGTERM at step $k, exit 0: not the new set"
        grep -q 'signal 15 (Terminated) came as the outputs were being switched into place; they are complete' "$tmp/t.err" ||
            no "SIGTERM at step $k, exit 0: no note ($(cat "$tmp/t.err"))"
    else
        no "SIGTERM at step $k: exit $rc"
    fi
    [ "$(gens "$tmp/t/commit")" = 1 ] || no "SIGTERM at step $k: $(gens "$tmp/t/commit") generations left"
    k=$((k + 1))
done
check "SIGTERM: exit 143 before the switch ($nterm steps), 0 with a note after it ($nnote)" \
    sh -c "[ $nterm -ge 2 ] && [ $nnote -ge 2 ]"

# ---- symlinks the engine did not make: refused, bystanders intact -------------------
# a fresh directory of bystander files for each case
new_bystanders() {
    rm -rf "$tmp/by" && mkdir "$tmp/by"
    for f in a.csv 001-complete.csv 0123456789abcdef-complete.csv x.png notes; do echo "$f" > "$tmp/by/$f"; done
}
bystanders() { [ "$(ls "$tmp/by" | wc -l)" = 5 ] && for f in a.csv 001-complete.csv 0123456789abcdef-complete.csv x.png notes; do [ "$(cat "$tmp/by/$f")" = "$f" ] || return 1; done; }
# refused_link WHAT NAME: NAME in a finished run directory made a link to
# the bystanders; run and run --resume refused, exit 2, message naming it
refused_link() {
    rm -rf "$tmp/l" && mkdir "$tmp/l" && cp -R "$O" "$tmp/l/commit"
    rm -rf "$tmp/l/commit/$1" && ln -s "$tmp/by" "$tmp/l/commit/$1"
    for opt in "" --resume; do
        new_bystanders
        $SACCADE run "$tmp/old.yaml" -j 2 --out "$tmp/l" --quiet $opt 2>"$tmp/l.err"; rc=$?
        check "$1 a symlink to a directory, run $opt: exit 2 naming it (got $rc: $(cat "$tmp/l.err"))" \
            sh -c "[ $rc = 2 ] && grep -q \"'$tmp/l/commit/$1' is a symlink\" '$tmp/l.err'"
        check "$1 a symlink, run $opt: every bystander file intact" bystanders
    done
}
refused_link trajectories
refused_link .cache
refused_link figures
refused_link summary.csv
# a link to a device, and a FIFO, where summary.csv goes
rm -rf "$tmp/l" && mkdir "$tmp/l" && cp -R "$O" "$tmp/l/commit"
rm "$tmp/l/commit/summary.csv" && mknod "$tmp/dev" c 1 3 && ln -s "$tmp/dev" "$tmp/l/commit/summary.csv"
$SACCADE run "$tmp/old.yaml" --out "$tmp/l" --quiet 2>"$tmp/l.err"; rc=$?
check "summary.csv a symlink to a device: exit 2, the link and the device stay" \
    sh -c "[ $rc = 2 ] && [ -L '$tmp/l/commit/summary.csv' ] && [ -c '$tmp/dev' ]"
rm "$tmp/l/commit/summary.csv" && mkfifo "$tmp/l/commit/summary.csv"
timeout -s KILL 30 $SACCADE run "$tmp/old.yaml" --out "$tmp/l" --quiet 2>"$tmp/l.err"; rc=$?
check "summary.csv a FIFO: exit 2 naming it, no hang (got $rc: $(cat "$tmp/l.err"))" \
    sh -c "[ $rc = 2 ] && grep -q 'is a FIFO' '$tmp/l.err' && [ -p '$tmp/l/commit/summary.csv' ]"

# ---- stale temporaries in figures/: removed by exact pattern ------------------------
rm -rf "$tmp/f" && mkdir "$tmp/f" && cp -R "$O" "$tmp/f/commit"
F=$tmp/f/commit/figures
: > "$F/x.png.tmp.123.0"; : > "$F/y.png.tmp123.4"; : > "$F/z.csv.tmp.77"
echo mine > "$F/keep.txt"; echo mine > "$F/keep.tmp.txt"
$SACCADE run "$tmp/old.yaml" -j 2 --out "$tmp/f" --quiet; rc=$?
check "stale figure temporaries: exit 0" [ "$rc" = 0 ]
check "stale figure temporaries: gone everywhere" [ -z "$(find "$tmp/f" -name '*.png.tmp*' -o -name '*.csv.tmp*')" ]
check "a bystander file in figures/ stays where it was" sh -c "[ \"\$(cat '$F/keep.txt')\" = mine ] && [ \"\$(cat '$F/keep.tmp.txt')\" = mine ]"
check "the figure drawn again" cmp -s "$F/fig-t.png" "$O/figures/fig-t.png"

# ---- the flat layout of earlier versions: adopted on the first run ----------------
rm -rf "$tmp/a" && mkdir -p "$tmp/a/commit/figures"
cp "$O/summary.csv" "$O/study.json" "$tmp/a/commit/" && cp -RL "$O/trajectories" "$tmp/a/commit/trajectories"
cp "$O/figures/fig-t.png" "$tmp/a/commit/figures/" && echo mine > "$tmp/a/commit/figures/notes.txt"
$SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/a" --quiet; rc=$?
check "flat layout: exit 0, the new set" sh -c "[ $rc = 0 ]" && { is_set "$tmp/a/commit" "$N" || no "flat layout: not the new set"; }
check "flat layout: the names are links now, one generation" \
    sh -c "[ -L '$tmp/a/commit/summary.csv' ] && [ -L '$tmp/a/commit/trajectories' ] && [ \$(ls -a '$tmp/a/commit' | grep -c '^\.gen-') = 1 ]"
check "flat layout: a bystander file in figures/ kept" [ "$(cat "$tmp/a/commit/figures/notes.txt")" = mine ]
# killed half way through the adoption (after its first exchanges)
rm -rf "$tmp/a" && mkdir -p "$tmp/a/commit/figures"
cp "$O/summary.csv" "$O/study.json" "$tmp/a/commit/" && cp -RL "$O/trajectories" "$tmp/a/commit/trajectories"
cp "$O/figures/fig-t.png" "$tmp/a/commit/figures/"
SACCADE_TEST_COMMIT=6 $SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/a" --quiet 2>/dev/null; rc=$?
check "flat layout, killed in the adoption: exit 137, the old set" sh -c "[ $rc = 137 ]" && { is_set "$tmp/a/commit" "$O" || no "flat layout, killed: not the old set"; }
$SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/a" --quiet; rc=$?
check "flat layout, killed, run again: exit 0, one generation" sh -c "[ $rc = 0 ] && [ \$(ls -a '$tmp/a/commit' | grep -c '^\.gen-') = 1 ]"
is_set "$tmp/a/commit" "$N" || no "flat layout, killed, run again: not the new set"

# ---- a link replaced by a file (sed -i, an editor) or a directory (cp -L) -------------
rm -rf "$tmp/e" && mkdir "$tmp/e" && cp -R "$O" "$tmp/e/commit"
sed -i 's/^001,/001,/' "$tmp/e/commit/summary.csv"
rm "$tmp/e/commit/trajectories" && cp -RL "$O/trajectories" "$tmp/e/commit/trajectories"
check "summary.csv edited in place is a file now, trajectories a directory" \
    sh -c "[ -f '$tmp/e/commit/summary.csv' ] && [ ! -L '$tmp/e/commit/summary.csv' ] && [ ! -L '$tmp/e/commit/trajectories' ]"
$SACCADE run "$tmp/new.yaml" -j 2 --out "$tmp/e" --quiet 2>"$tmp/e.err"; rc=$?
check "then run: exit 0 (got $rc: $(cat "$tmp/e.err")), the links back, one generation" \
    sh -c "[ $rc = 0 ] && [ -L '$tmp/e/commit/summary.csv' ] && [ -L '$tmp/e/commit/trajectories' ] && [ \$(ls -a '$tmp/e/commit' | grep -c '^\.gen-') = 1 ]"
is_set "$tmp/e/commit" "$N" || no "a link replaced by a file, then run: not the new set"

# an animation's NAME.webp and NAME-frames/NNN.png are the engine's: the
# previous output set is removed whole after the switch (it stayed, 5.5 MB a
# run for the eye3d study, when they were taken for a user's files)
cat > "$tmp/anim.yaml" <<'EOF2'
name: anim
title: an animation
outputs:
  figures:
    - {kind: eye3d-animation, name: anim3d, frames: 2, width: 160, height: 120, t_max: 0.05, strip: true}
EOF2
for i in 1 2 3; do $SACCADE run "$tmp/anim.yaml" --out "$tmp/an" --quiet 2>"$tmp/an.err" || no "animation run $i: $(cat "$tmp/an.err")"; done
check "three runs of an animation study leave one output set" \
    sh -c "[ \$(ls -a '$tmp/an/anim' | grep -c '^\.gen-') = 1 ]"
check "the animation and its strip are in it" \
    sh -c "[ -s '$tmp/an/anim/figures/anim3d.webp' ] && [ -s '$tmp/an/anim/figures/anim3d-frames/001.png' ]"

echo "cli_commit: $pass passed, $fail failed"
[ "$fail" = 0 ]
