"""The cost of the Python layer, measured against the Rust calls in the same process.

    python crates/flexarm-py/benches/overhead.py

* `impulse`: a Python call (both solutions, the dicts) against the library's two
  solves alone (`_flexarm._bench_impulse`, a loop in Rust), 10 and 1000 elements.
* `simulate`: converting a finished run (the columns' buffer and the summary dict,
  `_flexarm._bench_conversion`, then the `Trajectory`'s array views) against
  copying the trajectory's arrays once (`np.copy` of each).
Medians (impulse) or minima of repeated runs; the ratios are between rows of the same invocation.
"""

import statistics
import time
import timeit

import numpy as np

import flexarm
from flexarm import _flexarm

s = flexarm.Scenario.paper()
for n in (10, 1000):
    k = 20000 if n == 10 else 200
    rust, py = [], []
    for _ in range(7):
        rust.append(_flexarm._bench_impulse(s, n, k))
        py.append(timeit.timeit(lambda: flexarm.impulse(s, n), number=k) / k)
    r, p = statistics.median(rust), statistics.median(py)
    print(f"impulse, {n} elements: Rust {r * 1e6:.2f} µs, Python {p * 1e6:.2f} µs, ratio {p / r:.2f}")

traj = flexarm.simulate(s)
arrays = list(traj.to_dict().values())
k = 50
columns_s, summary_s, library = _flexarm._bench_conversion(s, k)
columns = _flexarm.simulate_raw(s)[0]
wrap = min(timeit.repeat(lambda: flexarm.Trajectory(columns, traj.summary), number=k, repeat=5)) / k
copy = min(timeit.repeat(lambda: [np.copy(a) for a in arrays], number=k, repeat=5)) / k
print(
    f"simulate, 10 s ({len(traj)} samples × {len(traj.columns)} columns): "
    f"the columns {columns_s * 1e3:.3f} ms, the summary {summary_s * 1e3:.3f} ms, "
    f"the arrays {wrap * 1e3:.3f} ms; "
    f"copying the arrays {copy * 1e3:.3f} ms (the library's run {library * 1e3:.1f} ms)"
)
