name: glissade
title: "Glissadic overshoot and undershoot from pulse errors (figure 6.4)"
description: >
  The matched 10 deg pulse of the complete model with deliberate errors:
  pulse-width errors of -6 to +6 ms (height exact) and agonist pulse-height
  errors of -20 to +20 % (width exact).  One zip of 11 jobs: the first seven
  vary the width error, the last four the height error; the error-free run
  (job 004) is drawn in both panels.  Heights above 1 are the error being modelled.
models: [complete]
time: {end: 0.15}
input: {amplitude: 10, pulse_width: matched}
sweep:
  zip:
    input.width_error: [-0.006, -0.004, -0.002, 0, 0.002, 0.004, 0.006, 0, 0, 0, 0]
    input.height_error: [0, 0, 0, 0, 0, 0, 0, -0.2, -0.1, 0.1, 0.2]
outputs:
  trajectories: true
  figures:
    - {kind: glissade, name: fig-6-4, t_max: 0.12}
    - {kind: metric, name: glissade-width-metrics, x: input.width_error, select: {input.height_error: 0},
       y: [peak_velocity, glissade, overshoot], title: "Pulse-width errors: peak velocity and glissade"}
    - {kind: metric, name: glissade-height-metrics, x: input.height_error, select: {input.width_error: 0},
       y: [peak_velocity, glissade, overshoot], title: "Pulse-height errors: peak velocity and glissade"}
notes: |
  Pulse-width errors change the amplitude with almost the same peak
  velocity; pulse-height errors change the peak velocity markedly. This is
  the thesis's conclusion for figure 6.4: glissadic overshoot with normal peak
  velocity points to a pulse-width error. Heights above {input:pulse_ag}
  (positive height errors) are deliberate.
