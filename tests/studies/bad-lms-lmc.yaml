name: lms-lmc
title: "slack length above the linear-elasticity length"
params:
  reduced: {lms: 5.0}
