"""The discretised problem: materials, the influence kernel, meshes, the BEM equations with Newton's method,
continuation through the folds of W(Delta), and what is measured on a solution (contact edges, mesh features).

Nothing here knows of tolerances or error estimates; that is :mod:`rollsweep.solvers`.
"""
