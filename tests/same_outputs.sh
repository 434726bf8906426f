#!/bin/sh
# tests/same_outputs.sh - a refactor changes no output.
#
#   sh tests/same_outputs.sh REV [SACCADE]
#
# Builds REV (a commit, default the one before the restructure) in a scratch
# worktree, runs every shipped study and the report with that build and with
# SACCADE (default build/saccade), and compares summary.csv, trajectories/,
# figures/ and report.html byte for byte.  The report's provenance cells
# (started, host, commit, wall and CPU time) are the only parts masked: they
# change from run to run by design.  Prints "same_outputs: N passed, N failed".
# Not part of `make test` (it builds a second tree, about a minute); run it
# before landing any change meant to keep the outputs.
set -u
REV=${1:-8f69a0c}
SACCADE=${2:-build/saccade}
top=$(git rev-parse --show-toplevel) || exit 2
cd "$top"
work=$(mktemp -d /tmp/same_outputs.XXXXXX)
trap 'git worktree remove --force "$work/ref" >/dev/null 2>&1; rm -rf "$work"' EXIT
pass=0; fail=0

refbin=${REF_SACCADE:-}
if [ -z "$refbin" ]; then
    git worktree add --detach "$work/ref" "$REV" >/dev/null 2>&1 ||
        { echo "same_outputs: cannot check out $REV"; exit 2; }
    make -C "$work/ref" -s -j2 >"$work/ref-build.log" 2>&1 ||
        { cat "$work/ref-build.log"; echo "same_outputs: build of $REV failed"; exit 2; }
    refbin="$work/ref/build/saccade"
fi

run_all() { # BIN OUT
    for s in studies/*.yaml; do
        "$1" run "$s" --out "$2" -j 2 >/dev/null 2>&1 || echo "run $s failed with $1"
    done
    "$1" report --out "$2" >/dev/null 2>&1 || echo "report failed with $1"
}
run_all "$refbin" "$work/a"
run_all "$SACCADE" "$work/b"

# provenance that differs by design: times, host, commit
mask() { sed -E '/>(git commit|started|host|wall time|CPU time of the runs)<\/th>/d;
                  s/[0-9]{4}-[0-9]{2}-[0-9]{2}[T ][0-9:]+Z?/TIME/g;
                  s/[0-9a-f]{12}(-dirty)?/COMMIT/g' "$1"; }

for d in "$work"/a/*/; do
    name=$(basename "$d")
    for f in $(cd "$d" && find -H summary.csv trajectories figures -type f 2>/dev/null | LC_ALL=C sort); do
        if cmp -s "$d/$f" "$work/b/$name/$f"; then pass=$((pass + 1))
        else fail=$((fail + 1)); echo "differs: $name/$f"; fi
    done
    # a file only the new build wrote is a change too
    for f in $(cd "$work/b/$name" && find -H summary.csv trajectories figures -type f 2>/dev/null); do
        [ -e "$d/$f" ] || { fail=$((fail + 1)); echo "new: $name/$f"; }
    done
done
for r in $(cd "$work/a" && find . -name report.html | LC_ALL=C sort); do
    mask "$work/b/$r" > "$work/b/$r.masked"
    if mask "$work/a/$r" | cmp -s - "$work/b/$r.masked"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1)); echo "differs: $r"
        mask "$work/a/$r" | diff - "$work/b/$r.masked" | head -20
    fi
done
echo "same_outputs: $pass passed, $fail failed"
[ "$fail" = 0 ]
