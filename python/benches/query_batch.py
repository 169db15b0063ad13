"""`Map.query_batch` on 10^6 wrenches against the nearest-cell lookup a numpy user would write.

    python3 python/benches/query_batch.py MAP.cmap [N]

The wrenches are the map's representative wrenches plus noise within the sensor ball (as
examples/query_loop.rs makes them). The numpy lookup quantises the scaled wrench [f; m/L] to the
map's cells, encodes each cell as one int64 and finds it among the representatives' home cells
with `np.searchsorted`: one state per cell, no reach test, no neighbourhood search, no ambiguity
resolution, so it answers less than `query_batch` does; it is the floor a vectorised lookup costs.
Prints wrenches/s for each, best of 3 runs.
"""

import sys
import time

import numpy as np

import comply


def wrenches(cmap, n, seed=1):
    points, _ = cmap.points()
    rng = np.random.default_rng(seed)
    radius = cmap.sensor_radius / np.sqrt(6.0)
    scale = np.array([1, 1, 1, cmap.length_scale, cmap.length_scale, cmap.length_scale])
    return points[np.arange(n) % len(points)] + rng.uniform(-radius, radius, (n, 6)) * scale


class NumpyCells:
    """The representatives' home cells, sorted, with the state of each cell's first point."""

    def __init__(self, cmap):
        points, states = cmap.points()
        self.inv = np.array([1, 1, 1, 1 / cmap.length_scale, 1 / cmap.length_scale, 1 / cmap.length_scale])
        self.cell = cmap.cell
        codes = self.codes(points)
        order = np.argsort(codes, kind="stable")
        self.sorted = codes[order]
        self.states = states[order]

    def codes(self, w):
        keys = np.floor(w * self.inv / self.cell).astype(np.int64) + (1 << 9)
        code = np.zeros(len(w), dtype=np.int64)
        for k in range(6):
            code = (code << 10) | (keys[:, k] & 0x3FF)
        return code

    def lookup(self, w):
        codes = self.codes(w)
        i = np.clip(np.searchsorted(self.sorted, codes), 0, len(self.sorted) - 1)
        return np.where(self.sorted[i] == codes, self.states[i], -1)


def best_rate(f, w, runs=3):
    best = float("inf")
    for _ in range(runs):
        t = time.perf_counter()
        f(w)
        best = min(best, time.perf_counter() - t)
    return len(w) / best


def main(path, n=1_000_000):
    cmap = comply.Map.read(path)
    w = wrenches(cmap, int(n))
    cells = NumpyCells(cmap)
    batch = cmap.query_batch(w)
    found = (batch["state"] >= 0).mean()
    agree = (cells.lookup(w) == batch["state"]).mean()
    rate = best_rate(cmap.query_batch, w)
    numpy_rate = best_rate(cells.lookup, w)
    print(f"{path}: {len(w)} wrenches, {100 * found:.1f} % found by query_batch; "
          f"numpy's home-cell state agrees on {100 * agree:.1f} %")
    print(f"query_batch  {rate / 1e6:8.2f} M wrenches/s")
    print(f"numpy cells  {numpy_rate / 1e6:8.2f} M wrenches/s")


if __name__ == "__main__":
    main(*sys.argv[1:3])
