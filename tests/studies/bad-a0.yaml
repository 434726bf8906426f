name: a0
title: "tonic activation outside [0, 1]"
params:
  complete:
    a0: 1.5
