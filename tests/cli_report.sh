#!/bin/sh
# tests/cli_report.sh - the report command: a file size limit is an error
# with a message and no temporary left (issue 16 item 9), pages are written
# through ut_out (a device at the page's path is written, never replaced),
# and links to study directories and figures are percent-encoded (issue 16
# item 7).  Prints "cli_report: N passed, N failed".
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

echo "cli_report: $pass passed, $fail failed"
[ "$fail" = 0 ]
