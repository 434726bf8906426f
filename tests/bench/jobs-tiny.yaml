# 10,000 jobs that do almost nothing (1 ms of one model on a coarse grid):
# what remains of the wall time is the runner's own cost per job.
name: bench-jobs-tiny
title: "Benchmark: runner overhead per job"
models: [complete]
max_jobs: 10000
time: {end: 0.001, dt: 0.0005}
input: {pulse_width: 0.0005}
sweep:
  grid:
    input.amplitude: {from: 1, to: 10, steps: 100}
    params.M: {from: 0.25, to: 1.5, steps: 100}
