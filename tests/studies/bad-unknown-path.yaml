name: typo-path
title: "unknown sweep path"
sweep:
  grid:
    input.amplitud: [10, 20]
