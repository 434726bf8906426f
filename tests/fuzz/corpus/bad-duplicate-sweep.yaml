name: duplicate-sweep
title: "a path in grid and zip"
sweep:
  grid:
    params.M: [0.5, 1.0]
  zip:
    params.M: [0.7]
