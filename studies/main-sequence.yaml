name: main-sequence
title: "Main sequence: peak velocity, duration and skewness vs amplitude"
description: >
  Amplitudes 1 to 33 deg with matched pulse widths, both models, against the
  empirical main sequence of spec section 11.  With Table 4.1 the plant cannot
  hold more than 36.0 deg with step_ag <= 1 (no step levels exist beyond), and
  no pulse width lands the reduced model on a target beyond 34.5 deg, so the
  sweep stops at 33 deg.
models: [complete, reduced]
time: {end: 0.3, dt: 0.0002}
input: {pulse_width: matched}
sweep:
  grid:
    input.amplitude: {from: 1, to: 33, steps: 17}
outputs:
  figures:
    - {kind: metric, name: main-sequence, x: input.amplitude, reference: main-sequence,
       y: [peak_velocity, duration, skewness], title: "Main sequence against the empirical references"}
    - {kind: metric, name: pulse-width-vs-amplitude, x: input.amplitude, y: [pulse_width, overshoot],
       title: "Matched pulse width and overshoot vs amplitude"}
notes: |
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
