name: sens-kill
title: "a Sobol design long enough to kill for the determinism tests (tests/cli_sens.sh)"
input: {amplitude: 10, pulse_width: 0.022}
solver: {rtol: 1e-6}
sweep:
  sobol:
    N: 64
    seed: 7
    params:
      params.M: {from: 0.6, to: 0.9}
      params.Bpm: {from: 0.045, to: 0.075, scale: log}
      input.width_error: {from: -0.002, to: 0.002}
analysis:
  metrics: [peak_velocity, overshoot]
  bootstrap: 200
