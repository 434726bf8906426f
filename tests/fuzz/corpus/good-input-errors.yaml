# width_error and height_error are input: keys like the others (README)
name: input-errors
title: "pulse errors in the base settings"
input:
  amplitude: 10
  width_error: 0.002
  height_error: -0.1
sweep:
  grid:
    input.pulse_width: [0.02, 0.03]
