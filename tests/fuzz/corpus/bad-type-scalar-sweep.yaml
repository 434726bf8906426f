name: scalar-sweep
title: "a sweep entry that is a single value"
sweep:
  grid:
    input.amplitude: 10
