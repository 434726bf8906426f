#!/bin/sh
# tests/cli_report.sh - the report command: a file size limit is an error
# with a message and no temporary left (issue 16 item 9), pages are written
# through ut_out (a device at the page's path is written, never replaced),
# and links to study directories and figures are percent-encoded (issue 16
# item 7); the shipped studies' notes are filled from their runs (issue
# 12 item 4).  Prints "cli_report: N passed, N failed".
SACCADE=${SACCADE:-build/saccade}
S=tests/studies
pass=0; fail=0
tmp=$(mktemp -d); trap '[ -n "$KEEP" ] || rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "cli_report: FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@"; then ok; else no "$d"; fi
}
no_tmp() { [ -z "$(find "$1" -name '*.tmp*' 2>/dev/null)" ]; }

O=$tmp/out
$SACCADE run $S/run-one.yaml --out "$O" --quiet || no "run run-one"
$SACCADE report --out "$O" >/dev/null 2>&1; rc=$?
check "report: exit 0 (got $rc)" [ "$rc" = 0 ]
check "report: index and page written" [ -s "$O/report.html" -a -s "$O/run-one/report.html" ]

# ---- a file size limit: SIGXFSZ ignored, write fails EFBIG, reported -------
cp "$O/report.html" "$tmp/index.before"
cp "$O/run-one/report.html" "$tmp/page.before"
( ulimit -f 2; exec $SACCADE report --out "$O" ) >/dev/null 2>"$tmp/fs.err"; rc=$?
check "file size limit: exit 1, not a signal (got $rc)" [ "$rc" = 1 ]
check "file size limit: one line saying why, naming the page" \
    sh -c "[ \$(wc -l < '$tmp/fs.err') = 1 ] && grep -q 'File too large' '$tmp/fs.err' && grep -q '$O/run-one/report.html' '$tmp/fs.err'"
check "file size limit: no temporary files" no_tmp "$O"
check "file size limit: the previous page intact" cmp -s "$O/run-one/report.html" "$tmp/page.before"
check "file size limit: the previous index intact" cmp -s "$O/report.html" "$tmp/index.before"

# ---- a device at the index's path is written through, not replaced ---------
rm "$O/report.html"
ln -s /dev/null "$O/report.html"
$SACCADE report --out "$O" >/dev/null 2>&1; rc=$?
check "report.html -> /dev/null: exit 0 (got $rc)" [ "$rc" = 0 ]
check "report.html -> /dev/null: still the symlink" [ -L "$O/report.html" ]
check "report.html -> /dev/null: no temporary files" no_tmp "$O"
rm "$O/report.html"

# ---- links: names percent-encoded, "./" before an encoded first segment -----
# (issue 16 item 7: a directory named javascript:... was a script link, and
# '#', '?', '%' gave broken links)
U=$tmp/urls
for d in 'javascript:alert(document.cookie)' 'a#b' 'q?x' 'p%41' 'sp ace' "$(printf '\303\251')" run-one; do
    mkdir -p "$U/$d/figures"
    cp "$O/run-one/summary.csv" "$O/run-one/study.json" "$U/$d/"
done
: > "$U/javascript:alert(document.cookie)/figures/fig-x#1.png"
: > "$U/javascript:alert(document.cookie)/figures/t?a.csv"
$SACCADE report --out "$U" >/dev/null 2>"$tmp/u.err"; rc=$?
check "odd names: exit 0 (got $rc: $(cat "$tmp/u.err"))" [ "$rc" = 0 ]
I=$U/report.html
check "no href or src with a scheme" sh -c "! grep -Eq '(href|src)=\"[A-Za-z][A-Za-z0-9+.-]*:' '$I'"
check "javascript: encoded, ./ first" grep -q 'href="./javascript%3Aalert%28document.cookie%29/report.html"' "$I"
check "# encoded" grep -q 'href="./a%23b/report.html"' "$I"
check "? encoded" grep -q 'href="./q%3Fx/report.html"' "$I"
check "% encoded" grep -q 'href="./p%2541/report.html"' "$I"
check "space encoded" grep -q 'href="./sp%20ace/report.html"' "$I"
check "UTF-8 bytes encoded" grep -q 'href="./%C3%A9/report.html"' "$I"
check "a plain name as it was" grep -q 'href="run-one/report.html"' "$I"
check "the name shown as text, escaped" grep -q '>javascript:alert(document.cookie)</a>' "$I"
check "thumbnail: study and figure encoded" \
    grep -q '<a href="./javascript%3Aalert%28document.cookie%29/report.html"><img src="./javascript%3Aalert%28document.cookie%29/figures/fig-x%231.png"' "$I"
