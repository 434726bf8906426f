name: mass-viscosity
title: "Sensitivity to muscle mass M and muscle viscosity Bpm, 10 deg saccade"
description: >
  A grid over M (0.25-1.5 g) and Bpm (0.01-0.10 gt s/deg, the literature
  range), both models, 10 deg with the 22 ms pulse.  The values are roughly
  log-spaced lists that contain the Table 4.1 values (M = 0.748, Bpm = 0.06),
  so that each parameter can be varied with the other held at its table
  value (select) and the sensitivities d ln(metric)/d ln(parameter) taken by
  centred differences on the non-uniform log grid.  The reduced model has no
  muscle mass: M leaves it unchanged, and Bpm acts only through its globe
  viscosity Bg_reduced = Bg + 2 Bpm (convention 4).
models: [complete, reduced]
time: {end: 0.2}
input: {amplitude: 10, pulse_width: 0.022}
sweep:
  grid:
    params.M: [0.25, 0.35, 0.5, 0.748, 1.0, 1.25, 1.5]
    params.Bpm: [0.01, 0.015, 0.025, 0.04, 0.06, 0.08, 0.1]
outputs:
  trajectories: true
  figures:
    - {kind: trajectory, name: position-vs-M, select: {params.Bpm: 0.06}, model: complete, t_max: 0.1,
       title: "Eye position for muscle mass M (complete model, Bpm 0.06)"}
    - {kind: velocity, name: velocity-vs-M, select: {params.Bpm: 0.06}, model: complete, t_max: 0.1,
       title: "Eye velocity for muscle mass M (complete model, Bpm 0.06)"}
    - {kind: trajectory, name: position-vs-Bpm, select: {params.M: 0.748}, t_max: 0.1, width: 1600,
       title: "Eye position for muscle viscosity Bpm (M 0.748)"}
    - {kind: velocity, name: velocity-vs-Bpm, select: {params.M: 0.748}, t_max: 0.1, width: 1600,
       title: "Eye velocity for muscle viscosity Bpm (M 0.748)"}
    - {kind: metric, name: metrics-vs-M, x: params.M, select: {params.Bpm: 0.06},
       y: [peak_velocity, duration, overshoot, glissade], title: "Saccade metrics vs muscle mass M (Bpm 0.06)"}
    - {kind: metric, name: metrics-vs-Bpm, x: params.Bpm, select: {params.M: 0.748},
       y: [peak_velocity, duration, overshoot, glissade], title: "Saccade metrics vs muscle viscosity Bpm (M 0.748)"}
    - {kind: sensitivity, name: sensitivity-M, x: params.M, select: {params.Bpm: 0.06}, model: complete,
       title: "Normalized sensitivity to muscle mass M (complete model)"}
    - {kind: sensitivity, name: sensitivity-Bpm, x: params.Bpm, select: {params.M: 0.748},
       title: "Normalized sensitivity to muscle viscosity Bpm"}
notes: |
  The reduced model has no muscle mass, so M leaves it unchanged; Bpm reaches
  it only through Bg_reduced = Bg + 2 Bpm. Sensitivity coefficients are d
  ln(metric)/d ln(parameter) by centred differences on the (non-uniform)
  sweep, one-sided at its ends; where a metric is 0 (no overshoot for larger
  Bpm) no coefficient exists and the line stops.
