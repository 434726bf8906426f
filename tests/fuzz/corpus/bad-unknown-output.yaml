name: unknown-output
title: "misspelt output"
outputs:
  trajectory: true
