name: saccades
title: "10 and 25 deg saccades, complete and reduced models (figures 6.1-6.3)"
description: >
  Two jobs zipped over amplitude and pulse width: 10 deg with the 22 ms pulse
  of convention 6 (Clark's 20-25 ms), 25 deg with the matched width (the eye
  lands on the target).  Both models each.  Figures 6.1 (complete, 10 deg),
  6.2 (reduced, 10 deg), 6.3 (complete, 25 deg), the reduced 25 deg beside
  them, and overlays of both models.
models: [complete, reduced]
time: {end: 0.2}
sweep:
  zip:
    input.amplitude: [10, 25]
    input.pulse_width: [0.022, matched]
outputs:
  trajectories: true
  figures:
    - {kind: four-panel, name: fig-6-1, select: {input.amplitude: 10}, model: complete, t_max: 0.1,
       title: "Complete model simulation - 10 deg saccade"}
    - {kind: four-panel, name: fig-6-2, select: {input.amplitude: 10}, model: reduced, t_max: 0.1,
       title: "Reduced model simulation - 10 deg saccade"}
    - {kind: four-panel, name: fig-6-3, select: {input.amplitude: 25}, model: complete, t_max: 0.15,
       title: "Complete model simulation - 25 deg saccade"}
    - {kind: four-panel, name: reduced-25deg, select: {input.amplitude: 25}, model: reduced, t_max: 0.15,
       title: "Reduced model simulation - 25 deg saccade"}
    - {kind: trajectory, name: position-both-models, t_max: 0.15,
       title: "Eye position, both models, 10 and 25 deg"}
    - {kind: velocity, name: velocity-both-models, t_max: 0.15,
       title: "Eye velocity, both models, 10 and 25 deg"}
    - {kind: phase, name: phase-both-models, title: "Phase portraits, both models"}
    - {kind: force, name: force-10deg-both-models, select: {input.amplitude: 10}, t_max: 0.1,
       title: "Tendon forces, 10 deg, both models"}
notes: |
  As the thesis says (chapter 6), the reduced model is over-damped: without
  muscle mass and muscle viscosity its globe viscosity is raised (Bg_reduced =
  Bg + 2 Bpm, convention 4), so its phase portrait is flatter and its peak
  velocity lower than the complete model's. The
  {value:amplitude_target:job=001} deg runs use the
  {value:pulse_width:job=001|ms} ms pulse of convention 6 (Clark's 20-25 ms);
  they end slightly short of the target and drift on (a glissade), which the
  matched width would remove. The {value:amplitude_target:job=002} deg runs
  use the matched width.

  Peak velocity is the same for {value:amplitude_target:job=001} and
  {value:amplitude_target:job=002} deg: the pulse height is fixed at
  {input:pulse_ag} and the velocity peaks before either pulse ends,
  so a larger saccade is only a longer one (the thesis notes the unrealistic
  flatness of the {value:amplitude_target:job=002} deg phase portrait).
