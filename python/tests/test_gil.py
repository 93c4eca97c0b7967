"""The long calls release the interpreter lock: another Python thread makes progress while
they run."""

import math
import threading
import time

import numpy as np

import hopsim

SETTING = dict(K=25.4841997961264, alpha=math.radians(22), energy=2.2742099898063195)


def progress_during(call):
    """Runs `call` in a thread; returns the ticks of this thread in the middle 60 % of it."""
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        call()
        span["t1"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.002)
    worker.join()
    t0, t1 = span["t0"], span["t1"]
    lo, hi = t0 + 0.2 * (t1 - t0), t1 - 0.2 * (t1 - t0)
    return sum(lo < t < hi for t in ticks), t1 - t0


def sized(f, n0, seconds=0.5):
    """The size that makes `f(size)` take about `seconds` (at most 1000 times `n0`)."""
    t = time.perf_counter()
    f(n0)
    dt = max(time.perf_counter() - t, 1e-4)
    return int(min(max(n0 * seconds / dt, n0), 1000 * n0))


def test_apex_map_releases_the_gil():
    def run(n):
        return hopsim.apex_map(np.linspace(0.93, 1.3, n), **SETTING)

    n = sized(run, 20_000)
    ticks, duration = progress_during(lambda: run(n))
    assert duration > 0.1
    assert ticks >= 5, f"{ticks} ticks of the other thread during a {duration:.2f} s call"


def test_stability_releases_the_gil():
    def run(n):
        return hopsim.stability(K=np.linspace(10, 60, n), alpha=np.linspace(0.17, 0.7, n),
                                start_height=1.0, start_speed=1.5963771420352522)

    n = int(math.sqrt(sized(lambda m: run(int(math.sqrt(m))), 400)))
    ticks, duration = progress_during(lambda: run(n))
    assert duration > 0.1
    assert ticks >= 5, f"{ticks} ticks of the other thread during a {duration:.2f} s call"

