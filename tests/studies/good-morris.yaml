name: good-morris
title: "a small Morris design with a selection pool"
sweep:
  morris:
    trajectories: 4
    levels: 4
    pool: 8
    seed: 2
    params:
      params.complete.M: {from: 0.5, to: 1.0}
      params.Bpm: {from: 0.04, to: 0.08}
