name: global-sensitivity
title: "Global sensitivity (Sobol): 17 plant parameters +-25 % (ktl +-20 %) and the pulse width error, 10 deg"
description: >
  Sobol' indices (Saltelli's design, N = 512 base rows, D = 18: 10,240 jobs)
  of peak velocity, duration, overshoot and glissade of a 10 deg saccade with
  the 22 ms pulse, for both models.  Seventeen plant parameters of Table 4.1
  vary log-uniformly over +-25 % of their table values at once: the masses
  (Jg, M), viscosities (Bg, Bpm), elasticities (Kg, kpm, kml, kme), Fmax,
  Vmax, the force-length width w, the tendon constants ks, ktl (+-20 %),
  Ftc and lts, and the activation time constants; plus a pulse width error
  of +-2 ms.  params.derive_tendon is on: kte = (ks - ktl)/Ftc and ltc = lts
  + ln(ks/ktl)/(kte G) follow the others (spec section 2), so lt(Ft) stays
  continuous at Ftc in every row (varied alone, ktl or Ftc make it jump
  and the reduced model refuses).  ktl varies over +-20 % because at +-25 %
  its top (1.875) meets the bottom of ks, where kte = 0 and the tendon has
  no exponential part (the Morris grid samples that corner).  lts has
  indices of rounding size (ST 3e-14 at most): the slack length moves the
  tendon and the path at primary position (ltmp = lmp + lt(Ft0),
  convention 2) together, so no force or state changes.  Held at their
  table values: the geometry (r, lmp, lopt, lms, lmc), Fmc, a0, Ft0 and c
  (derive_passive stays off: no muscle reaches lmc in a 10 deg saccade, so
  the passive knee is never crossed, and kme varies on its own).
  solver.rtol 1e-5, the default: every run of both models is ok, and
  against rtol 1e-9 the indices move by at most 0.023 of their 95 %
  half-intervals, none at two decimals.  The
  reduced model has no muscle mass (M leaves it unchanged: its indices are
  exactly 0) and sees Bpm through its globe viscosity Bg_reduced = Bg + 2 Bpm
  (convention 4).
notes: |
  S1 is the share of the output's variance that a parameter explains alone,
  ST the share it takes part in (alone and through interactions); the
  whiskers are 95 % bootstrap intervals over the 512 base rows.  ST - S1 is
  the interaction share.  The convergence figure shows ST against the
  number of base rows, from prefixes of the same sample: the complete
  model's duration (a threshold crossing) is the slowest to settle.

  kte and ltc are not varied: with params.derive_tendon they follow ks,
  ktl, Ftc and lts, so their effect is in those four.  lts and kpm sit at
  the bottom with indices of rounding size or exactly 0 (see the
  description).
models: [complete, reduced]
max_jobs: 12000
time: {end: 0.2}
solver: {rtol: 1e-5}
input: {amplitude: 10, pulse_width: 0.022}
params: {derive_tendon: true}   # kte, ltc follow ks, ktl, Ftc, lts (spec section 2)
sweep:
  sobol:
    N: 512
    second_order: false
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
    - {kind: sobol, name: sobol-indices, title: "Sobol indices (S1, ST, 95 % intervals) of a 10 deg saccade, 18 parameters"}
    - {kind: sobol-convergence, name: sobol-convergence, title: "Total-order indices against the base rows N (prefixes of one sample)"}
