#!/bin/sh
# cli_layers.sh - the include graph follows the layers (README, Architecture):
# a file under src/LAYER includes headers of its own layer or of lower ones
# only, and render/ includes nothing of src/.  Lowest first:
LAYERS="util plant solve job sens fit study run out cli"
pass=0; fail=0
rank() { i=0; for l in $LAYERS; do [ "$l" = "$1" ] && { echo $i; return; }; i=$((i + 1)); done; echo -1; }
for f in $(find src render -name '*.[ch]' | LC_ALL=C sort); do
    case $f in
        render/*)
            if grep -q '#include "\(util\|plant\|solve\|job\|sens\|fit\|study\|run\|out\|cli\)/' "$f"; then
                fail=$((fail + 1)); echo "FAIL: $f includes src/ (render/ knows nothing of src/)"
            else pass=$((pass + 1)); fi
            continue ;;
    esac
    own=$(echo "$f" | cut -d/ -f2); ro=$(rank "$own")
    if [ "$ro" -lt 0 ]; then fail=$((fail + 1)); echo "FAIL: $f: folder '$own' is in no layer"; continue; fi
    ok=1
    for inc in $(sed -n 's/^#include "\([a-z]*\)\/.*/\1/p' "$f"); do
        [ "$inc" = render ] && [ "$own" = out -o "$own" = cli ] && continue
        ri=$(rank "$inc")
        if [ "$ri" -lt 0 ] || [ "$ri" -gt "$ro" ]; then
            ok=0; echo "FAIL: $f ($own) includes $inc/, a higher layer"
        fi
    done
    [ $ok = 1 ] && pass=$((pass + 1)) || fail=$((fail + 1))
done
echo "layers: $pass passed, $fail failed"
[ "$fail" = 0 ]
