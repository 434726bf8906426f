name: negative-mass
title: "negative muscle mass"
params:
  M: -0.5
