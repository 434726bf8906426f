name: amplitude-sweep-range
title: "an amplitude outside [-60, 60] in a sweep"
sweep:
  zip:
    input.amplitude: {from: 10, to: 70, steps: 4}
