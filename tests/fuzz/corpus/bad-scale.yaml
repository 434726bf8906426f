name: scale
title: "an unknown scale"
sweep:
  grid:
    params.M: {from: 0.5, to: 1, steps: 3, scale: logarithmic}
