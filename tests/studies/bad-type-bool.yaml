name: bool
title: "yes is not a YAML 1.2 boolean"
outputs:
  trajectories: yes
