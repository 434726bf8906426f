name: typo-param
title: "unknown parameter"
params:
  Bpm: 0.06
  Bmp: 0.07
