# The example of issue 3, in full.
name: amplitude-sweep            # out/amplitude-sweep/
title: "10 vs 25 deg saccades, complete and reduced model"
description: "free text"
models: [complete, reduced]
time: {end: 0.2, dt: 0.0001}
solver: {rtol: 1e-8, atol: 1e-9}
params:
  Bpm: 0.06
  complete: {M: 0.5}
  reduced: {Bg_reduced: 0.2}
input: {amplitude: 10, pulse_width: 0.022}
sweep:
  grid:
    input.amplitude: [10, 25]
  zip:
    params.M:   {from: 0.25, to: 1.5, steps: 6}
    params.Bpm: {from: 0.01, to: 0.10, steps: 6, scale: log}
max_jobs: 10000
outputs:
  trajectories: true
  figures:
    - {kind: four-panel, name: fig-6-1, select: {input.amplitude: 10}, models: [complete]}
    - kind: main-sequence
      name: main-seq
      title: "Peak velocity against amplitude"
