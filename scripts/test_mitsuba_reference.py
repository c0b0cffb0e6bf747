"""Closed-form tests of scripts/mitsuba_reference.py (the Mitsuba 3 reference renderer).

Run: python3 -m unittest discover -s scripts -p 'test_*.py'   (needs `pip install mitsuba
numpy`). Each test writes a tiny glTF file (json + base64) into a temporary folder, renders
it through the script's command line (in-process; one test runs it as a subprocess) and
compares the EXRs it wrote with closed forms, computed here independently of the script:
the camera model (pixel (0, 0) top-left, yfov vertical, box filter: each pixel is the mean
over its square, integrated here on a sub-pixel grid), Lambertian reflection under point,
spot, directional and polygonal area lights, one-sided emitters, textures (sRGB decoded per
texel, bilinear, REPEAT); the --variant option (llvm_ad_rgb's image is scalar_rgb's, where it
loads).
"""

import base64
import contextlib
import io
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mitsuba_reference as mr  # noqa: E402

SCRIPT = os.path.join(HERE, "mitsuba_reference.py")
# The renders' --seed; the tests pass for any seed (vary it to check their margins).
SEED = int(os.environ.get("MITSUBA_REFERENCE_TEST_SEED", "1"))

# ---------------------------------------------------------------------------------------
# Helpers: quaternions, PNG, a glTF writer.
# ---------------------------------------------------------------------------------------


def quat(axis, angle):
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    s = math.sin(angle / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def quat_rot(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


LOOK_DOWN = quat([1, 0, 0], -math.pi / 2)  # -Z -> -Y; +Y (image up) -> -Z; +X stays


def png_bytes(rgb):
    """An 8-bit RGB PNG, written here with zlib (independent of Mitsuba's encoder)."""
    rgb = np.asarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def srgb_decode(c8):
    c = np.asarray(c8, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


class Gltf:
    """A minimal glTF 2.0 writer: one binary buffer, as a data URI, a .bin or a .glb."""

    def __init__(self):
        self.doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}],
                    "nodes": []}
        self.bin = bytearray()
        self.used = set()

    def _list(self, key):
        return self.doc.setdefault(key, [])

    def view(self, data, stride=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        bv = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            bv["byteStride"] = stride
        self.bin += data
        self._list("bufferViews").append(bv)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, ctype=5126, normalized=False):
        arr = np.asarray(values)
        if arr.ndim == 1:
            arr = arr[:, None]
        dtype = {5121: "<u1", 5123: "<u2", 5125: "<u4", 5126: "<f4"}[ctype]
        atype = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}[arr.shape[1]]
        acc = {"bufferView": self.view(arr.astype(dtype).tobytes()), "componentType": ctype,
               "count": arr.shape[0], "type": atype}
        if normalized:
            acc["normalized"] = True
        if ctype == 5126:
            acc["min"] = [float(v) for v in arr.min(axis=0)]
            acc["max"] = [float(v) for v in arr.max(axis=0)]
        self._list("accessors").append(acc)
        return len(self.doc["accessors"]) - 1

    def texture(self, rgb8):
        view = self.view(png_bytes(rgb8))
        self._list("images").append({"bufferView": view, "mimeType": "image/png"})
        self._list("textures").append({"source": len(self.doc["images"]) - 1})
        return len(self.doc["textures"]) - 1

    def material(self, base=(1, 1, 1, 1), metallic=0.0, specular=0.0, emissive=None,
                 strength=None, double_sided=False, base_texture=None,
                 emissive_texture=None, name=None, **extra):
        pbr = {"baseColorFactor": list(base)}
        if metallic is not None:
            pbr["metallicFactor"] = metallic
        if base_texture is not None:
            pbr["baseColorTexture"] = {"index": base_texture}
        m = {"pbrMetallicRoughness": pbr}
        exts = {}
        if specular is not None:
            exts["KHR_materials_specular"] = {"specularFactor": specular}
        if strength is not None:
            exts["KHR_materials_emissive_strength"] = {"emissiveStrength": strength}
        if exts:
            m["extensions"] = exts
            self.used.update(exts)
        if emissive is not None:
            m["emissiveFactor"] = list(emissive)
        if emissive_texture is not None:
            m["emissiveTexture"] = {"index": emissive_texture}
        if double_sided:
            m["doubleSided"] = True
        if name:
            m["name"] = name
        m.update(extra)
        self._list("materials").append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, positions, indices=None, material=None, normals=None, uvs=None,
             colors=None):
        attrs = {"POSITION": self.accessor(positions)}
        if normals is not None:
            attrs["NORMAL"] = self.accessor(normals)
        if uvs is not None:
            attrs["TEXCOORD_0"] = self.accessor(uvs)
        if colors is not None:
            attrs["COLOR_0"] = colors
        prim = {"attributes": attrs}
        if indices is not None:
            prim["indices"] = self.accessor(np.asarray(indices, dtype=np.uint32), 5123)
        if material is not None:
            prim["material"] = material
        self._list("meshes").append({"primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    def node(self, root=True, **fields):
        self.doc["nodes"].append(fields)
        i = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(i)
        return i

    def camera(self, yfov, translation, rotation=None, **fields):
        self._list("cameras").append({"type": "perspective", "perspective": {
            "yfov": yfov, "znear": 0.01, "aspectRatio": 1.7}})
        n = {"camera": len(self.doc["cameras"]) - 1, "translation": list(translation)}
        if rotation is not None:
            n["rotation"] = list(rotation)
        n.update(fields)
        return self.node(**n)

    def light(self, light, translation, rotation=None):
        self.used.add("KHR_lights_punctual")
        lights = self.doc.setdefault("extensions", {}).setdefault(
            "KHR_lights_punctual", {"lights": []})["lights"]
        lights.append(light)
        n = {"translation": list(translation),
             "extensions": {"KHR_lights_punctual": {"light": len(lights) - 1}}}
        if rotation is not None:
            n["rotation"] = list(rotation)
        return self.node(**n)

    def write(self, path, form="gltf"):
        doc = json.loads(json.dumps(self.doc))
        if self.used:
            doc["extensionsUsed"] = sorted(self.used)
        data = bytes(self.bin)
        if form == "gltf":
            doc["buffers"] = [{"byteLength": len(data), "uri": "data:application/octet-stream;"
                               "base64," + base64.b64encode(data).decode()}]
        elif form == "bin":
            name = os.path.splitext(os.path.basename(path))[0] + " data.bin"
            with open(os.path.join(os.path.dirname(path), name), "wb") as f:
                f.write(data)
            doc["buffers"] = [{"byteLength": len(data), "uri": name.replace(" ", "%20")}]
        if form == "glb":
            doc["buffers"] = [{"byteLength": len(data)}]
            js = json.dumps(doc).encode()
            js += b" " * ((4 - len(js) % 4) % 4)
            bn = data + b"\x00" * ((4 - len(data) % 4) % 4)
            body = (struct.pack("<II", len(js), 0x4E4F534A) + js
                    + struct.pack("<II", len(bn), 0x004E4942) + bn)
            with open(path, "wb") as f:
                f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
        else:
            with open(path, "w") as f:
                json.dump(doc, f)
        return path


def quad(x0, x1, y0, y1, z=0.0, facing=+1):
    """An axis-aligned quad in the plane z, its front facing +Z (facing=+1) or -Z."""
    pos = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]
    idx = [0, 1, 2, 0, 2, 3] if facing > 0 else [0, 2, 1, 0, 3, 2]
    return pos, idx


def floor(half, y=0.0):
    """A square in the plane y facing +Y (CCW seen from above); glTF UVs with (0, 0) at
    (-half, -half) in (x, z) and v along +z."""
    pos = [[-half, y, -half], [-half, y, half], [half, y, half], [half, y, -half]]
    uvs = [[0, 0], [0, 1], [1, 1], [1, 0]]
    return pos, [0, 1, 2, 0, 2, 3], uvs


# ---------------------------------------------------------------------------------------
# Closed forms.
# ---------------------------------------------------------------------------------------


def camera_rays(width, height, yfov, position, rotation=None, sub=8):
    """Rays through a sub x sub grid in every pixel: (H, W, sub*sub, 3) origins/directions.
    Pixel (0, 0) is top-left; yfov vertical; -Z forward, +Y up, +X right."""
    r = np.eye(3) if rotation is None else quat_rot(rotation)
    t = math.tan(yfov / 2)
    s = (np.arange(sub) + 0.5) / sub
    px = (np.arange(width)[:, None] + s[None, :]).reshape(-1)  # W*sub
    py = (np.arange(height)[:, None] + s[None, :]).reshape(-1)
    sx = (2 * px / width - 1) * t * width / height
    sy = (1 - 2 * py / height) * t
    d = np.stack(np.broadcast_arrays(sx[None, :], sy[:, None], -np.ones((1, 1))), axis=-1)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    d = d @ r.T
    # (H*sub, W*sub, 3) -> (H, W, sub*sub, 3)
    d = d.reshape(height, sub, width, sub, 3).transpose(0, 2, 1, 3, 4).reshape(
        height, width, sub * sub, 3)
    o = np.broadcast_to(np.asarray(position, dtype=np.float64), d.shape)
    return o, d


def hit_plane_y(o, d, y=0.0):
    t = (y - o[..., 1]) / d[..., 1]
    return o + t[..., None] * d, t


def bilinear_repeat(texels, uv):
    """glTF sampling: bilinear, REPEAT, texel centres at (i + 0.5) / n, v down the image."""
    h, w, _ = texels.shape
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = (x - x0)[..., None]
    fy = (y - y0)[..., None]
    x0 = x0.astype(int)
    y0 = y0.astype(int)

    def at(yy, xx):
        return texels[yy % h, xx % w]

    return ((1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1))
            + fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1)))


