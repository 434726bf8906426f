name: eye3d
title: "The eye in 3-D: figures 2.1 and 2.2, and a 10 deg saccade of both models"
description: >
  Figure 2.1 (the globe with the medial and lateral rectus, at primary
  position, to scale from the plant's parameters: globe radius r and the
  muscle paths ltmp), figure 2.2 (the mechanical schematic of the plant,
  with the Table 4.1 values beside its elements), and the 10 deg saccade
  of the complete and the reduced model side by side in 3-D: 25 frames
  over the first 100 ms played at a tenth of real time, the muscles
  coloured by activation, the position and velocity traces under the eyes.
models: [complete, reduced]
time: {end: 0.12}
input: {amplitude: 10, pulse_width: 0.022}
outputs:
  trajectories: false
  figures:
    - {kind: eye3d, name: fig-2-1, title: "Globe with medial and lateral rectus muscles"}
    - {kind: plant-schematic, name: fig-2-2, values: true, title: "The eye plant model"}
    - {kind: eye3d-animation, name: saccade-10deg-3d, t_max: 0.1,
       title: "10 deg saccade, complete and reduced models"}
    - {kind: eye3d, name: saccade-10deg-at-20ms, time: 0.02, color: force, t_max: 0.1,
       title: "10 deg saccade at 20 ms, tendon force"}
