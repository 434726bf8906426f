name: many
title: "1000 jobs: ids of four digits"
sweep:
  grid:
    params.M: {from: 0.5, to: 1.0, steps: 1000}
