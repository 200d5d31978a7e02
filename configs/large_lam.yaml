# Issue 10's table: the BEM at large lam (10 to 100), k = 0.001, on the plane at W = 0.1 and 1
# and at the pull-off, over five decades of V0.  The loaded cases take seconds to minutes each
# (the continuation in lam follows the contact edges); the pull-offs are the costliest.
#   rollsweep run configs/large_lam.yaml -j 2 && rollsweep info results/large_lam.h5
name: large_lam
description: F_T* at lam = 10 to 100, k = 0.001, W = 0.1, 1 and pull-off, V0 = 1e-3 to 1e3
grid:
  - {lam: [10, 20, 30, 50, 100], k: 0.001, W: [0.1, 1], V0: [0.001, 0.1, 1, 10, 1000]}
  - {lam: [10, 20, 30, 50, 100], k: 0.001, W: pulloff, V0: [0.001, 0.1, 1, 10, 1000]}
solver: {tol: 1e-3}
store: {fields: []}
output: results/large_lam.h5
