name: global-sensitivity-morris
title: "Morris screening: 17 plant parameters +-25 % (ktl +-20 %) and the pulse width error, 10 deg"
description: >
  The Morris elementary-effects screening of the same 18 parameters and
  ranges as studies/global-sensitivity.yaml (the Sobol study), with
  params.derive_tendon on as there (kte and ltc follow ks, ktl, Ftc and
  lts; ktl over +-20 %, below ks): 50 trajectories on a 4-level grid,
  chosen from a pool of 200 for spread (Campolongo 2007), 950 jobs.  mu*
  (mean absolute elementary effect, with a 95 % bootstrap interval) ranks
  the parameters; sigma large against mu* flags nonlinearity or
  interactions.  Elementary effects are in output units per unit of a
  parameter's (log) range.  solver.rtol 1e-5, the default: every run ok.
models: [complete, reduced]
time: {end: 0.2}
solver: {rtol: 1e-5}
input: {amplitude: 10, pulse_width: 0.022}
params: {derive_tendon: true}   # kte, ltc follow ks, ktl, Ftc, lts (spec section 2)
sweep:
  morris:
    trajectories: 50
    levels: 4
    pool: 200
    seed: 1
    params:
      params.Jg: {from: 4.5e-05, to: 7.5e-05, scale: log}   # globe inertia, 6e-05
      params.M: {from: 0.561, to: 0.935, scale: log}   # muscle mass, 0.748
      params.Bg: {from: 0.01185, to: 0.01975, scale: log}   # globe viscosity, 0.0158
      params.Bpm: {from: 0.045, to: 0.075, scale: log}   # passive muscle viscosity, 0.06
      params.Kg: {from: 0.5925, to: 0.9875, scale: log}   # globe elasticity, 0.79
      params.kpm: {from: 0.675, to: 1.125, scale: log}   # linear passive muscle elasticity, 0.9
      params.kml: {from: 0.0945, to: 0.1575, scale: log}   # minimum passive muscle elasticity, 0.126
      params.kme: {from: 0.029025, to: 0.048375, scale: log}   # passive muscle exponential shape, 0.0387
      params.Fmax: {from: 75, to: 125, scale: log}   # maximum isometric force, 100
      params.Vmax: {from: 4266.75, to: 7111.25, scale: log}   # maximum muscle velocity, 5689
      params.w: {from: 0.375, to: 0.625, scale: log}   # force-length width, 0.5
      params.ks: {from: 1.875, to: 3.125, scale: log}   # linear tendon elasticity, 2.5
      params.ktl: {from: 1.2, to: 1.8, scale: log}   # minimum tendon elasticity, 1.5 (+-20 %: below ks)
      params.Ftc: {from: 22.5, to: 37.5, scale: log}   # force where tendon elasticity becomes linear, 30
      params.lts: {from: 0.15, to: 0.25, scale: log}   # tendon slack length, 0.2
      params.tau_act: {from: 0.00675, to: 0.01125, scale: log}   # activation time constant, 0.009
      params.tau_deact: {from: 0.00405, to: 0.00675, scale: log}   # deactivation time constant, 0.0054
      input.width_error: {from: -0.002, to: 0.002}   # pulse width error (s), 22 ms pulse
analysis:
  metrics: [peak_velocity, duration, overshoot, glissade]
  bootstrap: 1000
  confidence: 0.95
outputs:
  figures:
    - {kind: morris, name: morris-screening, title: "Morris screening of a 10 deg saccade: mu* against sigma, 18 parameters"}
