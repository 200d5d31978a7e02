# Barquins' inclined-plane experiment (the paper's Fig. 1b): the steady rolling speed of a cylinder
# of R = 1 cm and f = 2 N/m on and under a rubber plane (E0 = 1 MPa, E_inf = 1 GPa, tau = 10 ms,
# dgamma = 0.05 J/m^2, sigma0 = 60 kPa, so lam = 2.9), inclined at 0.5 to 30 degrees.
#   rollsweep run configs/incline.yaml -j 2 && rollsweep plot fig1b results/incline.h5 -o fig1b.png
name: incline
description: steady rolling speed against the inclination, f = 2 N/m, on and under the plane
incline: {unstable: true}
physical: {R: 0.01, E0: 1e6, Einf: 1e9, nu: 0.5, tau: 0.01, dgamma: 0.05, sigma0: 6e4}
grid:
  weight: 2
  side: ["on", under]
  angle: {logspace: [-0.30103, 1.4771213, 10]}
solver: {tol: 1e-3}
output: results/incline.h5
