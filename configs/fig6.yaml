# Paper Fig. 6: the PB prefactor alpha against lam at W = +-0.1, k = 0.001.  Scalars only.
#   rollsweep run configs/fig6.yaml && rollsweep plot fig6 results/fig6.h5 -o fig6.png
name: fig6
description: alpha against lam, W = +-0.1, k = 0.001
grid:
  lam: [0.1, 0.2, 0.5, 1, 1.5, 2, 3, 4, 5]
  k: 0.001
  W: [0.1, -0.1]
  V0: {logspace: [-3, 1, 21]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig6.h5
