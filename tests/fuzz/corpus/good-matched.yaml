name: matched-reduced
title: "matched pulse width, reduced model only"
models: [reduced]
time: {end: 0.3, dt: 0.0005}
solver: {rtol: 1e-7, atol: 1e-8}
params:
  complete: {M: 0.5}
  Bpm: 0.05
input:
  amplitude: 15
  pulse_width: matched
  initial: equilibrium
