# Runner tests: a small sweep of both models, trajectories on.
name: run-basic
title: "runner test: 6 short jobs of both models"
time: {end: 0.05, dt: 0.0005}
input: {amplitude: 10, pulse_width: 0.01}
sweep:
  grid:
    input.amplitude: [5, 10, 15]
  zip:
    params.M: [0.5, 1.0]
outputs:
  trajectories: true