P="$U/javascript:alert(document.cookie)/report.html"
check "study page: figure src encoded" grep -q '<img src="figures/fig-x%231.png" alt="fig-x#1.png"' "$P"
check "study page: table href encoded" grep -q '<a href="figures/t%3Fa.csv">t?a.csv</a>' "$P"
if command -v python3 >/dev/null 2>&1; then
    # all 9 links of the index (7 studies, one thumbnail), decoded, name files that exist
    check "every href and src of the index resolves" python3 -c '
import re, sys, os.path, urllib.parse
d = os.path.dirname(sys.argv[1])
links = re.findall(r"(?:href|src)=\"([^\"]*)\"", open(sys.argv[1], encoding="utf-8").read())
bad = [l for l in links if not os.path.exists(os.path.join(d, urllib.parse.unquote(l)))]
sys.exit(1 if bad or len(links) != 9 else 0)' "$I"
fi

# ---- the shipped studies' notes: every placeholder filled from the run ------
# Copies without outputs: (figures, trajectories), which the notes do not
# read and which take most of a run's time; the sweep, inputs and notes are
# the shipped ones.
N=$tmp/notes; mkdir -p "$N/src"
strip_outputs() { sed '/^outputs:/,/^[a-z]/{/^outputs:/d;/^ /d}' "$1"; }
# the studies with notes, but the fits (their recording is a relative path)
# and the global designs (thousands of jobs; cli_sens.sh runs small ones)
noted=$(for f in studies/*.yaml; do
    grep -q '^notes:' "$f" && ! grep -q '^fit:\|^  sobol:\|^  morris:' "$f" && echo "$f"; done)
for f in $noted; do
    s=$(basename "$f" .yaml)
    strip_outputs "$f" > "$N/src/$s.yaml"
    $SACCADE run "$N/src/$s.yaml" --out "$N/out" --quiet 2>"$tmp/run.err" ||
        no "notes: run $s: $(cat "$tmp/run.err")"
done
$SACCADE report --out "$N/out" >/dev/null 2>"$tmp/notes.err"; rc=$?
check "notes: report of the shipped studies, exit 0 (got $rc)" [ "$rc" = 0 ]
check "notes: no placeholder warned ($(cat "$tmp/notes.err"))" sh -c "! grep -q 'notes:' '$tmp/notes.err'"
for f in $noted; do
    s=$(basename "$f" .yaml); P=$N/out/$s/report.html
    check "notes: $s: study.json carries the notes" grep -q '"notes": "' "$N/out/$s/study.json"
    check "notes: $s: a Notes section with paragraphs" grep -q '^<p class="note">' "$P"
    check "notes: $s: no unfilled placeholder" sh -c "! grep -q '\[?' '$P'"
done

# ---- a number in a note follows the run ------------------------------------
# main-sequence with a lower muscle viscosity: its notes' peak velocities
# ("about N deg/s complete, M deg/s reduced") must be summary.csv's largest,
# rounded, in both runs, and differ between them.
sed 's/^notes: |$/params: {Bpm: 0.03}\nnotes: |/' "$N/src/main-sequence.yaml" > "$N/src/ms-bpm.yaml"
grep -q '^params: {Bpm: 0.03}$' "$N/src/ms-bpm.yaml" || no "notes: could not change Bpm"
$SACCADE run "$N/src/ms-bpm.yaml" --out "$N/bpm" --quiet 2>"$tmp/run.err" || no "notes: run ms-bpm: $(cat "$tmp/run.err")"
$SACCADE report --out "$N/bpm" >/dev/null 2>"$tmp/bpm.err" || no "notes: report ms-bpm"
check "notes: Bpm 0.03: no placeholder warned ($(cat "$tmp/bpm.err"))" sh -c "! grep -q 'notes:' '$tmp/bpm.err'"
peaks_noted() { sed -n 's/.*(about \([0-9]*\) deg\/s complete, \([0-9]*\) deg\/s reduced).*/\1 \2/p' "$1"; }
peaks_run() { # the largest peak_velocity of each model, as %.0f
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
        $(h["peak_velocity"]) != "" { v = $(h["peak_velocity"]) + 0; m = $(h["model"])
            if (!(m in x) || v > x[m]) x[m] = v }
        END { printf "%.0f %.0f\n", x["complete"], x["reduced"] }' "$1"; }
a=$(peaks_noted "$N/out/main-sequence/report.html"); ra=$(peaks_run "$N/out/main-sequence/summary.csv")
b=$(peaks_noted "$N/bpm/main-sequence/report.html"); rb=$(peaks_run "$N/bpm/main-sequence/summary.csv")
check "notes: shipped main-sequence: peak velocities '$a' are the run's '$ra'" [ -n "$a" -a "$a" = "$ra" ]
check "notes: Bpm 0.03: peak velocities '$b' are the run's '$rb'" [ -n "$b" -a "$b" = "$rb" ]
check "notes: Bpm 0.03: the peak velocities changed ('$a' -> '$b')" [ -n "$b" -a "$a" != "$b" ]

echo "cli_report: $pass passed, $fail failed"
[ "$fail" = 0 ]
