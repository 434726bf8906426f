name: grid-zip
title: "grid 2 x zip 3: zip fastest"
max_jobs: 6
sweep:
  zip:
    params.M: [0.5, 0.6, 0.7]
    params.Bpm: [0.03, 0.04, 0.05]
  grid:
    input.amplitude: [10, 5]
