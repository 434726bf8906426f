name: typo-range
title: "range with a misspelt key"
sweep:
  zip:
    params.M: {from: 0.25, to: 1.5, step: 6}
