name: nan
title: "NaN mass"
params:
  M: .nan
