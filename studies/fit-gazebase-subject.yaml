name: fit-gazebase-subject
title: "GazeBase subject fit: Fmax and tau_act shared across the saccades"
description: >
  The labelled saccades of the shipped GazeBase excerpt (EyeLink 1000, 1 kHz,
  CC BY 4.0, see tests/data/gazebase/README.md) fitted as one subject: the
  plant's Fmax and tau_act common to every saccade, each saccade keeping its
  own pulse height, pulse width, amplitude and onset.  Pulse height at most 1:
  the plant has to supply what the 30 deg saccades need.
models: [complete, reduced]
fit:
  recording:
    file: ../tests/data/gazebase/hss-excerpt.csv
    time: n
    time_unit: ms
    x: x
    validity: val
  labels: {column: lab, saccade: 2}
  shared: [params.Fmax, params.tau_act]
outputs:
  figures:
    - {kind: fit-overlay, name: fit-overlay}
    - {kind: fit-main-sequence, name: fit-main-sequence}
    - {kind: fit-params, name: fit-params}
