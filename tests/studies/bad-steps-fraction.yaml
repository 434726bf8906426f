name: steps-fraction
title: "a fractional number of steps"
sweep:
  grid:
    params.M: {from: 0.5, to: 1, steps: 2.5}
