name: zip-4
title: "amplitude and passive viscosity advance together"
input: {amplitude: 5}
sweep:
  zip:
    input.amplitude: [10, 15, 20, 25]
    params.Bpm: {from: 0.02, to: 0.08, steps: 4}
