name: sobol-jobs
title: "a sobol design past max_jobs"
max_jobs: 100
sweep:
  sobol:
    N: 64
    params:
      params.M: {from: 0.5, to: 1.0}
