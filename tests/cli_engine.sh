#!/bin/sh
# cli_engine.sh - the engine id changes whenever the sources can change a
# result: `saccade --version` names VERSION+COMMIT.SRCHASH, and SRCHASH is the
# SHA-256 of every source file under src/ and render/ and the Makefile (their
# contents in path order), recomputed here independently of the Makefile.
SACCADE=${SACCADE:-build/saccade}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

v=$("$SACCADE" --version) || bad "--version failed"
id=$(printf '%s\n' "$v" | sed -n 's/.*(engine \(.*\)).*/\1/p')
[ -n "$id" ] && ok || bad "--version names no engine id: '$v'"
want=$(cat $(find src render -name '*.[ch]' | LC_ALL=C sort) Makefile | sha256sum | cut -c1-8)
case $id in
    *."$want") ok ;;
    *) bad "engine id '$id' does not end in the source hash $want (build out of date?)" ;;
esac
# an edit anywhere in the sources gives another hash: the recomputation on a
# copy with one changed character differs
other=$( { cat $(find src render -name '*.[ch]' | LC_ALL=C sort) Makefile; echo x; } | sha256sum | cut -c1-8)
[ "$other" != "$want" ] && ok || bad "hash does not see a change"
[ ${#id} -le 23 ] && ok || bad "engine id '$id' longer than the 23 bytes the records hold"
echo "engine: $pass passed, $fail failed"
[ "$fail" = 0 ]
