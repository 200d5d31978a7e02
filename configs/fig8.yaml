# Paper Fig. 8: the contact width 2A (distance between the tensile-stress peaks) at the
# pull-off load against V0, k = 0.001, lam = 1, 2, 3.  Pull-off cases are the costliest
# (each finds the fold of W on every mesh): a few minutes on 2 cores.  Scalars only.
#   rollsweep run configs/fig8.yaml && rollsweep plot fig8 results/fig8.h5 -o fig8.png
name: fig8
description: contact width at pull-off against V0, lam = 1, 2, 3, k = 0.001
grid:
  lam: [1, 2, 3]
  k: 0.001
  W: pulloff
  V0: {logspace: [-3, 3, 13]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig8.h5
