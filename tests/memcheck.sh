#!/bin/sh
# memcheck.sh - valgrind memcheck of a small study (both models, trajectories,
# figures; the parent and its forked workers) and of simulate: no errors and
# no definite or indirect leaks.  The one suppression (tests/valgrind.supp) is
# OSMesa's own per-process state.
S=${SACCADE:-build/saccade}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
vg() {
    name=$1; shift
    if valgrind -q --suppressions=tests/valgrind.supp --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        --error-exitcode=9 "$@" >"$tmp/$name.out" 2>"$tmp/$name.log"; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1)); echo "FAIL: memcheck $name:" >&2; tail -30 "$tmp/$name.log" >&2
    fi
}
vg simulate "$S" simulate --pulse-width matched --trajectory "$tmp/t.csv"
vg run "$S" run studies/saccades.yaml --out "$tmp" -j 2 --quiet
vg validate "$S" validate studies/mass-viscosity.yaml
echo "memcheck: $pass passed, $fail failed"
[ $fail = 0 ]
