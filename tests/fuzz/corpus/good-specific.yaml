name: specific-wins
title: "a per-model path wins over a both-model one, whatever the order"
params:
  reduced: {Bpm: 0.09}
  Bpm: 0.07
sweep:
  grid:
    params.complete.Bpm: [0.02]
    params.Bpm: [0.05, 0.06]
