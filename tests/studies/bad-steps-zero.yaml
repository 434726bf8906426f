name: steps-zero
title: "zero steps"
sweep:
  grid:
    params.M: {from: 0.5, to: 1, steps: 0}
