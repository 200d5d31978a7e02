# The README's main job: rolling friction F_T* against speed V0, rolling on (W > 0)
# and under (W < 0) the half-plane, from weak (lam = 0.1) to strong (lam = 3)
# adhesion: a small version of the paper's Fig. 3, 56 cases, about 4 s on 2 cores.
#   rollsweep run configs/quick.yaml && rollsweep info results/quick.h5
name: quick
description: F_T* against V0 on and under the half-plane, lam = 0.1 to 3, k = 0.001
grid:
  lam: [0.1, 1, 2, 3]
  k: 0.001
  W: [0.1, -0.1]
  V0: {logspace: [-3, 3, 7]}
solver: {tol: 1e-3}
store: {fields: [P, U]}
output: results/quick.h5
