"""The built-in brake's squeal over μ × the brake pressure (load scale).

Builds the FE brake, runs a small map of its steady states (each column a
sweep along μ by continuation), on a two-worker Dask LocalCluster when
dask[distributed] is installed, and plots the peak contact displacement,
the number of fundamentals and the dominant frequency with matplotlib.

    pip install ./python matplotlib "dask[distributed]"
    python examples/python/brake_map.py [OUT]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import squeal


def main(out):
    """Builds the brake, maps it into `out` and plots the map."""
    # The FE brake of the built-in case: built, reduced by Craig–Bampton (seconds).
    brake = squeal.Model.brake(progress=print)
    print(brake)

    # Where does it squeal? The CEA over μ.
    cea = brake.stability(np.round(np.arange(0.0, 0.6, 0.01), 12))
    print(cea)

    # The steady states over μ past the first onset × the load scale.
    mu = np.round(np.arange(0.24, 0.30, 0.02), 12)
    scales = [0.8, 1.2]
    try:
        import dask.distributed  # noqa: F401

        client = "local"  # a two-worker LocalCluster; or a Client, or a scheduler address
    except ImportError:
        client = None
    m = squeal.map(brake, mu, "load_scale", scales, out=out, client=client,
                   nh=5, modes="auto", condense="gaps", torus_hill=False)
    print(m)

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), constrained_layout=True)
    extent = [mu[0], mu[-1], scales[0], scales[-1]]
    for ax, grid, title, cmap in [
        (axes[0], m.peak_contact_m * 1e6, "peak contact displacement [µm]", "viridis"),
        (axes[1], m.p.astype(float), "number of fundamentals p", "cividis"),
        (axes[2], m.dominant_hz, "dominant frequency [Hz]", "plasma"),
    ]:
        im = ax.imshow(grid, origin="lower", aspect="auto", extent=extent, cmap=cmap, interpolation="nearest")
        ax.set_xlabel("μ")
        ax.set_ylabel("load scale")
        ax.set_title(title)
        fig.colorbar(im, ax=ax)
    fig.savefig(f"{out}/brake_map_matplotlib.png", dpi=120)
    print(f"figures in {out}/map.png and {out}/brake_map_matplotlib.png")


# Dask's worker processes import this file again: the work runs only when it
# is the script, not when it is imported.
if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "brake-map")
