# Issue 10, item 5 (beyond the paper's Fig. 6): the Persson-Brener prefactor alpha and the friction
# peak against lam up to 100, rolling on the plane at W = 0.1, k = 0.001.  Four speeds a decade from
# the low-speed line to past the peak.  The large-lam cases take seconds to minutes each.
#   rollsweep run configs/alpha-lam.yaml -j 2 && rollsweep fit-alpha results/alpha-lam.h5
#   rollsweep plot alpha-lam results/alpha-lam.h5 -o alpha-lam.png
name: alpha-lam
description: alpha (eqs. 21, 22) and the peak F_T* against lam = 1 to 100, W = 0.1, k = 0.001
grid:
  lam: [1, 2, 3, 5, 10, 20, 30, 50, 100]
  k: 0.001
  W: 0.1
  V0: {logspace: [-3, 3, 25]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/alpha-lam.h5
