name: dt
title: "dt larger than the run"
time:
  end: 0.01
  dt: 0.1
