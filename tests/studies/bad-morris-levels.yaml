name: morris-levels
title: "odd Morris levels"
sweep:
  morris:
    trajectories: 10
    levels: 5
    params:
      params.M: {from: 0.5, to: 1.0}
