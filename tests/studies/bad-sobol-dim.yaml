name: sobol-dim
title: "21 parameters: more than a sobol design takes"
sweep:
  sobol:
    N: 8
    params:
      params.Jg: {from: 1, to: 2}
      params.Bg: {from: 1, to: 2}
      params.Kg: {from: 1, to: 2}
      params.Bpm: {from: 1, to: 2}
      params.M: {from: 1, to: 2}
      params.Fmax: {from: 1, to: 2}
      params.kme: {from: 1, to: 2}
      params.kpm: {from: 1, to: 2}
      params.kml: {from: 1, to: 2}
      params.Fmc: {from: 1, to: 2}
      params.w: {from: 1, to: 2}
      params.Vmax: {from: 1, to: 2}
      params.ks: {from: 1, to: 2}
      params.ktl: {from: 1, to: 2}
      params.kte: {from: 1, to: 2}
      params.lts: {from: 1, to: 2}
      params.ltc: {from: 1, to: 2}
      params.Ftc: {from: 1, to: 2}
      params.tau_act: {from: 1, to: 2}
      params.tau_deact: {from: 1, to: 2}
      input.width_error: {from: -0.001, to: 0.001}
