# notes-draft.yaml - the notes of every shipped study, for the `notes:` field
# of studies/NAME.yaml once the study parser and the runner carry it (the
# runner writes it into study.json as the string "notes"; the report renders
# it).  A mapping study name -> notes text; paste each text under `notes: |`.
#
# The text of src/out/report.c's legacy notes(), with every number that is a
# result or an input of the run replaced by a placeholder the report fills
# from summary.csv and study.json (grammar in src/out/report.h):
#   {max:COL[:FILTER]} {min:COL[:FILTER]}  largest / smallest number in COL
#   {value:COL[:FILTER]}                   COL where every matching row agrees
#   {reach:X:Y:FRACTION[:FILTER]}          smallest X where Y >= FRACTION * max Y
#   {param:KEY}                            the first job's parameter
#   {input:KEY}                            the first job's input (jobs[0].input)
#   {relation:PREFIX:printed|derived|residual}  a derived-relation row
#   {rest:A1:A2}                           rest position (deg), activations A1, A2
#   FILTER: COL=VALUE or COL!=VALUE, joined by ','; "|FORMAT" after the
#   arguments: ms (x 1000), Nf (N decimals), Ng (N significant digits; 3g default).
# Numbers left as text are citations, conventions and formulas, not results:
# "chapter 6", "convention 4", "2 Bpm", "Clark's 20-25 ms", "600-700 deg/s",
# "0.45" (Collewijn), "figure 6.4", "a = c", "Enderle & Zhou 2010",
# "step_ag <= 1" (the activation range).
saccades: |
  As the thesis says (chapter 6), the reduced model is over-damped: without
  muscle mass and muscle viscosity its globe viscosity is raised (Bg_reduced =
  Bg + 2 Bpm, convention 4), so its phase portrait is flatter and its peak
  velocity lower than the complete model's. The
  {value:amplitude_target:job=001} deg runs use the
  {value:pulse_width:job=001|ms} ms pulse of convention 6 (Clark's 20-25 ms);
  they end slightly short of the target and drift on (a glissade), which the
  matched width would remove. The {value:amplitude_target:job=002} deg runs
  use the matched width.

  Peak velocity is the same for {value:amplitude_target:job=001} and
  {value:amplitude_target:job=002} deg
  ({value:peak_velocity:model=complete|0f} deg/s complete,
  {value:peak_velocity:model=reduced|0f} deg/s reduced): the pulse height is
  fixed at {input:pulse_ag} and the velocity peaks before either pulse ends,
  so a larger saccade is only a longer one (the thesis notes the unrealistic
  flatness of the {value:amplitude_target:job=002} deg phase portrait).
main-sequence: |
  Peak velocity saturates for amplitudes above about
  {reach:amplitude_target:peak_velocity:0.99:model=complete} deg (about
  {max:peak_velocity:model=complete|0f} deg/s complete,
  {max:peak_velocity:model=reduced|0f} deg/s reduced), whereas the empirical
  main sequence keeps rising towards 600-700 deg/s: the agonist pulse height
  is fixed at {input:pulse_ag}, and the peak is reached before the pulse
  ends, so the amplitude is set by the pulse width alone. Durations therefore
  grow faster than linearly, up to {max:duration:model=complete|ms,0f} ms
  complete and {max:duration:model=reduced|ms,0f} ms reduced at
  {max:amplitude_target} deg, above the empirical lines at the larger
  amplitudes, and skewness falls as low as {min:skewness:model=complete|2f},
  well below 0.45, once the pulse is long.

  With Table 4.1 the plant cannot hold more than {rest:1:0|1f} deg with
  step_ag ≤ 1: there are no step levels beyond that. The reduced model stops
  short of its static target at the largest amplitudes (its antagonist, on
  the passive branch below a = c, leaves out a Fmax Fl, and it creeps for
  longer than the run), so no pulse width lands it there: the sweep stops at
  {max:amplitude_target} deg. A run whose matched width is not found is
  reported as failed (a gap in the plots).
glissade: |
  Pulse-width errors change the amplitude
  ({min:amplitude:input.height_error=0,model=complete|1f} to
  {max:amplitude:input.height_error=0,model=complete|1f} deg) with almost the
  same peak velocity ({min:peak_velocity:input.height_error=0,model=complete|0f}
  to {max:peak_velocity:input.height_error=0,model=complete|0f} deg/s);
  pulse-height errors change the peak velocity markedly
  ({min:peak_velocity:input.width_error=0,model=complete|0f} to
  {max:peak_velocity:input.width_error=0,model=complete|0f} deg/s). This is
  the thesis's conclusion for figure 6.4: glissadic overshoot with normal peak
  velocity points to a pulse-width error. Heights above {input:pulse_ag}
  (positive height errors) are deliberate.
mass-viscosity: |
  The reduced model has no muscle mass, so M leaves it unchanged; Bpm reaches
  it only through Bg_reduced = Bg + 2 Bpm. Sensitivity coefficients are d
  ln(metric)/d ln(parameter) by centred differences on the (non-uniform)
  sweep, one-sided at its ends; where a metric is 0 (no overshoot for larger
  Bpm) no coefficient exists and the line stops.
muscle-curves: |
  The curves are computed from Table 4.1 directly. With the printed values
  Fpe(lmp) is {relation:Fpe(lmp):derived|2f} gt, not the
  {relation:Fpe(lmp):printed} gt the thesis states, and the initial active
  force is {relation:Fact(lmp):derived|2f} gt, not
  {relation:Fact(lmp):printed} gt (see the residuals below); the table is
  kept as printed.
activation: |
  Activation follows innervation with tau_act = {param:tau_act|ms} ms during
  the pulse and tau_deact = {param:tau_deact|ms} ms after it (convention 1,
  Enderle & Zhou 2010; the thesis gives no values). The initial activation
  {param:a0} is the thesis's a0, which is not exactly at rest (convention 5).
