#!/bin/sh
# cli_stdout.sh - a command whose standard output cannot be written (a full
# disk: /dev/full gives ENOSPC) exits non-zero with a message on stderr,
# never 0 with the data lost; the same commands exit 0 on a working stdout.
SACCADE=${SACCADE:-build/saccade}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
err=$(mktemp); trap 'rm -f "$err"' EXIT

for args in "params" "params --set M=16" "simulate" "simulate --model reduced" \
            "validate studies/saccades.yaml" "list studies" "--help" "--version" \
            "simulate --help"; do
    # shellcheck disable=SC2086
    "$SACCADE" $args >/dev/null 2>"$err" && ok || bad "$args failed on /dev/null"
    "$SACCADE" $args >/dev/full 2>"$err"; rc=$?
    [ "$rc" -ne 0 ] && ok || bad "$args > /dev/full exited 0"
    grep -q "cannot write standard output" "$err" && ok ||
        bad "$args > /dev/full: no message ($(cat "$err"))"
done
echo "stdout: $pass passed, $fail failed"
[ "$fail" = 0 ]
