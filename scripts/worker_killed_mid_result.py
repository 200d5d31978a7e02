"""A local worker killed while it writes a result: does the pool notice, and does the process exit?

CPython's ProcessPoolExecutor notices a dead worker by itself, except one killed
part-way through sending its result: its manager thread then waits for the rest
of the message, no future completes, and the interpreter hangs at exit joining
that thread.  :meth:`rollsweep.sweeps.executors.ProcessPool.check_workers`
(called by the sweep driver whenever a poll finds nothing finished) raises
BrokenProcessPool instead, and ``abort`` releases the blocked thread.

The task returns a large result and the worker is killed ``--delay`` seconds
after it starts to return it.  Measured on the 2-core machine (400 MB result):

    python scripts/worker_killed_mid_result.py --delay 0.6            # detected: ... exit code -9, exits
    python scripts/worker_killed_mid_result.py --delay 0.6 --no-check  # no future completes within 10 s
    python scripts/worker_killed_mid_result.py --delay 0.1            # killed before writing: the pool sees it

A shorter delay kills the worker before it writes; a longer one after it wrote.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import multiprocessing
import os
import signal
import tempfile
import time

from rollsweep.sweeps.executors import ProcessPool


def large_result(marker, size):
    """``size`` bytes, after touching ``marker`` (the parent's cue that the worker is about to return)."""
    data = b"x" * size
    open(marker, "w").close()
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--delay", type=float, default=0.6, help="seconds between the cue and the kill")
    ap.add_argument("--size", type=int, default=400_000_000, help="bytes of the result")
    ap.add_argument("--no-check", action="store_true", help="do not call check_workers (the executor alone)")
    args = ap.parse_args()
    marker = os.path.join(tempfile.mkdtemp(), "returning")
    pool = ProcessPool(1)
    future = pool.submit(large_result, marker, args.size)
    while not os.path.exists(marker):
        time.sleep(0.005)
    time.sleep(args.delay)
    for child in multiprocessing.active_children():
        os.kill(child.pid, signal.SIGKILL)
    start = time.monotonic()
    try:
        while time.monotonic() - start < 10.0:
            done, _ = cf.wait([future], timeout=0.2)
            if done:
                print(f"the pool saw it: {type(future.exception()).__name__}")
                break
            if not args.no_check:
                pool.check_workers()
        else:
            print("no future completed within 10 s")
    except cf.BrokenExecutor as exc:
        print(f"detected: {exc}")
    pool.abort()
    print("aborted; exiting", flush=True)


if __name__ == "__main__":
    main()
