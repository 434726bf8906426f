name: duplicate
title: "a key given twice"
params:
  M: 0.5
  Bpm: 0.06
  M: 0.6
