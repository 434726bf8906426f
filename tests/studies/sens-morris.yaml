name: sens-morris
title: "a small Morris design (tests/cli_sens.sh)"
input: {amplitude: 10, pulse_width: 0.022}
solver: {rtol: 1e-6}
sweep:
  morris:
    trajectories: 6
    pool: 12
    seed: 3
    params:
      params.M: {from: 0.6, to: 0.9}
      params.Bpm: {from: 0.045, to: 0.075, scale: log}
      input.width_error: {from: -0.002, to: 0.002}
analysis:
  metrics: [peak_velocity, duration]
  bootstrap: 100
