#!/bin/sh
# tests/same_outputs.sh - a refactor changes no output.
#
#   sh tests/same_outputs.sh REV [SACCADE]
#
# Builds REV (a commit, default the one before the restructure) in a scratch
# worktree, runs every shipped study and the report with that build and with
# SACCADE (default build/saccade), and compares summary.csv, a fit study's
# fits.csv, models.csv and shared.csv, trajectories/,
# figures/ and report.html byte for byte.  The report's provenance cells
# (started, host, commit, wall and CPU time) are the only parts masked: they
# change from run to run by design.  PNGs are compared chunk by chunk, after
# dropping their "Renderer" tEXt chunk (the GL backend, issue 15: builds
# before it have none, and it names the backend, not the figure): every
# other chunk but IDAT byte for byte, in order, and the IDAT data
# concatenated and DEcompressed (python3 zlib), i.e. the filtered rows, so
# the pixels must match exactly while the compressed bytes may differ (the
# sliced encoder of render/png.h writes other ones than libpng).  A study REV
# cannot run (a figure kind added since) is skipped with both builds and
# named; the report of the new build then lists it too and differs.  Prints "same_outputs: N passed, N failed".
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

case $refbin in /*) ;; *) refbin=$top/$refbin ;; esac
case $SACCADE in /*) ;; *) SACCADE=$top/$SACCADE ;; esac
# REV's build runs REV's study files (a newer one may carry keys its parser
# rejects, such as notes:), as studies/NAME.yaml from a directory of their
# own so that the report's "study file" row reads the same; this build runs
# the studies of the same names from the tree (a study REV did not have is
# not compared)
mkdir -p "$work/rev/studies"
names=""
for s in $(git ls-tree --name-only "$REV" studies/ | grep '\.yaml$'); do
    git show "$REV:$s" > "$work/rev/$s" || exit 2
    names="$names $s"
done
# REV's data beside its studies: a fit study reads ../tests/data/... from there
if git ls-tree -d --name-only "$REV" tests/data | grep -q .; then
    git archive "$REV" tests/data | tar -x -C "$work/rev" || exit 2
fi
run_all() { # BIN OUT DIR
    for s in $names; do
        [ -e "$3/$s" ] || { echo "same_outputs: $s is gone from $3"; continue; }
        (cd "$3" && "$1" run "$s" --out "$2" -j 2) >/dev/null 2>&1 || echo "run $s failed with $1"
    done
    "$1" report --out "$2" >/dev/null 2>&1 || echo "report failed with $1"
}

# A PNG as compared: its chunks in order without the Renderer tEXt chunk,
# each non-IDAT chunk whole (length, type, data, CRC), the run of IDAT
# chunks replaced by the data they inflate to (zlib checks the adler32).
png_norm() { # IN OUT
    python3 - "$1" "$2" <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read()
out, i, idat, at = [d[:8]], 8, [], None
while i + 8 <= len(d):
    n, = struct.unpack('>I', d[i:i + 4])
    typ, body = d[i + 4:i + 8], d[i + 8:i + 8 + n]
    if typ == b'IDAT':
        if at is None:
            at = len(out)
            out.append(b'')
        idat.append(body)
    elif not (typ == b'tEXt' and body.split(b'\0', 1)[0] == b'Renderer'):
        out.append(d[i:i + 12 + n])
    i += 12 + n
if at is not None:
    raw = zlib.decompress(b''.join(idat))
    out[at] = b'IDAT inflated ' + str(len(raw)).encode() + b'\n' + raw
open(sys.argv[2], 'wb').write(b''.join(out))
PY
}
same_file() { # A B
    case $1 in
    *.png) png_norm "$1" "$work/sa.png" && png_norm "$2" "$work/sb.png" &&
           cmp -s "$work/sa.png" "$work/sb.png" ;;
    *) cmp -s "$1" "$2" ;;
    esac
}
run_all "$refbin" "$work/a" "$work/rev"
run_all "$SACCADE" "$work/b" "$top"

# provenance that differs by design: times, host, commit, and the build's
# engine id (version+commit.sourcehash) that a fit study's page shows
mask() { sed -E '/>(git commit|started|host|wall time|CPU time of the runs)<\/th>/d;
                  s/[0-9]{4}-[0-9]{2}-[0-9]{2}[T ][0-9:]+Z?/TIME/g;
                  s/\+[0-9a-f]{8}\.[0-9a-f]{8}/+ENGINE/g;
                  s/[0-9a-f]{12}(-dirty)?/COMMIT/g' "$1"; }

for d in "$work"/a/*/; do
    name=$(basename "$d")
    for f in $(cd "$d" && find -H summary.csv fits.csv models.csv shared.csv trajectories figures -type f 2>/dev/null | LC_ALL=C sort); do
        if [ -e "$work/b/$name/$f" ] && same_file "$d/$f" "$work/b/$name/$f"; then pass=$((pass + 1))
        else fail=$((fail + 1)); echo "differs: $name/$f"; fi
    done
    # a file only the new build wrote is a change too
    for f in $(cd "$work/b/$name" && find -H summary.csv fits.csv models.csv shared.csv trajectories figures -type f 2>/dev/null); do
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
