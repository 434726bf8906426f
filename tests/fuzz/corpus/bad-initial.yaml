name: initial
title: "misspelt initial state"
input: {initial: equilibrum}
