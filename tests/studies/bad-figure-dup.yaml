name: figure-dup
title: "two figures with one name"
outputs:
  figures:
    - {kind: four-panel, name: a}
    - {kind: main-sequence, name: a}
