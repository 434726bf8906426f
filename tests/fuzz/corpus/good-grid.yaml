name: grid-2x3
title: "grid of 2 amplitudes x 3 masses"
sweep:
  grid:
    input.amplitude: [5, 10]
    params.M: [0.5, 0.75, 1.0]
