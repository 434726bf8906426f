# 1,000 jobs of both models, default settings otherwise, no trajectories,
# no figures: the runner benchmark of issue 3 (<= 2 s wall on 2 cores).
name: bench-jobs-1000
title: "Benchmark: 1,000 jobs, both models"
models: [complete, reduced]
input: {pulse_width: 0.022}
sweep:
  grid:
    input.amplitude: {from: 2, to: 20, steps: 50}
    params.M: {from: 0.25, to: 1.5, steps: 20, scale: log}
