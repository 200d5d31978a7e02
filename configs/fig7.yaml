# Paper Fig. 7: the PB prefactor alpha against 1/k at W = 0.1 for lam = 0.1, 1, 3.  Scalars only.
#   rollsweep run configs/fig7.yaml && rollsweep plot fig7 results/fig7.h5 -o fig7.png
name: fig7
description: alpha against 1/k, W = 0.1, lam = 0.1, 1, 3
grid:
  lam: [0.1, 1, 3]
  k: [0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 0.0001]
  W: 0.1
  V0: {logspace: [-3, 1, 21]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig7.h5
