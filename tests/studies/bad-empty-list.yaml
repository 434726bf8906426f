name: empty-list
title: "a sweep over nothing"
sweep:
  grid:
    input.amplitude: []
