#!/bin/sh
# cli_simulate.sh - the params and simulate commands as a user runs them:
# the CSV contract, the trajectory file, and bad arguments (exit 2, a one-line
# message that names the key).
S=${SACCADE:-build/saccade}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
check() { if eval "$2"; then ok; else bad "$1"; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

hdr='model,amplitude_target,pulse_width,peak_velocity,t_peak,duration,amplitude,final_position,overshoot,glissade,skewness,peak_force_ag,peak_force_ant,min_force_ant,steps,rhs_calls,jac_evals,cpu_seconds'
"$S" simulate >"$tmp/out.csv" 2>"$tmp/err"; rc=$?
check "simulate exits 0" '[ $rc = 0 ]'
check "simulate header" '[ "$(head -1 "$tmp/out.csv")" = "$hdr" ]'
check "one row per model" '[ "$(cut -d, -f1 "$tmp/out.csv" | tail -n +2 | tr "\n" " ")" = "complete reduced " ]'
check "defaults 10 deg 22 ms" '[ "$(sed -n 2p "$tmp/out.csv" | cut -d, -f2,3)" = "10,0.022" ]'
check "18 columns" '[ "$(sed -n 3p "$tmp/out.csv" | awk -F, "{print NF}")" = 18 ]'

"$S" simulate --model complete --amplitude 5 --pulse-width matched --t-end 0.15 --dt 0.0005 \
    --trajectory "$tmp/t.csv" >"$tmp/o2.csv"; rc=$?
check "matched run exits 0" '[ $rc = 0 ]'
check "one model row" '[ $(wc -l <"$tmp/o2.csv") = 2 ]'
check "matched width reported" 'sed -n 2p "$tmp/o2.csv" | cut -d, -f3 | grep -q "^0\.01"'
check "trajectory header" '[ "$(head -1 "$tmp/t.csv")" = "model,t,theta,dtheta,lm1,dlm1,lm2,dlm2,Ft1,Ft2,a1,a2,n1,n2,Fact1,Fact2,Fpe1,Fpe2" ]'
check "trajectory rows on the grid (0..0.15 by 0.0005: 301)" '[ $(wc -l <"$tmp/t.csv") = 302 ]'
check "trajectory last time" '[ "$(tail -1 "$tmp/t.csv" | cut -d, -f2)" = "0.15" ]'
check "no temporary left" '[ -z "$(ls "$tmp" | grep tmp)" ]'

"$S" simulate --set Bpm=0.08 --model reduced >/dev/null; check "--set Bpm=0.08 accepted" '[ $? = 0 ]'
# a dotted --set is a study-file setting: full step levels hold past the 36.5 deg limit
"$S" simulate --model complete --amplitude 40 --set input.step_ag=1 --set input.step_ant=0 \
    --pulse-width 0.15 >"$tmp/o3.csv"; rc=$?
check "dotted --set input.step_ag runs 40 deg" '[ $rc = 0 ]'
check "40 deg with full step levels ends past 35 deg" 'awk -F, "NR == 2 { exit !(\$8 > 35) }" "$tmp/o3.csv"'

expect2() { # name, key to be named, args...
    name=$1; key=$2; shift 2
    "$S" "$@" >/dev/null 2>"$tmp/e"; rc=$?
    check "$name: exit 2 (got $rc)" '[ $rc = 2 ]'
    check "$name: one line" '[ $(wc -l <"$tmp/e") = 1 ]'
    check "$name: names '$key'" 'grep -q -e "$key" "$tmp/e"'
}
expect2 "unknown key" "'Bpmm'" simulate --set Bpmm=0.1
check "unknown key suggests Bpm" "grep -q \"'Bpm'\" \"$tmp/e\""
expect2 "non-number" "'Bpm'" simulate --set Bpm=abc
expect2 "negative mass" "'M'" simulate --set M=-1
expect2 "NaN" "'Kg'" simulate --set Kg=nan
expect2 "infinite" "'Fmax'" simulate --set Fmax=inf
expect2 "a0 outside [0, 1]" "'a0'" simulate --set a0=1.5
expect2 "zero time constant" "'tau_act'" simulate --set tau_act=0
expect2 "dt above t-end" "time.dt" simulate --dt 0.5 --t-end 0.2
expect2 "pulse past the run" "pulse_width" simulate --pulse-width 0.3
expect2 "negative pulse width" "pulse_width" simulate --pulse-width -0.01
expect2 "bad model" "--model" simulate --model both2
expect2 "unknown option" "--frobnicate" simulate --frobnicate
expect2 "missing value" "--amplitude" simulate --amplitude
expect2 "params unknown key" "'lmx'" params --set lmx=1
expect2 "negative amplitude" "input.amplitude" simulate --amplitude -5
expect2 "unknown dotted key" "'input.bogus'" simulate --set input.bogus=1
expect2 "per-model value names the path" "params.reduced.Bpm" simulate --set params.reduced.Bpm=-1
expect2 "far-off key, no wild guess" "'zzzzzzzzzzzzzzzzzzzz'" simulate --set zzzzzzzzzzzzzzzzzzzz=1
check "no suggestion for a far-off key" '! grep -q "did you mean" "$tmp/e"'

"$S" simulate --help >"$tmp/h"; rc=$?
check "help exits 0" '[ $rc = 0 ]'
for o in --model --amplitude --pulse-width --set --t-end --dt --trajectory --initial --rtol --atol; do
    check "help documents $o" 'grep -q -- "$o" "$tmp/h"'
done
"$S" params >"$tmp/p"; rc=$?
check "params exits 0" '[ $rc = 0 ]'
check "params lists Vmax with unit" 'grep -q "^Vmax .*5689 .*deg/s" "$tmp/p"'
check "params prints residuals" 'grep -q "ltc = lts + ln(ks/ktl)/(kte G)" "$tmp/p"'
check "params shows derived Bg_reduced" 'grep -q "^Bg_reduced .*0.1358" "$tmp/p"'
"$S" params --set Bpm=0.1 | grep -q "^Bg_reduced .*0.2158"; check "Bg_reduced follows Bpm" '[ $? = 0 ]'
"$S" params --set M=16 >"$tmp/p16"
check "a set value is labelled set, with the table's value" 'grep -q "^M  *16  *g  *set (Table 4.1: 0.748)" "$tmp/p16"'
check "an unset value keeps its source" 'grep -q "^Fmax  *100  *gt  *Table 4.1 " "$tmp/p16"'

# one number grammar for --set and study files (util.h ut_parse_number)
"$S" params --set M=0x10 >/dev/null 2>"$tmp/e"; rc=$?
check "--set M=0x10 refused like the study parser refuses hex" '[ $rc = 2 ] && grep -q "needs a number" "$tmp/e"'
"$S" simulate --set M=1e-400 >/dev/null 2>"$tmp/e"; rc=$?
check "--set M=1e-400 rounds to 0 and the range check refuses it" '[ $rc = 2 ] && grep -q "must be > 0" "$tmp/e"'
printf 'name: n\ntitle: t\nparams:\n  M: 1e-400\n' >"$tmp/n.yaml"
"$S" validate "$tmp/n.yaml" >/dev/null 2>"$tmp/e"; rc=$?
check "a study's M: 1e-400 is refused the same way" '[ $rc = 2 ] && grep -q "must be > 0" "$tmp/e"'
# tendon constants that break lt(Ft)'s continuity at Ftc: the reduced model
# (which slid along the knee until its 50000-step budget ran out) refuses
# them by the relation, the complete model (which does not read ltc) runs
"$S" simulate --model reduced --set ltc=0.665 >/dev/null 2>"$tmp/e"; rc=$?
check "reduced model, ltc 0.665: refused with the tendon relation named" \
    '[ $rc = 2 ] && grep -q "jumps by 0.133 cm at Ftc" "$tmp/e" && grep -q "ltc = lts + ln(kte Ftc/ktl + 1)/(kte G)" "$tmp/e"'
"$S" simulate --model complete --set ltc=0.665 >/dev/null 2>"$tmp/e"; rc=$?
check "complete model, ltc 0.665: runs" '[ $rc = 0 ]'
# derive_tendon computes kte and ltc from ks, ktl, Ftc and lts: ktl varied
# alone is then a continuous tendon, and the reduced model runs
"$S" simulate --model reduced --set ktl=1.2 >/dev/null 2>"$tmp/e"; rc=$?
check "reduced model, ktl 1.2 alone: refused as a jump" '[ $rc = 2 ] && grep -q "jumps by" "$tmp/e"'
"$S" simulate --model reduced --set ktl=1.2 --set derive_tendon=true >"$tmp/d.csv" 2>"$tmp/e"; rc=$?
check "reduced model, ktl 1.2 with derive_tendon=true: runs" '[ $rc = 0 ] && grep -q "^reduced,10," "$tmp/d.csv" && [ ! -s "$tmp/e" ]'
"$S" simulate --set params.derive_tendon=true --set kte=0.03 >/dev/null 2>"$tmp/e"; rc=$?
check "derive_tendon with kte set: exit 2, 'kte' named" '[ $rc = 2 ] && grep -q "parameter .kte. is set, but derive_tendon derives it" "$tmp/e"'
"$S" simulate --set derive_tendon=yes >/dev/null 2>"$tmp/e"; rc=$?
check "derive_tendon=yes: exit 2" '[ $rc = 2 ] && grep -q "true or false" "$tmp/e"'
# with Table 4.1's values the switches move kte by its printed-digit
# residual (0.0333 against 0.03333: 1.0e-3 relative, the largest relative
# residual of the four relations) and ltc by 3.4e-4 cm (6.4e-4 relative):
# every metric moves by less than twice that relative residual (measured:
# glissade 1.3e-3 in the reduced model, the rest 3.3e-4 or less)
"$S" simulate >"$tmp/d0.csv"
"$S" simulate --set derive_tendon=true --set derive_passive=true >"$tmp/d1.csv"
check "derive on, Table 4.1's values: every metric within 2e-3 relative of the default run" \
    'paste -d, "$tmp/d0.csv" "$tmp/d1.csv" | awk -F, "NR > 1 { for (k = 4; k <= 14; k++) {
        a = \$k; b = \$(k + 18); d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a;
        if (d > 2e-3 * s) bad = 1 } n++ } END { exit bad || n != 2 }"'
