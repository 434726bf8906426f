name: pulse-long
title: "a pulse longer than the run"
time: {end: 0.2}
input: {pulse_width: 0.5}
