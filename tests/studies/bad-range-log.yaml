name: range-log
title: "a log range from zero"
sweep:
  grid:
    params.Bpm: {from: 0, to: 0.1, steps: 4, scale: log}