check "derive on, Table 4.1's values: not the same numbers (the switch acts)" \
    '[ "$(cut -d, -f4 "$tmp/d0.csv")" != "$(cut -d, -f4 "$tmp/d1.csv")" ]'
# a study that sets a derived constant beside its switch: exit 2 at the
# constant's line and column, nothing written
printf 'name: dk\ntitle: t\nparams:\n  derive_tendon: true\nsweep:\n  grid:\n    params.ktl: [1.2, 1.5]\n    params.reduced.ltc: [0.5, 0.6]\n' >"$tmp/dk.yaml"
"$S" run "$tmp/dk.yaml" --out "$tmp/dkout" --quiet >/dev/null 2>"$tmp/e"; rc=$?
check "study: params.reduced.ltc swept with derive_tendon: exit 2 at 8:26, the key named, nothing written" \
    '[ $rc = 2 ] && grep -q "dk.yaml:8:26: key .sweep.grid.params.reduced.ltc\[0\].*parameter .ltc. is set, but derive_tendon" "$tmp/e" && [ ! -e "$tmp/dkout" ]'
printf 'name: dk\ntitle: t\nparams:\n  complete: {derive_passive: true}\n  kme: 0.04\n' >"$tmp/dp.yaml"
"$S" run "$tmp/dp.yaml" --out "$tmp/dpout" --quiet >/dev/null 2>"$tmp/e"; rc=$?
check "study: kme with params.complete.derive_passive: exit 2 at 5:8, nothing written" \
    '[ $rc = 2 ] && grep -q "dp.yaml:5:8: key .params.kme.: parameter .kme. is set, but derive_passive derives it.*(complete model)" "$tmp/e" && [ ! -e "$tmp/dpout" ]'
