name: zip-lengths
title: "zip entries of different lengths"
sweep:
  zip:
    params.M:   {from: 0.25, to: 1.5, steps: 6}
    params.Bpm: {from: 0.01, to: 0.10, steps: 5, scale: log}
