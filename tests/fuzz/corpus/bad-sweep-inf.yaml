name: sweep-inf
title: "an infinite value in a sweep list"
sweep:
  grid:
    params.M: [0.5, -.inf]
