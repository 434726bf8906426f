name: pulse-zero
title: "a pulse of zero width"
input: {amplitude: 10, pulse_width: 0}
