# Runner tests: enough jobs (400 of both models) to be interrupted mid-run.
name: run-many
title: "runner test: 400 jobs for the interruption test"
time: {end: 0.2, dt: 0.0005}
input: {amplitude: 10, pulse_width: 0.01}
sweep:
  grid:
    input.amplitude: {from: 5, to: 20, steps: 20}
  zip:
    params.M: {from: 0.5, to: 1.5, steps: 20}
outputs:
  trajectories: true
