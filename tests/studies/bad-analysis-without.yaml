name: analysis-without
title: "an analysis without a sensitivity design"
sweep:
  grid:
    input.amplitude: [10, 20]
analysis:
  bootstrap: 100
