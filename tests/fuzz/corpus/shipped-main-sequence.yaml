name: main-sequence
title: "Main sequence: peak velocity, duration and skewness vs amplitude"
description: >
  Amplitudes 1 to 33 deg with matched pulse widths, both models, against the
  empirical main sequence of spec section 11.  With Table 4.1 the plant cannot
  hold much more than 36.5 deg with step_ag <= 1 (no step levels exist), and
  the reduced model cannot land on targets above about 34 deg (it settles
  short of them), so the sweep stops at 33 deg.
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
