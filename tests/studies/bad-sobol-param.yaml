name: sobol-param
title: "an unknown parameter"
sweep:
  sobol:
    N: 8
    params:
      params.M: {from: 0.5, to: 1.0}
      params.reduced.Bpn: {from: 0.04, to: 0.08}