printf 'name: dk\ntitle: t\nparams:\n  reduced: {derive_passive: true}\n  complete: {kme: 0.04}\n' >"$tmp/dq.yaml"
"$S" validate "$tmp/dq.yaml" >/dev/null 2>"$tmp/e"; rc=$?
check "study: params.complete.kme with params.reduced.derive_passive: valid" '[ $rc = 0 ]'
# only a model that runs can refuse its parameters: a complete-only kte beside
# derive_tendon is no error in a study of the reduced model alone
printf 'name: dk\ntitle: t\nmodels: [reduced]\nparams: {derive_tendon: true, complete: {kte: 0.03}}\n' >"$tmp/dr.yaml"
"$S" validate "$tmp/dr.yaml" >/dev/null 2>"$tmp/e"; rc=$?
check "study of the reduced model: params.complete.kte beside derive_tendon: valid" '[ $rc = 0 ]'
sed 's/models: \[reduced\]/models: [complete]/' "$tmp/dr.yaml" >"$tmp/dc.yaml"
"$S" validate "$tmp/dc.yaml" >/dev/null 2>"$tmp/e"; rc=$?
check "... of the complete model: exit 2 at 4:47" '[ $rc = 2 ] && grep -q "dc.yaml:4:47: key .params.complete.kte." "$tmp/e"'
# a tiny globe inertia is a stiff globe mode (tau = Jg/Bg_reduced = 0.7 ns):
# the explicit substeps that start the reduced model from rest must stay
# stable there (they gave a 1.2e8 deg/s spike reported as ok); the peak
# velocity tends to its Jg -> 0 limit
pv() { "$S" simulate --model reduced --set Jg="$1" | awk -F, 'NR == 2 {print $4}'; }
v10=$(pv 1e-10); v8=$(pv 1e-8)
check "reduced model, Jg = 1e-10: peak velocity $v10 within 1 % of Jg = 1e-8's $v8" \
    'awk -v a="$v10" -v b="$v8" "BEGIN {exit !(a > 0 && b > 0 && (a - b) / b < 0.01 && (b - a) / b < 0.01)}"'
