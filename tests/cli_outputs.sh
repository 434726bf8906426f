#!/bin/sh
# tests/cli_outputs.sh - simulate --trajectory to what is not a regular
# file: a character device (one made here, and /dev/null), a symlink to
# one, a FIFO, "-" (standard output): written directly, the device, link
# or FIFO still what it was; a regular file and a symlink to one are
# replaced whole (temporary, rename).  Under a file size limit (ulimit -f)
# simulate --trajectory fails with a message, exit 2, and leaves no file or
# temporary, as run does (cli_resume.sh).
# Prints "cli_outputs: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_outputs: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
sim() { $SACCADE simulate --model reduced --t-end 0.05 --dt 0.001 "$@"; }
hdr=model,t,theta,dtheta,lm1,dlm1,lm2,dlm2,Ft1,Ft2,a1,a2,n1,n2,Fact1,Fact2,Fpe1,Fpe2
no_tmp() { [ -z "$(find "$1" -name '*.tmp*')" ]; }

# ---- a device: written through, never replaced -----------------------------------
if mknod "$tmp/null" c 1 3 2>/dev/null; then
    sim --trajectory "$tmp/null" >/dev/null; rc=$?
    check "--trajectory DEVICE: exit 0 (got $rc)" [ "$rc" = 0 ]
    check "--trajectory DEVICE: still a character device" [ -c "$tmp/null" ]
    ln -s "$tmp/null" "$tmp/link"
    sim --trajectory "$tmp/link" >/dev/null; rc=$?
    check "--trajectory LINK-TO-DEVICE: exit 0, the link and the device stay" \
        sh -c "[ $rc = 0 ] && [ -L '$tmp/link' ] && [ -c '$tmp/null' ]"
fi
sim --trajectory /dev/null >/dev/null; rc=$?
check "--trajectory /dev/null: exit 0, /dev/null still a character device" sh -c "[ $rc = 0 ] && [ -c /dev/null ]"
check "no temporary beside a device" no_tmp "$tmp"

# ---- "-": standard output ---------------------------------------------------------
sim --trajectory - > "$tmp/both.csv"; rc=$?
check "--trajectory -: exit 0 (got $rc)" [ "$rc" = 0 ]
check "--trajectory -: the trajectory on standard output" grep -qx "$hdr" "$tmp/both.csv"
check "--trajectory -: no file named '-'" [ ! -e ./- ] && [ ! -e "$tmp/-" ]

# ---- a FIFO: written through ----------------------------------------------------
mkfifo "$tmp/fifo"
timeout -s KILL 30 cat "$tmp/fifo" > "$tmp/from-fifo" &
cpid=$!
timeout -s KILL 30 $SACCADE simulate --model reduced --t-end 0.05 --dt 0.001 --trajectory "$tmp/fifo" >/dev/null; rc=$?
wait $cpid
check "--trajectory FIFO: exit 0 (got $rc)" [ "$rc" = 0 ]
check "--trajectory FIFO: still a FIFO" [ -p "$tmp/fifo" ]
check "--trajectory FIFO: the reader got the trajectory (header + 51 rows)" \
    sh -c "[ \"\$(head -1 '$tmp/from-fifo')\" = '$hdr' ] && [ \$(wc -l < '$tmp/from-fifo') = 52 ]"

# ---- a regular file, and a symlink to one: replaced whole -------------------------
echo old > "$tmp/t.csv"
sim --trajectory "$tmp/t.csv" >/dev/null
check "--trajectory FILE: replaced by the trajectory" sh -c "[ \$(wc -l < '$tmp/t.csv') = 52 ]"
echo keep > "$tmp/target.csv" && ln -s "$tmp/target.csv" "$tmp/tlink.csv"
sim --trajectory "$tmp/tlink.csv" >/dev/null
check "--trajectory LINK-TO-FILE: the name now the file, the link's target untouched" \
    sh -c "[ ! -L '$tmp/tlink.csv' ] && [ \$(wc -l < '$tmp/tlink.csv') = 52 ] && [ \"\$(cat '$tmp/target.csv')\" = keep ]"
check "no temporary left" no_tmp "$tmp"

# ---- a file size limit: a message and exit 2, not death by SIGXFSZ ----------------
mkdir "$tmp/lim"
( ulimit -f 1; exec $SACCADE simulate --trajectory "$tmp/lim/t.csv" ) >/dev/null 2>"$tmp/lim.err"; rc=$?
check "ulimit -f: exit 2, not 153 (SIGXFSZ) (got $rc)" [ "$rc" = 2 ]
check "ulimit -f: a message naming the file and the cause" \
    grep -q "^saccade: --trajectory: write to '$tmp/lim/t.csv' failed: File too large" "$tmp/lim.err"
check "ulimit -f: no file and no temporary left" [ -z "$(ls "$tmp/lim")" ]
echo old > "$tmp/lim/t.csv"
( ulimit -f 1; exec $SACCADE simulate --trajectory "$tmp/lim/t.csv" ) >/dev/null 2>/dev/null
check "ulimit -f: a file already there keeps its old content" sh -c "[ \"\$(cat '$tmp/lim/t.csv')\" = old ] && [ \$(ls '$tmp/lim' | wc -l) = 1 ]"

# a file of the user's at a name only fit studies write (models.csv beside a
# sweep's outputs) is the user's: neither adopted nor removed by the next run
printf 'name: own\ntitle: t\nmodels: [complete]\n' >"$tmp/own.yaml"
$SACCADE run "$tmp/own.yaml" --out "$tmp/own" --quiet
echo notes >"$tmp/own/own/models.csv"
$SACCADE run "$tmp/own.yaml" --out "$tmp/own" --quiet; rc=$?
check "a sweep beside the user's models.csv: exit 0 (got $rc)" [ "$rc" = 0 ]
check "... the user's models.csv kept, a regular file" sh -c "[ -f '$tmp/own/own/models.csv' ] && [ ! -L '$tmp/own/own/models.csv' ] && [ \"\$(cat '$tmp/own/own/models.csv')\" = notes ]"
rm -rf "$tmp/own2"; mkdir -p "$tmp/own2/own"; echo notes >"$tmp/own2/own/fits.csv"
$SACCADE run "$tmp/own.yaml" --out "$tmp/own2" --quiet; rc=$?
check "a first sweep beside the user's fits.csv: exit 0, not taken for an earlier layout (got $rc)" sh -c "[ $rc = 0 ] && [ \"\$(cat '$tmp/own2/own/fits.csv')\" = notes ] && [ -L '$tmp/own2/own/summary.csv' ]"

echo "cli_outputs: $pass passed, $fail failed"
[ "$fail" = 0 ]
