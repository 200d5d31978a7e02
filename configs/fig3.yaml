# Paper Fig. 3: F_T* against V0 for lam = 0.1, 1, 2, 3 rolling on (W = 0.1) and under
# (W = -0.1) the half-plane, k = 0.001, with the Persson-Brener lines of eqs. 21-22
# (alpha from fit-alpha).  Scalars only.
#   rollsweep run configs/fig3.yaml && rollsweep plot fig3 results/fig3.h5 -o fig3.png
name: fig3
description: F_T* against V0, lam = 0.1, 1, 2, 3, W = +-0.1, k = 0.001
grid:
  lam: [0.1, 1, 2, 3]
  k: 0.001
  W: [0.1, -0.1]
  V0: {logspace: [-3, 3, 61]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/fig3.h5
