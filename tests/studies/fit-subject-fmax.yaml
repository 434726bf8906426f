# Fit tests (cli_fit_study.sh, cli_fit_jobs.sh): a subject fit of the complete
# model, Fmax shared, on the GazeBase excerpt (CC BY 4.0, see
# tests/data/gazebase/README.md).
name: sub
title: shared Fmax
models: [complete]
fit:
  recording: {file: ../data/gazebase/hss-excerpt.csv, time: n, time_unit: ms, x: x}
  labels: {column: lab, saccade: 2}
  shared: [params.Fmax]
