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
notes: |
  Activation follows innervation with tau_act = {param:tau_act|ms} ms during
  the pulse and tau_deact = {param:tau_deact|ms} ms after it (convention 1,
  Enderle & Zhou 2010; the thesis gives no values). The initial activation
  {param:a0} is the thesis's a0, which is not exactly at rest (convention 5).
