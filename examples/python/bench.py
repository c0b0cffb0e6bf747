"""The Python module's overheads (docs/MEASUREMENTS.md, "Python"): restir.render of the bundled
Cornell box at 256 x 256, 16 spp, warm, against `restir render`'s own render time; and the
conversion of a 1920 x 1080 image with AOVs to numpy arrays.

    python examples/python/bench.py [--cli target/release/restir] [--repeats 5]
"""

import argparse
import json
import statistics
import subprocess
import tempfile
import time

import restir


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cli", default="target/release/restir")
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    opts = dict(width=256, height=256, spp=16)
    scene = restir.load()
    restir.render(scene, **opts)  # warm: the device, the pipelines in the driver's cache
    py_wall, py_render = [], []
    for _ in range(a.repeats):
        t = time.perf_counter()
        image = restir.render(scene, **opts)
        py_wall.append(time.perf_counter() - t)
        py_render.append(image.stats["seconds"]["render"])
    r = restir.Renderer(scene, **opts)
    r.render()
    kept = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        r.render()
        kept.append(time.perf_counter() - t)
    cli_wall, cli_render = [], []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(a.repeats + 1):
            t = time.perf_counter()
            subprocess.run([a.cli, "render", "-o", f"{d}/o.exr", "--width", "256", "--height",
                            "256", "--spp", "16", "--stats-json", f"{d}/s.json"],
                           check=True, capture_output=True)
            cli_wall.append(time.perf_counter() - t)
            cli_render.append(json.load(open(f"{d}/s.json"))["seconds"]["render"])
    cli_wall, cli_render = cli_wall[1:], cli_render[1:]
    med = statistics.median
    print(f"restir.render wall {med(py_wall):.3f} s (render {med(py_render):.3f} s); "
          f"Renderer.render wall {med(kept):.3f} s; CLI process {med(cli_wall):.3f} s "
          f"(render {med(cli_render):.3f} s); median of {a.repeats}")
    print(f"render seconds, Python / CLI: {med(py_render) / med(cli_render):.3f}")
    conv = restir._restir.conversion_seconds(1920, 1080, 10)
    print(f"1920 x 1080 with AOVs to numpy: {conv * 1000:.2f} ms")


if __name__ == "__main__":
    main()
