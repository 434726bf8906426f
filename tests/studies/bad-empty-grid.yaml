name: empty-grid
title: "an empty grid"
sweep:
  grid: {}
