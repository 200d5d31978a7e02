# Paper Fig. 8: the contact width 2A (distance between the tensile-stress peaks) near
# pull-off against V0, k = 0.001, lam = 1, 2, 3.  The paper's "normal load set to pull-off
# value" is read two ways: the speed-dependent pull-off load itself (W: pulloff, the
# costliest cases: each finds the fold of W on every mesh) and a fixed tensile load
# W = -1.5, about 0.9 of the relaxed pull-off of these lam.  A few minutes on 2 cores.
#   rollsweep run configs/fig8.yaml && rollsweep plot fig8 results/fig8.h5 -o fig8.png
name: fig8
description: contact width near pull-off against V0, lam = 1, 2, 3, k = 0.001
grid:
  - {lam: [1, 2, 3], k: 0.001, W: pulloff, V0: {logspace: [-3, 3, 13]}}
  - {lam: [1, 2, 3], k: 0.001, W: -1.5, V0: {logspace: [-3, 3, 13]}}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig8.h5
