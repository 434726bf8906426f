name: analysis-confidence
title: "a confidence of 1"
sweep:
  sobol:
    N: 8
    params:
      params.M: {from: 0.5, to: 1.0}
analysis:
  confidence: 1
