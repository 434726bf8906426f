name: range-initial
title: "a range over words"
sweep:
  grid:
    input.initial: {from: 0, to: 1, steps: 2}