# A formerly failing run of the Morris study (studies/global-sensitivity-
# morris.yaml in its 15-parameter form, job 009, at the default rtol 1e-5): IDA_CONV_FAIL at 0.77 ms
# from a state whose u2 had drifted from its constraint (integrate.c
# drifted()).  It must run and agree with rtol 1e-8 (measured: 2.6e-6 of the
# peak velocity, 1e-5 deg of the final position; asserted 2e-5 and 1e-4 deg).
m009="--set Jg=4.5e-05 --set M=0.6651390479 --set Bg=0.01185 --set Bpm=0.05335339957
 --set Kg=0.9875 --set kpm=0.9488617485 --set kml=0.1328406448 --set kme=0.048375
 --set Fmax=75 --set Vmax=7111.25 --set w=0.4446116631 --set ks=1.875
 --set tau_act=0.009488617485 --set tau_deact=0.00405 --set input.width_error=-0.0006666666667"
# shellcheck disable=SC2086
"$S" simulate --model reduced $m009 >"$tmp/m5.csv" 2>"$tmp/e"; rc=$?
check "Morris job 009, reduced, rtol 1e-5: exits 0 (got $rc: $(cat "$tmp/e"))" '[ $rc = 0 ]'
# shellcheck disable=SC2086
"$S" simulate --model reduced $m009 --rtol 1e-8 --atol 1e-10 >"$tmp/m8.csv"
check "Morris job 009: peak velocity and final position agree with rtol 1e-8" \
    'paste -d, "$tmp/m5.csv" "$tmp/m8.csv" | awk -F, "NR == 2 { d = \$4 - \$22; e = \$8 - \$26;
        exit !(\$4 > 0 && d < 2e-5 * \$22 && -d < 2e-5 * \$22 && e < 1e-4 && -e < 1e-4) }"'
echo "cli_simulate: $pass passed, $fail failed"
[ $fail = 0 ]