def polygon_irradiance(x, n, verts):
    """Lambert's formula: irradiance at points x (..., 3) with normal n from a polygon of unit
    radiance: E = 1/2 |sum_i angle(u_i, u_i+1) n . normalize(u_i x u_i+1)|."""
    total = np.zeros(x.shape[:-1])
    k = len(verts)
    for i in range(k):
        a = np.asarray(verts[i]) - x
        b = np.asarray(verts[(i + 1) % k]) - x
        a = a / np.linalg.norm(a, axis=-1, keepdims=True)
        b = b / np.linalg.norm(b, axis=-1, keepdims=True)
        c = np.cross(a, b)
        theta = np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1))
        total += theta * np.sum(c * n, axis=-1) / np.linalg.norm(c, axis=-1)
    return 0.5 * np.abs(total)


def rectangle_corner_form_factor(a, b, h):
    """Form factor from a differential area to a parallel a x b rectangle at distance h,
    the area's normal through one corner (the standard formula)."""
    A, B = a / h, b / h
    return (A / math.sqrt(1 + A * A) * math.atan(B / math.sqrt(1 + A * A))
            + B / math.sqrt(1 + B * B) * math.atan(A / math.sqrt(1 + B * B))) / (2 * math.pi)


def rect_coverage(width, height, yfov, distance, rects):
    """Exact coverage of each pixel by rectangles (x0, x1, y0, y1) in a plane parallel to the
    image at `distance` in front of a camera at the origin of its frame."""
    half = distance * math.tan(yfov / 2)
    cov = np.zeros((height, width))
    for x0, x1, y0, y1 in rects:
        # to pixel units: column = (x / (half * aspect) + 1) * W / 2, row = (1 - y / half) * H/2
        aspect = width / height
        c0 = (x0 / (half * aspect) + 1) * width / 2
        c1 = (x1 / (half * aspect) + 1) * width / 2
        r0 = (1 - y1 / half) * height / 2
        r1 = (1 - y0 / half) * height / 2
        cx = np.clip(np.minimum(np.arange(width) + 1, c1) - np.maximum(np.arange(width), c0),
                     0, 1)
        cy = np.clip(np.minimum(np.arange(height) + 1, r1) - np.maximum(np.arange(height), r0),
                     0, 1)
        cov += cy[:, None] * cx[None, :]
    return cov


# ---------------------------------------------------------------------------------------
# The tests.
# ---------------------------------------------------------------------------------------


class ReferenceTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)

    def run_main(self, args):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            rc = mr.main([str(a) for a in args])
        return rc, err.getvalue()

    def render(self, gltf, size=16, spp=128, passes=16, extra=(), name="scene", form="gltf"):
        """Renders through the command line; size is N (N x N) or (width, height)."""
        width, height = (size, size) if isinstance(size, int) else size
        scene = gltf.write(self.path(name + (".glb" if form == "glb" else ".gltf")), form)
        out, se, js = self.path(name + ".exr"), self.path(name + ".se.exr"), self.path(
            name + ".json")
        rc, err = self.run_main([scene, "-o", out, "--stderr", se, "--json", js, "--width",
                                 width, "--height", height, "--spp", spp, "--passes", passes,
                                 "--seed", SEED, *extra])
        self.assertEqual(rc, 0, err)
        mi = mr.mitsuba()
        mean = np.array(mi.Bitmap(out), dtype=np.float64)
        stderr = np.array(mi.Bitmap(se), dtype=np.float64)
        self.assertEqual(mean.shape, (height, width, 3))
        with open(js) as f:
            stats = json.load(f)
        return mean, stderr, stats

    @staticmethod
    def tolerance(stderr, ref, k=5.0, rel=2e-3, absolute=1e-6, noise=None):
        """k standard errors (the passes' estimate, or the known per-pixel noise where that is
        larger) + rel * |ref| + absolute."""
        spread = stderr if noise is None else np.maximum(stderr, noise)
        return k * spread + rel * np.abs(ref) + absolute

    def assertMatches(self, mean, stderr, ref, k=5.0, rel=2e-3, absolute=1e-6, frac=0.98,
                      noise=None, what=""):
        """Within the tolerance in at least `frac` of the pixel channels, and the image mean
        within k of its standard errors."""
        ref = np.broadcast_to(ref, mean.shape)
        tol = self.tolerance(stderr, ref, k, rel, absolute, noise)
        ok = np.abs(mean - ref) <= tol
        worst = np.unravel_index(np.argmax(np.abs(mean - ref) - tol), mean.shape)
        self.assertGreaterEqual(
            ok.mean(), frac,
            f"{what}: {ok.mean():.3f} of the pixels match; worst {worst}: {mean[worst]} vs "
            f"{ref[worst]} (stderr {stderr[worst]})")
        spread = stderr if noise is None else np.maximum(stderr, noise)
        se_mean = math.sqrt(float(np.sum(spread ** 2))) / mean.size
        self.assertLessEqual(abs(mean.mean() - ref.mean()),
                             k * se_mean + rel * abs(ref.mean()) + absolute,
                             f"{what}: image mean {mean.mean()} vs {ref.mean()}")

    @staticmethod
    def coverage_noise(cov, le, spp):
        """The standard deviation of a pixel's mean over spp uniform positions when the
        fraction cov of its square shows radiance le (a binomial proportion)."""
        return np.sqrt(cov * (1 - cov) / spp)[..., None] * np.asarray(le)

    def assertPixel(self, mean, stderr, row, col, expected, k=5.0, rel=2e-3, absolute=1e-6,
                    what=""):
        """One pixel within k standard errors (+ rel * expected + absolute) of `expected`."""
        expected = np.broadcast_to(np.asarray(expected, dtype=np.float64), (3,))
        tol = k * stderr[row, col] + rel * np.abs(expected) + absolute
        self.assertTrue(np.all(np.abs(mean[row, col] - expected) <= tol),
                        f"{what} pixel {(row, col)}: {mean[row, col]} vs {expected} "
                        f"(stderr {stderr[row, col]})")

    # --- 1. point light -------------------------------------------------------------------

    def lit_floor(self, gltf, albedo, normals=True):
        pos, idx, _ = floor(50.0)
        mat = gltf.material(base=list(albedo) + [1.0])
        mesh = gltf.mesh(pos, idx, mat, normals=[[0, 1, 0]] * 4 if normals else None)
        gltf.node(mesh=mesh)

    def test_point_light_over_a_lambertian_plane(self):
        a = np.array([0.6, 0.5, 0.3])
        color, intensity, h = np.array([1.0, 0.8, 0.6]), 4.0, 1.0
        g = Gltf()
        yfov = math.radians(60)
        # the camera node's scale must be removed (and its aspectRatio ignored)
        g.camera(yfov, [0, 2, 0], LOOK_DOWN, scale=[3, 3, 3])
        self.lit_floor(g, a)
        g.light({"type": "point", "color": list(color), "intensity": intensity}, [0, h, 0])
        size = 17
        mean, se, stats = self.render(g, size=size)
        o, d = camera_rays(size, size, yfov, [0, 2, 0], LOOK_DOWN)
        x, _ = hit_plane_y(o, d)
        dist = np.linalg.norm(x - np.array([0, h, 0]), axis=-1)
        e = (h / dist ** 3).mean(axis=-1)[..., None] * color * intensity
        ref = a / math.pi * e
        self.assertMatches(mean, se, ref, rel=1e-3, what="point light")
        centre = a / math.pi * color * intensity / h ** 2
        np.testing.assert_allclose(mean[8, 8], centre, rtol=1e-2)
        self.assertEqual(stats["counts"]["lights"], 1)
        self.assertEqual(stats["counts"]["point_lights"], 1)
        self.assertEqual(stats["settings"]["mitsuba_integrator"]["type"], "direct")
        # path with the project's depth 1 is Mitsuba's max_depth 2: the same image
        mean2, se2, stats2 = self.render(g, size=size,
                                         extra=["--integrator", "path", "--max-depth", "1"],
                                         name="path")
        self.assertEqual(stats2["settings"]["mitsuba_integrator"]["max_depth"], 2)
        self.assertMatches(mean2, se2, ref, rel=1e-3, what="path, depth 1")

    # --- 2. directional light -------------------------------------------------------------

    def test_directional_light(self):
        a = np.array([0.7, 0.4, 0.2])
        theta = math.radians(40)
        g = Gltf()
        yfov = math.radians(50)
        g.camera(yfov, [0, 3, 0], LOOK_DOWN)
        self.lit_floor(g, a, normals=False)
        # -Z -> -Y, then about Z by theta: the light travels along (sin t, -cos t, 0)
        rot = quat_mul(quat([0, 0, 1], theta), LOOK_DOWN)
        g.light({"type": "directional", "color": [1.0, 0.9, 0.8], "intensity": 2.5},
                [5, 5, 5], rot)
        mean, se, stats = self.render(g, size=12, spp=8, passes=2)
        ref = a / math.pi * np.array([1.0, 0.9, 0.8]) * 2.5 * math.cos(theta)
        np.testing.assert_allclose(mean, np.broadcast_to(ref, mean.shape), rtol=1e-4)
        self.assertEqual(stats["counts"]["directional_lights"], 1)

    # --- 3. spot light ----------------------------------------------------------------------

    def test_spot_light_gltf_falloff(self):
        a = np.array([0.5, 0.5, 0.5])
        h, inner, outer, intensity = 1.0, 0.2, 0.5, 6.0
        g = Gltf()
        yfov = math.radians(60)
        g.camera(yfov, [0, 2, 0], LOOK_DOWN)
        self.lit_floor(g, a)
        g.light({"type": "spot", "intensity": intensity,
                 "spot": {"innerConeAngle": inner, "outerConeAngle": outer}}, [0, h, 0],
                LOOK_DOWN)
        size = 21
        mean, se, stats = self.render(g, size=size)
        o, d = camera_rays(size, size, yfov, [0, 2, 0], LOOK_DOWN)
        x, _ = hit_plane_y(o, d)
        dist = np.linalg.norm(x - np.array([0, h, 0]), axis=-1)
        cos = h / dist
        t = np.clip((cos - math.cos(outer)) / (math.cos(inner) - math.cos(outer)), 0, 1)
        ref = (a / math.pi * intensity * (t * t * cos / dist ** 2).mean(axis=-1)[..., None])
        self.assertMatches(mean, se, ref, rel=1e-3, what="spot light")
        # centre: inside the inner cone (factor 1); a corner: outside the outer cone (0)
        self.assertPixel(mean, se, 10, 10, ref[10, 10], rel=1e-3, what="spot centre")
        self.assertGreater(mean[10, 10, 0], 0.9 * a[0] / math.pi * intensity / h ** 2)
        self.assertTrue(np.all(mean[0, 0] == 0.0))
        # a pixel in the falloff ring: glTF's t^2 there, and the whole image is not
        # Mitsuba's own (linear in angle) spot falloff
        ang = np.arccos(cos)
        lin = np.clip((outer - ang) / (outer - inner), 0, 1)
        mitsuba_style = a / math.pi * intensity * (lin * cos / dist ** 2).mean(axis=-1)[..., None]
        r, c = np.unravel_index(np.argmax(np.abs(mitsuba_style - ref)[..., 0]), ref.shape[:2])
        self.assertGreater(abs(mitsuba_style[r, c, 0] - ref[r, c, 0]), 0.2 * ref[r, c, 0])
        self.assertPixel(mean, se, r, c, ref[r, c], what="spot ring")
        tol = self.tolerance(se, mitsuba_style)
        self.assertLess((np.abs(mean - mitsuba_style) <= tol).mean(), 0.9)
        self.assertEqual(stats["counts"]["spot_lights"], 1)

    # --- 4. one-sided emitters, mirroring ----------------------------------------------------

    def emitter_scene(self, quads, yfov=math.radians(40), distance=3.0):
        """Emissive quads [(pos, idx, Le, strength, node fields)] seen by a camera at +Z."""
        g = Gltf()
        g.camera(yfov, [0, 0, distance])
        for pos, idx, le, strength, fields in quads:
            mat = g.material(base=[0.5, 0.5, 0.5, 1], emissive=le, strength=strength)
            g.node(mesh=g.mesh(pos, idx, mat), **fields)
        return g

    def test_one_sided_emitter_quad(self):
        yfov, dist, size = math.radians(40), 3.0, 16
        le, strength = [1.0, 0.5, 0.25], 3.0
        pos, idx = quad(-0.5, 0.5, -0.5, 0.5)
        mean, se, stats = self.render(self.emitter_scene([(pos, idx, le, strength, {})]),
                                      size=size)
        cov = rect_coverage(size, size, yfov, dist, [(-0.5, 0.5, -0.5, 0.5)])
        ref = cov[..., None] * np.array(le) * strength
        self.assertMatches(mean, se, ref, what="emitter facing the camera",
                           noise=self.coverage_noise(cov, np.array(le) * strength, 128))
        inside = cov == 1.0
        self.assertGreater(inside.sum(), 16)
        np.testing.assert_allclose(mean[inside], np.broadcast_to(ref[inside], mean[inside].shape),
                                   rtol=1e-6)
        self.assertTrue(np.all(mean[cov == 0.0] == 0.0))
        self.assertEqual(stats["counts"]["emitters"], 1)
        # the same quad facing away: black, whatever doubleSided says
        pos, idx = quad(-0.5, 0.5, -0.5, 0.5, facing=-1)
        g = self.emitter_scene([(pos, idx, le, strength, {})])
        g.doc["materials"][0]["doubleSided"] = True
        mean, _, _ = self.render(g, size=size, spp=4, passes=2, name="away")
        self.assertTrue(np.all(mean == 0.0))

    def test_mirroring_node_keeps_the_gltf_front(self):
        yfov, dist, size = math.radians(40), 3.0, 16
        le = [2.0, 2.0, 2.0]
        front, fidx = quad(0.1, 0.9, -0.9, -0.1)  # faces +Z in its local frame
        back, bidx = quad(0.1, 0.9, 0.1, 0.9, facing=-1)  # faces -Z in its local frame
        mirror = {"scale": [-1, 1, 1]}
        g = self.emitter_scene([(front, fidx, le, None, mirror), (back, bidx, le, None, mirror)])
        mean, se, _ = self.render(g, size=size)
        # mirrored in x: the front quad lands at x in [-0.9, -0.1] and still faces +Z (seen);
        # the back quad at x in [-0.9, -0.1], y > 0 still faces away (black)
        cov = rect_coverage(size, size, yfov, dist, [(-0.9, -0.1, -0.9, -0.1)])
        self.assertMatches(mean, se, cov[..., None] * np.array(le), what="mirrored quads",
                           noise=self.coverage_noise(cov, le, 128))
        self.assertTrue(np.all(mean[: size // 2] == 0.0))  # top half: the back quad, black
        self.assertTrue(np.all(mean[:, size // 2:] == 0.0))  # nothing at the unmirrored place

    def test_emitter_side_follows_the_winding_not_the_normals(self):
        yfov, dist, size = math.radians(40), 3.0, 16
        g = Gltf()
        g.camera(yfov, [0, 0, dist])
        mat = g.material(emissive=[1.0, 1.0, 1.0])
        pos, idx = quad(-0.9, -0.1, -0.4, 0.4)  # faces the camera, NORMALs point away
        g.node(mesh=g.mesh(pos, idx, mat, normals=[[0, 0, -1]] * 4))
        pos, idx = quad(0.1, 0.9, -0.4, 0.4, facing=-1)  # faces away, NORMALs to the camera
        g.node(mesh=g.mesh(pos, idx, mat, normals=[[0, 0, 1]] * 4))
        mean, se, stats = self.render(g, size=size)
        cov = rect_coverage(size, size, yfov, dist, [(-0.9, -0.1, -0.4, 0.4)])
        self.assertMatches(mean, se, cov[..., None] * np.ones(3), what="emitter sides",
                           noise=self.coverage_noise(cov, [1, 1, 1], 128))
        self.assertTrue(np.all(mean[:, size // 2:] == 0.0))
        self.assertTrue(any("face normals" in w for w in stats["warnings"]))

    def test_double_sided_reflector(self):
        a, intensity, h = np.array([0.5, 0.6, 0.7]), 3.0, 1.0
        yfov, size = math.radians(50), 12
        for double_sided in (False, True):
            g = Gltf()
            g.camera(yfov, [0, 2, 0], LOOK_DOWN)
            pos, idx, _ = floor(20.0)
            idx = [idx[i] for i in (0, 2, 1, 3, 5, 4)]  # its front faces down, away from all
            mat = g.material(base=list(a) + [1], double_sided=double_sided)
            g.node(mesh=g.mesh(pos, idx, mat))
            g.light({"type": "point", "intensity": intensity}, [0, h, 0])
            mean, se, _ = self.render(g, size=size, name=f"ds{double_sided}")
            if not double_sided:  # the back of a one-sided reflector is black (and opaque)
                self.assertTrue(np.all(mean == 0.0))
                continue
            o, d = camera_rays(size, size, yfov, [0, 2, 0], LOOK_DOWN)
            x, _ = hit_plane_y(o, d)
            dist = np.linalg.norm(x - np.array([0, h, 0]), axis=-1)
            ref = a / math.pi * intensity * (h / dist ** 3).mean(axis=-1)[..., None]
            self.assertMatches(mean, se, ref, rel=1e-3, what="double-sided")

    # --- 5. a shared mesh, non-uniform scale ----------------------------------------------

    def test_shared_mesh_under_two_nodes(self):
        yfov, dist, size = math.radians(40), 4.0, 24
        le = [1.5, 1.0, 0.5]
        g = Gltf()
        g.camera(yfov, [0, 0, dist])
        mat = g.material(emissive=le)
        pos, idx = quad(-0.5, 0.5, -0.5, 0.5)
        mesh = g.mesh(pos, idx, mat)
        g.node(mesh=mesh, translation=[-0.8, 0, 0])
        parent = g.node(translation=[0.6, 0, 0], children=[])
        child = g.node(root=False, mesh=mesh, scale=[0.5, 1.6, 1])
        g.doc["nodes"][parent]["children"].append(child)
        mean, se, stats = self.render(g, size=size)
        rects = [(-1.3, -0.3, -0.5, 0.5), (0.35, 0.85, -0.8, 0.8)]
        cov = rect_coverage(size, size, yfov, dist, rects)
        noise = self.coverage_noise(cov, le, 128)
        self.assertMatches(mean, se, cov[..., None] * np.array(le), what="shared mesh",
                           noise=noise)
        half = dist * math.tan(yfov / 2)
        fraction = (1.0 * 1.0 + 0.5 * 1.6) / (2 * half) ** 2
        se_mean = math.sqrt(float(np.sum(np.maximum(se, noise)[..., 0] ** 2))) / size ** 2
        self.assertLess(abs(mean[..., 0].mean() - fraction * le[0]), 5 * se_mean + 1e-6)
        self.assertEqual(stats["counts"]["meshes"], 2)
        self.assertEqual(stats["counts"]["mesh_instances"], 2)

    # --- 6. image orientation ------------------------------------------------------------

    def test_image_orientation(self):
        # not square: yfov is vertical, the horizontal extent follows width / height (the
        # file's aspectRatio, 1.7, is ignored)
        yfov, dist, w, h = math.radians(40), 3.0, 24, 16
        red, ridx = quad(-1.5, -0.5, -0.25, 0.25)
        green, gidx = quad(-0.25, 0.25, 0.5, 1.0)
        g = self.emitter_scene([(red, ridx, [1, 0, 0], None, {}),
                                (green, gidx, [0, 1, 0], None, {})])
        mean, se, _ = self.render(g, size=(w, h))
        r, gr = mean[..., 0], mean[..., 1]
        self.assertGreater(r[:, : w // 2].sum(), 10)
        self.assertEqual(r[:, w // 2:].sum(), 0.0)  # red: the left half only
        self.assertGreater(gr[: h // 2].sum(), 10)
        self.assertEqual(gr[h // 2:].sum(), 0.0)  # green: the top rows only
        cov_r = rect_coverage(w, h, yfov, dist, [(-1.5, -0.5, -0.25, 0.25)])
        cov_g = rect_coverage(w, h, yfov, dist, [(-0.25, 0.25, 0.5, 1.0)])
        # columns 0-3 see x < -tan(20 deg) * 3 = -1.09, outside a square image's extent
        self.assertGreater(cov_r[:, :4].sum(), 3)
        self.assertGreater(r[:, :4].sum(), 3)
        ref = np.stack([cov_r, cov_g, np.zeros_like(cov_r)], axis=-1)
        noise = (self.coverage_noise(cov_r, [1, 0, 0], 128)
                 + self.coverage_noise(cov_g, [0, 1, 0], 128))
        self.assertMatches(mean, se, ref, what="orientation", noise=noise)

    # --- 7. textures ------------------------------------------------------------------------

    TEXELS = np.array([[[255, 32, 0], [0, 200, 64]], [[40, 90, 255], [128, 128, 128]]])

    def texel_pixel(self, texels, row, col, delta):
        """The mean over a pixel centred on texel (row, col) of a 2x2 REPEAT texture, whose
        half-width is delta in UV units: bilinear weights a = |du| / 0.5, b = |dv| / 0.5
        have means delta each over the pixel, so the mean is
        (1 - d)^2 c + d (1 - d) (c_right + c_below) + d^2 c_diagonal, d = delta / 0.5 * 0.5."""
        d = delta  # E[|du|] / 0.5 = (delta / 2) / 0.5
        c = texels[row, col]
        cr = texels[row, 1 - col]
        cb = texels[1 - row, col]
        cd = texels[1 - row, 1 - col]
        return (1 - d) ** 2 * c + d * (1 - d) * (cr + cb) + d * d * cd

    def test_base_colour_texture_under_a_point_light(self):
        g = Gltf()
        yfov = 2 * math.atan(1.0 / 2.0)  # the view: x, z in [-1, 1] (uv in [0, 1])
        g.camera(yfov, [0, 2, 0], LOOK_DOWN)
        factor = np.array([0.9, 0.8, 0.7])
        tex = g.texture(self.TEXELS)
        pos, idx, _ = floor(1.2)
        uvs = [[(p[0] + 1) / 2, (p[2] + 1) / 2] for p in pos]  # v along +z: down the image
        mat = g.material(base=list(factor) + [1], base_texture=tex)
        g.node(mesh=g.mesh(pos, idx, mat, normals=[[0, 1, 0]] * 4, uvs=uvs))
        h, intensity = 1.5, 5.0
        g.light({"type": "point", "intensity": intensity}, [0, h, 0])
        size = 18  # texel centres (x, z = +-0.5) fall on pixel centres 4 and 13
        mean, se, _ = self.render(g, size=size)
        o, d = camera_rays(size, size, yfov, [0, 2, 0], LOOK_DOWN, sub=16)
        x, _ = hit_plane_y(o, d)
        uv = np.stack([(x[..., 0] + 1) / 2, (x[..., 2] + 1) / 2], axis=-1)
        texels = srgb_decode(self.TEXELS) * factor
        albedo = bilinear_repeat(texels, uv)
        dist = np.linalg.norm(x - np.array([0, h, 0]), axis=-1)
        ref = (albedo / math.pi * (intensity * h / dist ** 3)[..., None]).mean(axis=2)
        self.assertMatches(mean, se, ref, rel=2e-3, what="base colour texture")
        # the pixel over each texel centre: the texel's colour (red at the top left) times
        # the point light's closed form, with the bilinear filter's average over the pixel
        delta = 0.5 / size  # the pixel's half-width in UV
        for (row, col), (pr, pc) in {(0, 0): (4, 4), (0, 1): (4, 13), (1, 0): (13, 4),
                                     (1, 1): (13, 13)}.items():
            dd = math.sqrt(0.5 + h * h)
            closed = self.texel_pixel(texels, row, col, delta) / math.pi * intensity * h / dd ** 3
            self.assertPixel(mean, se, pr, pc, closed, rel=3e-3, what=f"texel {(row, col)}")
        self.assertGreater(mean[4, 4, 0], 5 * mean[4, 4, 1])  # red, top left

    def test_emissive_texture_seen_directly(self):
        g = Gltf()
        dist = 3.0
        yfov = 2 * math.atan(1.0 / dist)  # the view: x, y in [-1, 1] (uv in [0, 1])
        g.camera(yfov, [0, 0, dist])
        tex = g.texture(self.TEXELS)
        pos, idx = quad(-1.2, 1.2, -1.2, 1.2)
        uvs = [[(p[0] + 1) / 2, (1 - p[1]) / 2] for p in pos]  # v down the image
        le, strength = np.array([1.0, 0.8, 0.5]), 2.0
        mat = g.material(base=[0, 0, 0, 1], emissive=list(le), strength=strength,
                         emissive_texture=tex)
        g.node(mesh=g.mesh(pos, idx, mat, uvs=uvs))
        size = 18
        mean, se, _ = self.render(g, size=size)
        o, d = camera_rays(size, size, yfov, [0, 0, dist], sub=16)
        t = -o[..., 2] / d[..., 2]
        x = o + t[..., None] * d
        uv = np.stack([(x[..., 0] + 1) / 2, (1 - x[..., 1]) / 2], axis=-1)
        texels = srgb_decode(self.TEXELS) * le * strength
        ref = bilinear_repeat(texels, uv).mean(axis=2)
        self.assertMatches(mean, se, ref, rel=2e-3, what="emissive texture")
        delta = 0.5 / size
        for (row, col), (pr, pc) in {(0, 0): (4, 4), (0, 1): (4, 13), (1, 0): (13, 4),
                                     (1, 1): (13, 13)}.items():
            self.assertPixel(mean, se, pr, pc, self.texel_pixel(texels, row, col, delta),
                             what=f"texel {(row, col)}")
        self.assertGreater(mean[4, 4, 0], 5 * mean[4, 4, 1])  # the red texel: top left
        self.assertGreater(mean[13, 4, 2], 2 * mean[13, 4, 0])  # the blue one: bottom left

    # --- 8. unsupported input ---------------------------------------------------------------

    def simple_scene(self, **material):
        g = Gltf()
        g.camera(math.radians(40), [0, 0, 3])
        pos, idx = quad(-0.5, 0.5, -0.5, 0.5)
        g.node(mesh=g.mesh(pos, idx, g.material(emissive=[1, 1, 1], **material)))
        return g

    def convert_rc(self, g, extra=(), name="s"):
        scene = g.write(self.path(name + ".gltf"))
        out = self.path(name + ".exr")
        rc, err = self.run_main([scene, "-o", out, "--width", 8, "--height", 8, "--spp", 4,
                                 "--passes", 2, *extra])
        return rc, err, os.path.exists(out)

    def test_non_lambertian_material_is_refused(self):
        g = self.simple_scene(metallic=None, name="Gold")  # metallicFactor defaults to 1
        rc, err, written = self.convert_rc(g)
        self.assertEqual(rc, mr.EXIT_UNSUPPORTED, err)
        self.assertIn("materials[0] ('Gold')", err)
        self.assertIn("metallicFactor 1", err)
        self.assertIn("cannot be converted exactly", err)
        self.assertFalse(written)
        # --lenient converts it (as Lambertian with the base colour), with warnings
        js = self.path("lenient.json")
        rc, err, written = self.convert_rc(g, ["--lenient", "--json", js])
        self.assertEqual(rc, 0, err)
        self.assertTrue(written)
        with open(js) as f:
            stats = json.load(f)
        self.assertFalse(stats["exact"])
        self.assertTrue(any("Gold" in w for w in stats["warnings"]))
        self.assertIn("mitsuba_version", stats)
        self.assertEqual(stats["variant"], "scalar_rgb")
        # the real command line: a non-zero exit code and the message
        scene = g.write(self.path("cli.gltf"))
        p = subprocess.run([sys.executable, SCRIPT, scene, "-o", self.path("cli.exr")],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, mr.EXIT_UNSUPPORTED)
        self.assertIn("Gold", p.stderr)

    # --- 9. variants -------------------------------------------------------------------------

    def test_a_variant_mitsuba_lacks_is_an_input_error(self):
        rc, err, written = self.convert_rc(self.simple_scene(),
                                           ["--variant", "no_such_variant"], name="novariant")
        self.assertEqual(rc, mr.EXIT_INPUT, err)
        self.assertIn("cannot select the variant no_such_variant", err)
        self.assertFalse(written)

    def test_llvm_variant_renders_the_scalar_image_and_refuses_spot_lights(self):
        """llvm_ad_rgb, in processes of their own (LLVM 15 aborts it): the point-lit plane
        of scalar_rgb's image up to noise, the variant recorded, and a spot light refused
        (its plugin is scalar-only). Skipped where llvm_ad_rgb does not load: it is optional
        (scripts/ensure-mitsuba.sh), scalar_rgb is the tests' variant."""
        g = Gltf()
        g.camera(math.radians(60), [0, 2, 0], LOOK_DOWN)
        self.lit_floor(g, [0.6, 0.5, 0.3])
        g.light({"type": "point", "intensity": 4.0}, [0, 1, 0])
        scene = g.write(self.path("llvm.gltf"))

        def run(variant, scene, name):
            out, se, js = (self.path(name + e) for e in (".exr", ".se.exr", ".json"))
            p = subprocess.run([sys.executable, SCRIPT, scene, "-o", out, "--stderr", se,
                                "--json", js, "--width", "9", "--height", "9", "--spp",
                                "64", "--passes", "8", "--seed", str(SEED),
                                "--variant", variant], capture_output=True, text=True)
            return p, out, se, js

        p, out, se, js = run("llvm_ad_rgb", scene, "llvm")
        if p.returncode != 0:
            self.skipTest(f"llvm_ad_rgb does not render here: {p.stderr.strip()[-300:]}")
        mi = mr.mitsuba()
        mean, stderr = (np.array(mi.Bitmap(f), dtype=np.float64) for f in (out, se))
        with open(js) as f:
            self.assertEqual(json.load(f)["variant"], "llvm_ad_rgb")
        p, out, se, js = run("scalar_rgb", scene, "scalar")
        self.assertEqual(p.returncode, 0, p.stderr)
        ref, ref_se = (np.array(mi.Bitmap(f), dtype=np.float64) for f in (out, se))
        self.assertMatches(mean, np.hypot(stderr, ref_se), ref, what="llvm_ad_rgb vs scalar")
        g.light({"type": "spot", "intensity": 4.0}, [0, 1, 0], LOOK_DOWN)
        p, out, _, _ = run("llvm_ad_rgb", g.write(self.path("llvm-spot.gltf")), "spot")
        self.assertEqual(p.returncode, mr.EXIT_INPUT, p.stderr)
        self.assertIn("need a scalar variant", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_other_unsupported_inputs(self):
        cases = {
            # KHR_materials_specular absent: specularFactor 1 (glTF default), not Lambertian
            "specularFactor 1": self.simple_scene(specular=None),
            "normalTexture": self.simple_scene(normalTexture={"index": 0}),
            "alphaMode MASK": self.simple_scene(alphaMode="MASK"),
        }
        g = self.simple_scene()
        g.doc["meshes"][0]["primitives"][0].pop("material")
        cases["default material"] = g
        g = self.simple_scene()
        g.doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
        cases["KHR_draco_mesh_compression"] = g
        g = self.simple_scene()
        tex = g.texture(self.TEXELS)
        g.doc["materials"][0]["emissiveTexture"] = {
            "index": tex, "extensions": {"KHR_texture_transform": {"scale": [2, 2]}}}
        g.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = g.accessor(
            [[0, 0], [1, 0], [1, 1], [0, 1]])
        cases["KHR_texture_transform"] = g
        g = self.simple_scene()
        g.doc["materials"][0]["emissiveTexture"] = {"index": g.texture(self.TEXELS),
                                                    "texCoord": 1}
        cases["TEXCOORD_1"] = g
        g = self.simple_scene()
        g.doc["meshes"][0]["primitives"][0]["mode"] = 1
        cases["LINES"] = g
        for i, (needle, g) in enumerate(cases.items()):
            rc, err, written = self.convert_rc(g, name=f"case{i}")
            self.assertEqual(rc, mr.EXIT_UNSUPPORTED, f"{needle}: {err}")
            self.assertIn(needle, err)
            self.assertFalse(written)
        # without a camera: an error saying so (no default camera)
        g = self.simple_scene()
        g.doc["nodes"].pop(0)
        g.doc["scenes"][0]["nodes"] = [0]
        g.doc["nodes"][0] = {"mesh": 0}
        rc, err, _ = self.convert_rc(g, name="nocam")
        self.assertEqual(rc, mr.EXIT_INPUT)
        self.assertIn("the file has no camera", err)
        # the direct integrator is depth 1 only
        rc, err, _ = self.convert_rc(self.simple_scene(), ["--max-depth", "2"], name="depth")
        self.assertEqual(rc, mr.EXIT_INPUT)
        self.assertIn("--integrator path", err)

    # --- 9. an area light ------------------------------------------------------------------

    def area_light_scene(self, textured):
        albedo, le, h, a, b = 0.7, np.array([2.0, 1.5, 1.0]), 1.0, 0.5, 0.3
        g = Gltf()
        yfov = math.radians(50)
        g.camera(yfov, [0, 0.5, 0], LOOK_DOWN)  # under the light: it does not block it
        self.lit_floor(g, [albedo] * 3)
        verts = [[-a, h, -b], [a, h, -b], [a, h, b], [-a, h, b]]  # CCW from below: faces -Y
        if textured:
            # a uniform texture, UVs tiled three times (REPEAT): exact only if the emitter
            # is sampled by area, not through its UV parameterisation
            texel = np.full((2, 2, 3), 188)
            scale = srgb_decode(188)
            mat = g.material(base=[0, 0, 0, 1], emissive=list(le / scale / 3), strength=3.0,
                             emissive_texture=g.texture(texel))
            mesh = g.mesh(verts, [0, 1, 2, 0, 2, 3], mat,
                          uvs=[[0, 0], [3, 0], [3, 3], [0, 3]])
        else:
            mat = g.material(base=[0, 0, 0, 1], emissive=list(le))
            mesh = g.mesh(verts, [0, 1, 2, 0, 2, 3], mat)
        g.node(mesh=mesh)
        return g, albedo, le, h, a, b, yfov, verts

    def check_area_light(self, textured):
        g, albedo, le, h, a, b, yfov, verts = self.area_light_scene(textured)
        size = 15
        mean, se, _ = self.render(g, size=size, spp=256, passes=16, name=f"area{textured}")
        o, d = camera_rays(size, size, yfov, [0, 0.5, 0], LOOK_DOWN, sub=6)
        x, _ = hit_plane_y(o, d)
        e = polygon_irradiance(x, np.array([0.0, 1.0, 0.0]), verts).mean(axis=-1)
        ref = albedo / math.pi * e[..., None] * le
        self.assertMatches(mean, se, ref, k=5.0, rel=1e-3, frac=0.97, what="area light")
        # the point below the centre: four corner rectangles' form factors
        f = 4 * rectangle_corner_form_factor(a, b, h)
        centre = albedo * le * f  # a/pi * (pi Le F)
        self.assertAlmostEqual(float(polygon_irradiance(np.zeros(3), np.array([0, 1.0, 0]),
                                                        verts)), math.pi * f, places=9)
        np.testing.assert_allclose(mean[7, 7], centre, rtol=0.01 + 5 * float(
            np.max(se[7, 7] / centre)))

    def test_area_light_irradiance(self):
        self.check_area_light(textured=False)

    def test_textured_area_light_with_repeated_uvs(self):
        self.check_area_light(textured=True)

    # --- the depth convention ---------------------------------------------------------------

    def test_path_depth_convention(self):
        """A floor (albedo a) under a wide emissive ceiling (Le, albedo b, facing down): the
        floor's radiance is a Le after 1 scattering vertex (direct light); a 2nd vertex (on
        the ceiling) adds nothing (the ceiling's only light is itself); a 3rd vertex (the
        floor again) adds a b a Le."""
        a, b, le = 0.5, 0.8, 1.0
        g = Gltf()
        g.camera(math.radians(30), [0, 0.5, 0], LOOK_DOWN)
        pos, idx, _ = floor(1000.0)
        g.node(mesh=g.mesh(pos, idx, g.material(base=[a, a, a, 1])))
        pos, idx, _ = floor(1000.0, y=1.0)
        idx = [idx[i] for i in (0, 2, 1, 3, 5, 4)]  # faces down
        g.node(mesh=g.mesh(pos, idx, g.material(base=[b, b, b, 1], emissive=[le] * 3)))
        expected = {1: a * le, 2: a * le, 3: a * le * (1 + a * b)}
        for depth, value in expected.items():
            mean, se, stats = self.render(g, size=8, spp=64, name=f"depth{depth}",
                                          extra=["--integrator", "path", "--max-depth", depth])
            self.assertEqual(stats["settings"]["mitsuba_integrator"]["max_depth"], depth + 1)
            self.assertMatches(mean, se, np.full(mean.shape, value), rel=2e-3,
                               what=f"depth {depth}")

    # --- the container, accessors and index modes ------------------------------------------

    def test_gltf_bin_and_glb_give_the_same_image(self):
        g, *_ = self.area_light_scene(False)
        images = []
        for form in ("gltf", "bin", "glb"):
            mean, _, _ = self.render(g, size=8, spp=8, passes=2, name=f"f_{form}", form=form)
            images.append(mean)
        np.testing.assert_array_equal(images[0], images[1])
        np.testing.assert_array_equal(images[0], images[2])

    def test_vertex_colours_interleaved_normalized(self):
        g = Gltf()
        yfov = math.radians(40)
        g.camera(yfov, [0, 2, 0], LOOK_DOWN)
        pos, idx, _ = floor(10.0)
        # interleaved POSITION + COLOR_0 (normalized unsigned byte VEC4) with a byteStride
        stride = 16
        data = b"".join(struct.pack("<3f4B", *p, 255, 128, 64, 7) for p in pos)
        view = g.view(data, stride=stride)
        g._list("accessors").append({"bufferView": view, "componentType": 5126, "count": 4,
                                     "type": "VEC3", "min": [-10, 0, -10], "max": [10, 0, 10]})
        pa = len(g.doc["accessors"]) - 1
        g._list("accessors").append({"bufferView": view, "byteOffset": 12,
                                     "componentType": 5121, "normalized": True, "count": 4,
                                     "type": "VEC4"})
        ca = len(g.doc["accessors"]) - 1
        mat = g.material(base=[0.8, 0.8, 0.8, 1])
        g._list("meshes").append({"primitives": [{
            "attributes": {"POSITION": pa, "COLOR_0": ca},
            "indices": g.accessor(np.asarray(idx, dtype=np.uint32), 5125), "material": mat}]})
        g.node(mesh=len(g.doc["meshes"]) - 1)
        g.light({"type": "directional", "intensity": 3.0}, [0, 5, 0], LOOK_DOWN)
        mean, _, _ = self.render(g, size=8, spp=4, passes=2)
        ref = 0.8 * np.array([255, 128, 64]) / 255.0 / math.pi * 3.0
        np.testing.assert_allclose(mean, np.broadcast_to(ref, mean.shape), rtol=1e-5)
        # COLOR_0 times a (uniform) base colour texture times the factor
        g.doc["materials"][mat]["pbrMetallicRoughness"]["baseColorTexture"] = {
            "index": g.texture(np.full((2, 2, 3), [188, 100, 255]))}
        g.doc["meshes"][-1]["primitives"][0]["attributes"]["TEXCOORD_0"] = g.accessor(
            [[0, 0], [0, 1], [1, 1], [1, 0]])
        mean, _, _ = self.render(g, size=8, spp=4, passes=2, name="textured")
        ref = ref * srgb_decode([188, 100, 255])
        np.testing.assert_allclose(mean, np.broadcast_to(ref, mean.shape), rtol=1e-5)

    def test_triangle_strip_and_fan_indices(self):
        strip = mr.triangle_indices(5, [0, 1, 2, 3, 4])
        np.testing.assert_array_equal(strip, [[0, 1, 2], [1, 3, 2], [2, 3, 4]])
        fan = mr.triangle_indices(6, [0, 1, 2, 3])
        np.testing.assert_array_equal(fan, [[1, 2, 0], [2, 3, 0]])

    def test_camera_frame_removes_scale(self):
        m = np.eye(4)
        m[:3, :3] = quat_rot(LOOK_DOWN) @ np.diag([2.0, 3.0, 0.5])
        m[:3, 3] = [1, 2, 3]
        x, y, z, t = mr.rigid_camera_frame(m)
        np.testing.assert_allclose(np.stack([x, y, z], axis=1), quat_rot(LOOK_DOWN), atol=1e-12)
        np.testing.assert_allclose(t, [1, 2, 3])


if __name__ == "__main__":
    unittest.main()
