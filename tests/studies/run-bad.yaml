# Runner tests: a study with an unknown parameter on line 6 (exit 2, nothing created).
name: run-bad
title: "runner test: a bad study"
time: {end: 0.05, dt: 0.0005}
params:
  Mass: 0.5
