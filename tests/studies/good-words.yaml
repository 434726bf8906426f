name: words
title: "words in sweep lists"
sweep:
  grid:
    input.pulse_width: [matched, 0.03]
    input.initial: [thesis, 'equilibrium']
