name: inf
title: "infinite amplitude"
input:
  amplitude: .inf
