name: sobol-range
title: "a sobol range with from >= to"
sweep:
  sobol:
    N: 8
    params:
      params.M: {from: 0.5, to: 1.0}
      params.Bpm: {from: 0.08, to: 0.08}
