#!/bin/sh
# cli_studies.sh - the thesis studies run, write their tables and (once the
# runner calls fig_render_study) their thesis figures.  Skips cleanly when
# `saccade run` does not exist yet.
SACCADE=${SACCADE:-build/saccade}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
if ! [ -x "$SACCADE" ] || ! "$SACCADE" 2>&1 | grep -q '^  run '; then
    echo "studies: 0 passed, 0 failed"; exit 0
fi
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
for s in muscle-curves activation saccades glissade; do
    if "$SACCADE" validate "studies/$s.yaml" >/dev/null 2>&1; then ok; else ko "validate $s"; fi
    if (cd "$out" && "$OLDPWD/$SACCADE" run "$OLDPWD/studies/$s.yaml" >/dev/null 2>&1); then ok; else ko "run $s"; continue; fi
    [ -s "$out/out/$s/summary.csv" ] && ok || ko "$s: no summary.csv"
done
# the matched 10 deg pulse is 20-25 ms, as the thesis cites (glissade job 004)
w=$(awk -F, 'NR > 1 && $1 == "004" { for (i = 1; i <= NF; i++) if (h[i] == "pulse_width") print $i } NR == 1 { for (i = 1; i <= NF; i++) h[i] = $i }' "$out/out/glissade/summary.csv" 2>/dev/null | head -1)
if [ -n "$w" ] && awk -v w="$w" 'BEGIN { exit !(w >= 0.020 && w <= 0.025) }'; then ok; else ko "matched 10 deg width '$w' not in 20-25 ms"; fi
# thesis figures, when the runner draws them
if ls "$out"/out/saccades/figures/*.png >/dev/null 2>&1; then
    for f in muscle-curves/fig-3-1 muscle-curves/fig-3-2 muscle-curves/fig-3-4 muscle-curves/fig-3-5 \
             activation/fig-3-3 saccades/fig-6-1 saccades/fig-6-2 saccades/fig-6-3 glissade/fig-6-4; do
        [ -s "$out/out/$f.png" ] && ok || ko "missing $f.png"
    done
fi
echo "studies: $pass passed, $fail failed"
[ "$fail" = 0 ]
