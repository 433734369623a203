"""The built-in brake's map over μ × the load scale, serial and on a
two-worker Dask LocalCluster: the two runs' map.json and point files must be
equal (timings aside). Prints both wall times.

    python examples/python/brake_map_dask_equals_serial.py [OUT] [--points N]
"""

import argparse
import json
import os
import sys
import time

import numpy as np

import squeal


# Fields that say how long or how much memory a run took, not what it found.
TIMINGS = {"wall_time_s", "stage_times", "peak_memory_mib"}


def without_timings(value):
    """A result file's content without the fields that time the run."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def contents(folder):
    files = {"map.json": os.path.join(folder, "map.json")}
    for name in sorted(os.listdir(os.path.join(folder, "points"))):
        if name.endswith(".json"):
            files[name] = os.path.join(folder, "points", name)
    out = {}
    for name, path in files.items():
        with open(path) as f:
            out[name] = without_timings(json.load(f))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="brake-map-check")
    ap.add_argument("--points", type=int, default=20, help="μ points per column (from 0.24, step 0.02)")
    args = ap.parse_args()
    mu = np.round(0.24 + 0.02 * np.arange(args.points), 12)
    scales = [0.8, 1.2]
    brake = squeal.Model.brake()
    settings = dict(nh=5, modes="auto", condense="gaps", torus_hill=False)
    runs = {}
    for name, client in [("serial", None), ("dask", "local")]:
        out = os.path.join(args.out, name)
        start = time.perf_counter()
        m = squeal.map(brake, mu, "load_scale", scales, out=out, client=client, **settings)
        runs[name] = (out, time.perf_counter() - start, m)
        print(f"{name}: {mu.size} × {len(scales)} points in {runs[name][1]:.1f} s; solved {int(m.solved.sum())}")
    a, b = contents(runs["serial"][0]), contents(runs["dask"][0])
    differ = sorted(n for n in set(a) | set(b) if a.get(n) != b.get(n))
    print(f"files compared: {len(a)} serial, {len(b)} dask; differing: {differ or 'none'}")
    print(f"serial / dask wall time: {runs['serial'][1] / runs['dask'][1]:.2f}")
    m = runs["serial"][2]
    print("p per point (rows: load scale 0.8, 1.2):")
    print(m.p)
    print("peak contact displacement [µm]:")
    print(np.round(m.peak_contact_m * 1e6, 3))
    print("dominant frequency [Hz]:")
    print(np.round(m.dominant_hz, 1))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
