name: typo-model-param
title: "unknown parameter of one model"
params:
  complete: {M: 0.5, Mm: 1}
