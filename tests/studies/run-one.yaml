# Runner tests: one job of the complete model only, no trajectories.
name: run-one
title: "runner test: one job, complete model"
models: [complete]
time: {end: 0.05, dt: 0.0005}
input: {amplitude: 10, pulse_width: 0.01}
