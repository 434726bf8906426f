name: sobol-with-grid
title: "a sobol design beside a grid"
sweep:
  grid:
    input.amplitude: [10, 20]
  sobol:
    N: 8
    params:
      params.M: {from: 0.5, to: 1.0}
