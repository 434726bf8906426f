#!/bin/sh
# cli_gl.sh - the GL backends from the command line (render/gl.h): every
# thesis figure, and the eye figures (eye3d, plant-schematic,
# eye3d-animation with its PNG frames), drawn with each backend of this
# build, and with two the
# pixels compared (identical: one llvmpipe; tests/unit_gl.c says why); the
# renderer's goldens (unit_render) checked with each backend; the backend
# named in study.json ("gl_backend") and in every PNG (tEXt "Renderer"); the
# same bytes on 1 and 3 rasteriser threads (LP_NUM_THREADS); a wrong
# SACCADE_GL refused with a message naming it and the accepted values,
# no figure written.
S=${SACCADE:-build/saccade}
B=${BUILD:-build}
UG=$B/tests/unit_gl
pass=0; fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
if [ ! -x "$UG" ] || [ ! -x "$S" ]; then
    ko "cli_gl: needs $S and $UG (make test builds them)"
    echo "cli_gl: $pass passed, $fail failed"; exit 1
fi
# the eye figures (issue 15), small: figure 2.1, the runs at 10 ms,
# figure 2.2, and an animation with its strip of PNG frames
cat >"$tmp/eye.yaml" <<'EOF'
name: eyegl
title: eye figures per backend
time: {end: 0.05}
outputs:
  figures:
    - {kind: eye3d, name: e21, width: 480, height: 360}
    - {kind: eye3d, name: et, time: 0.01, width: 640, height: 400, color: force}
    - {kind: plant-schematic, name: e22, values: true, width: 800, height: 360}
    - {kind: eye3d-animation, name: anim, width: 640, height: 400, frames: 3, duration: 0.03, strip: true}
EOF
backends=$("$UG" --backends)
[ -n "$backends" ] && ok || ko "no backend listed"
for b in $backends; do
    if SACCADE_GL=$b "$S" run "$tmp/eye.yaml" --out "$tmp/$b" --quiet >/dev/null 2>"$tmp/$b-eye.err"; then ok
    else ko "SACCADE_GL=$b run eye figures: $(cat "$tmp/$b-eye.err")"; fi
    for s in muscle-curves activation saccades glissade; do
        if SACCADE_GL=$b "$S" run "studies/$s.yaml" --out "$tmp/$b" --quiet >/dev/null 2>"$tmp/$b-$s.err"; then ok
        else ko "SACCADE_GL=$b run $s: $(cat "$tmp/$b-$s.err")"; fi
    done
    # the backend named in study.json and in each PNG's Renderer tEXt chunk
    grep -q "\"gl_backend\": \"$b\"" "$tmp/$b/activation/study.json" && ok ||
        ko "SACCADE_GL=$b: study.json: $(grep gl_backend "$tmp/$b/activation/study.json")"
    for f in "$tmp/$b"/activation/figures/*.png; do
        tr -d '\000' <"$f" | grep -aq "Renderer$b" && ok || ko "SACCADE_GL=$b: $f: no Renderer chunk '$b'"
    done
    if [ -x "$B/tests/unit_render" ]; then
        if SACCADE_GL=$b "$B/tests/unit_render" >"$tmp/$b-render.log" 2>&1; then ok
        else ko "SACCADE_GL=$b unit_render: $(tail -5 "$tmp/$b-render.log")"; fi
    fi
done
set -- $backends
if [ $# = 2 ]; then
    n=0
    for f in "$tmp/$1"/*/figures/*.png "$tmp/$1"/eyegl/figures/anim-frames/*.png; do
        g="$tmp/$2/${f#"$tmp/$1/"}"
        n=$((n + 1))
        if "$UG" --compare "$f" "$g" >"$tmp/cmp.log" 2>&1; then ok; else ko "$1 vs $2: $(cat "$tmp/cmp.log")"; fi
    done
    m=$(ls "$tmp/$2"/*/figures/*.png "$tmp/$2"/eyegl/figures/anim-frames/*.png | wc -l)
    # the four thesis studies write 16 PNGs (fig-3-1 .. fig-6-4 and more),
    # the eye study 3 and 3 frames
    [ "$n" -ge 22 ] && [ "$n" = "$m" ] && ok || ko "$n figures of $1 compared, $2 has $m"
    # the animations themselves: lossless, so the same bytes
    cmp -s "$tmp/$1/eyegl/figures/anim.webp" "$tmp/$2/eyegl/figures/anim.webp" && ok ||
        ko "anim.webp differs between $1 and $2"
fi
# llvmpipe's rasteriser thread count (gl.c leaves LP_NUM_THREADS to the
# user and llvmpipe's default of one per core): the eye figures and a
# thesis study drawn on 1 and on 3 threads are the same bytes
for t in 1 3; do
    LP_NUM_THREADS=$t "$S" run "$tmp/eye.yaml" --out "$tmp/lp$t" --quiet >/dev/null 2>"$tmp/lp$t.err" &&
        LP_NUM_THREADS=$t "$S" run studies/saccades.yaml --out "$tmp/lp$t" --quiet >/dev/null 2>>"$tmp/lp$t.err" &&
        ok || ko "LP_NUM_THREADS=$t: $(cat "$tmp/lp$t.err")"
done
n=0
for f in "$tmp"/lp1/*/figures/*.png "$tmp"/lp1/*/figures/*.webp "$tmp"/lp1/eyegl/figures/anim-frames/*.png; do
    n=$((n + 1))
    cmp -s "$f" "$tmp/lp3/${f#"$tmp/lp1/"}" && ok || ko "LP_NUM_THREADS 1 vs 3: ${f#"$tmp/lp1/"} differs"
done
[ "$n" -ge 10 ] && ok || ko "LP_NUM_THREADS 1 vs 3: only $n files compared"
# a wrong backend name: exit 2, the variable and the accepted values named
for bad in bogus OSMESA; do
    SACCADE_GL=$bad "$S" run studies/activation.yaml --out "$tmp/bad-$bad" --quiet >/dev/null 2>"$tmp/bad.err"; rc=$?
    [ "$rc" = 2 ] && ok || ko "SACCADE_GL=$bad: exit $rc, not 2"
    grep -q "SACCADE_GL=$bad: unknown GL backend; accepted values: osmesa, egl" "$tmp/bad.err" && ok ||
        ko "SACCADE_GL=$bad: message: $(cat "$tmp/bad.err")"
    [ -z "$(find "$tmp/bad-$bad" -name '*.png' 2>/dev/null)" ] && ok || ko "SACCADE_GL=$bad: a PNG was written"
done
echo "cli_gl: $pass passed, $fail failed"
[ $fail = 0 ]
