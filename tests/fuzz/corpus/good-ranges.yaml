name: ranges
title: "linear and log ranges, and a range of one step"
sweep:
  grid:
    params.Kg: {from: 0.5, to: 0.5, steps: 1}
  zip:
    params.M: {from: 0.1, to: 0.3, steps: 3, scale: linear}
    params.Bpm: {from: 0.001, to: 0.1, steps: 3, scale: log}
