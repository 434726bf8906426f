name: quoted-width
title: "a quoted number where words are allowed"
sweep:
  grid:
    input.pulse_width: [0.02, "0.025"]
