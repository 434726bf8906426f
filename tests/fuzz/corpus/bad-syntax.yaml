name: syntax
title: "an unclosed flow sequence"
models: [complete, reduced
time: {end: 0.2}
