name: fit-gazebase
title: "GazeBase saccades fitted by both models (controller per saccade)"
description: >
  Every labelled saccade of the shipped GazeBase excerpt (EyeLink 1000, 1 kHz,
  CC BY 4.0, see tests/data/gazebase/README.md) fitted by the complete and the
  reduced model: pulse height, pulse width, amplitude and onset free, the plant
  at Table 4.1.  Pulse height up to 1.5, so that the saccades that need more
  than the maximum firing rate say so instead of stopping at 1.
models: [complete, reduced]
fit:
  recording:
    file: ../tests/data/gazebase/hss-excerpt.csv
    time: n
    time_unit: ms
    x: x
    y: y
    validity: val
    target: xT
  labels: {column: lab, saccade: 2}
  free:
    input.pulse_ag: [0.05, 1.5]
    input.pulse_width: null
    input.amplitude: null
    input.pulse_onset: null
outputs:
  figures:
    - {kind: fit-overlay, name: fit-overlay}
    - {kind: fit-main-sequence, name: fit-main-sequence}
    - {kind: fit-params, name: fit-params}
