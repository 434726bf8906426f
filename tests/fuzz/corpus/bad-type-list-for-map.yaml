name: list-map
title: "a list where a mapping is needed"
time: [0.2, 0.0001]
