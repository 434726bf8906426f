name: figure-kind
title: "a figure without a kind"
outputs:
  figures:
    - {kind: four-panel, name: a}
    - {name: b, select: {input.amplitude: 10}}
