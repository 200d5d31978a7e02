# Paper Fig. 2: pressure P(X) and the friction integrand -P dU/dX for lam = 3 and 0.1,
# W = +-0.1, V0 = 1 and 100, k = 0.001.  Fields P and U are what the figure draws.
#   rollsweep run configs/fig2.yaml && rollsweep plot fig2 results/fig2.h5 -o fig2.png
name: fig2
description: pressure and -P dU/dX, lam = 3 and 0.1, W = +-0.1, V0 = 1 and 100, k = 0.001
grid:
  lam: [0.1, 3]
  k: 0.001
  W: [0.1, -0.1]
  V0: [1, 100]
solver: {tol: 1e-3}
store: {fields: [P, U]}
output: results/fig2.h5
