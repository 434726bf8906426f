name: analysis-metric
title: "a metric that does not exist"
sweep:
  morris:
    trajectories: 4
    params:
      params.M: {from: 0.5, to: 1.0}
analysis:
  metrics: [peak_velocity, peak_speed]
