name: activation
title: "Neural pulse-step and muscle activation, 10 deg saccade (figure 3.3)"
description: >
  Agonist and antagonist innervation (the pulse-step n) and activation (a,
  first-order with tau_act = 9 ms, tau_deact = 5.4 ms) for a typical 10 deg
  saccade of the complete model with the 22 ms pulse of convention 6.
models: [complete]
time: {end: 0.1}
input: {amplitude: 10, pulse_width: 0.022}
outputs:
  trajectories: true
  figures:
    - {kind: activation, name: fig-3-3, title: "Agonist and antagonist activation, 10 deg saccade"}
