"""nee, ris and restir against a reference: relMSE against render time, plotted.

    pip install ./crates/restir-py matplotlib
    python examples/python/relmse_vs_time.py [--scene many-lights] [--out relmse.png]

Each method renders the scene progressively (restir.Renderer.step); after each doubling of
the iterations its relMSE against a high-spp nee reference is measured (Renderer.image), so
one curve costs one render of its largest spp.
"""

import argparse
import time

import numpy as np

import restir


def rel_mse(image, reference):
    """Mean over pixels and channels of (x - ref)^2 / (ref^2 + 1e-2)."""
    return float(np.mean((image - reference) ** 2 / (reference**2 + 1e-2)))


def curve(scene, size, max_spp, **options):
    r = restir.Renderer(scene, width=size, height=size, **options)
    r.step(1)  # compiles the pipelines outside the clock
    r.set_camera()  # starts the image again
    points, spent, spp = [], 0.0, 1
    while spp <= max_spp:
        start = time.perf_counter()
        r.step(spp - r.iterations)
        spent += time.perf_counter() - start
        points.append((spent, r.image().radiance))
        spp *= 2
    return points


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="many-lights")
    p.add_argument("--size", type=int, default=64)
    p.add_argument("--max-spp", type=int, default=32)
    p.add_argument("--reference-spp", type=int, default=512)
    p.add_argument("--out", default="relmse.png")
    a = p.parse_args()
    scene = restir.load(a.scene)
    reference = restir.render(scene, width=a.size, height=a.size, spp=a.reference_spp,
                              method="nee", seed=1000).radiance
    results = {}
    for method in ("nee", "ris", "restir"):
        points = curve(scene, a.size, a.max_spp, method=method)
        results[method] = [(t, rel_mse(img, reference)) for t, img in points]
        last = results[method][-1]
        print(f"{method:7s} {a.max_spp} spp in {last[0]:.2f} s: relMSE {last[1]:.4g}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(5, 3.4), dpi=100)
    for method, pts in results.items():
        ax.loglog(*zip(*pts), marker="o", label=method)
    ax.set_xlabel("render time (s)")
    ax.set_ylabel("relMSE against the reference")
    ax.set_title(f"{a.scene}, {a.size} x {a.size}, 1 to {a.max_spp} spp")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
