name: zip-list-lengths
title: "zip lists of different lengths"
sweep:
  zip:
    input.amplitude: [5, 10, 20]
    params.M: [0.5, 1]
