name: sobol-n
title: "a sobol N of 0"
sweep:
  sobol:
    N: 0
    params:
      params.M: {from: 0.5, to: 1.0}
