name: max-jobs
title: "12 jobs, but at most 10"
max_jobs: 10
sweep:
  grid:
    input.amplitude: [5, 10, 15]
    params.M: {from: 0.5, to: 1.0, steps: 4}
