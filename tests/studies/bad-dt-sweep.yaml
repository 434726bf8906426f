name: dt-sweep
title: "the second job's dt is larger than time.end"
sweep:
  grid:
    input.amplitude: [10, 20]
    time.dt: [0.001, 0.5]
