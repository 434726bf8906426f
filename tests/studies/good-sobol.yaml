name: good-sobol
title: "a small Sobol design with model scoping"
input: {amplitude: 10}
sweep:
  sobol:
    N: 8
    seed: 5
    params:
      params.M: {from: 0.5, to: 1.0}
      params.reduced.Bpm: {from: 0.04, to: 0.08, scale: log}
      input.width_error: {from: -0.002, to: 0.002}
analysis:
  metrics: [duration, peak_velocity]
  bootstrap: 0
  drop_failed: true
