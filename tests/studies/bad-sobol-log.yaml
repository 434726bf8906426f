name: sobol-log
title: "a log range through zero"
sweep:
  sobol:
    N: 8
    params:
      input.width_error: {from: -0.002, to: 0.002, scale: log}
