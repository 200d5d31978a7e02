"""``python -m rollsweep``: the command line (also what ``python -m mpi4py.futures -m rollsweep`` runs)."""
from .cli import main

if __name__ == "__main__":  # workers of mpi4py.futures and multiprocessing import this module too
    main()
