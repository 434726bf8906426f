name: range-missing
title: "a range without steps"
sweep:
  grid:
    params.M: {from: 0.5, to: 1}
