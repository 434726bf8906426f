name: muscle-curves
title: "Constitutive curves of muscle and tendon (figures 3.1, 3.2, 3.4, 3.5)"
description: >
  The force-length, force-velocity, tendon and passive-muscle curves of spec
  section 3, computed from the Table 4.1 parameters directly.  The single job
  is a token 30 ms run: the curves need no simulation.
models: [complete]
time: {end: 0.03, dt: 0.001}
outputs:
  figures:
    - {kind: curves, name: fig-3-1, which: force-length}
    - {kind: curves, name: fig-3-2, which: force-velocity}
    - {kind: curves, name: fig-3-4, which: tendon}
    - {kind: curves, name: fig-3-5, which: passive}
notes: |
  The curves are computed from Table 4.1 directly. With the printed values
  Fpe(lmp) is {relation:Fpe(lmp):derived|2f} gt, not the
  {relation:Fpe(lmp):printed} gt the thesis states, and the initial active
  force is {relation:Fact(lmp):derived|2f} gt, not
  {relation:Fact(lmp):printed} gt (see the residuals below); the table is
  kept as printed.
