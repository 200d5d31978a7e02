# Paper Fig. 5: the PB prefactor alpha against the load W for lam = 0.1, 1, 3, k = 0.001.
# alpha comes from fits of F_T*(V0) over the low and intermediate regimes, so each
# (lam, W) needs a V0 sweep up to just past the friction peak.  Scalars only.
#   rollsweep run configs/fig5.yaml && rollsweep plot fig5 results/fig5.h5 -o fig5.png
name: fig5
description: alpha against W, lam = 0.1, 1, 3, k = 0.001
grid:
  lam: [0.1, 1, 3]
  k: 0.001
  W: [-0.3, -0.1, -0.03, 0.03, 0.1, 0.3, 1]
  V0: {logspace: [-3, 1, 21]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig5.h5
