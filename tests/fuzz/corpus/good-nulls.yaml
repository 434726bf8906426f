name: nulls
title: empty optional sections are fine
description:
time:
solver: {}
params:
  complete:
input:
outputs:
