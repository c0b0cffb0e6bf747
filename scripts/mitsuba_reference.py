#!/usr/bin/env python3
"""Independent reference renderer: a glTF 2.0 scene rendered by Mitsuba 3 (scalar_rgb, or
the variant --variant names).

The glTF file is read here, with json/base64/struct/numpy only (not with the project's Rust
loader, so that the two are independent), converted to a Mitsuba scene under the project's
scene conventions (docs/DESIGN.md, section 3; scripts/README-mitsuba.md), and rendered with
Mitsuba's `direct` or `path` integrator in several independent passes. The mean image and
the per-pixel standard error of the mean are written as linear RGB float32 EXRs.

    python3 scripts/mitsuba_reference.py SCENE.gltf|SCENE.glb -o OUT.exr
        [--stderr OUT.stderr.exr] [--width 256] [--height 256] [--spp 256] [--passes 8]
        [--seed 1] [--integrator direct|path] [--max-depth N] [--json STATS.json]
        [--lenient] [--variant scalar_rgb|llvm_ad_rgb|...]

Requirements: `pip install mitsuba numpy`. Exit codes: 0 success; 1 invalid input or
settings (malformed file, no camera, ...); 2 bad command line (argparse); 3 the scene uses
something that cannot be converted exactly (see --lenient). A variant that Mitsuba cannot
select or whose JIT backend does not load (llvm_ad_rgb without a suitable libLLVM) is exit 1.
"""

import argparse
import base64
import json
import math
import os
import struct
import sys
import time
import urllib.parse

import numpy as np

EXIT_INPUT = 1
EXIT_UNSUPPORTED = 3

# The default variant (--variant overrides it; the project's cache keys read this line).
VARIANT = "scalar_rgb"

# Extensions whose presence in extensionsRequired the converter accepts (it reads them).
SUPPORTED_REQUIRED = (
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
)
# Material extensions that are read; any other one on a used material is ignored with a
# warning, as the project's loader ignores it.
READ_MATERIAL_EXTENSIONS = ("KHR_materials_emissive_strength", "KHR_materials_specular")

GLB_MAGIC = 0x46546C67
GLB_JSON = 0x4E4F534A
GLB_BIN = 0x004E4942

COMPONENTS = {  # componentType -> (numpy dtype, size, normalisation divisor)
    5120: ("<i1", 1, 127.0),
    5121: ("<u1", 1, 255.0),
    5122: ("<i2", 2, 32767.0),
    5123: ("<u2", 2, 65535.0),
    5125: ("<u4", 4, None),
    5126: ("<f4", 4, None),
}
COMPONENT_NAMES = {
    5120: "BYTE", 5121: "UNSIGNED_BYTE", 5122: "SHORT", 5123: "UNSIGNED_SHORT",
    5125: "UNSIGNED_INT", 5126: "FLOAT",
}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
MODE_NAMES = {
    0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES",
    5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN",
}


class InputError(Exception):
    """The file is malformed, or the settings are invalid (exit code 1)."""


class Unsupported(Exception):
    """The scene uses something that cannot be converted exactly (exit code 3)."""


# ---------------------------------------------------------------------------------------
# Small maths helpers (float64).
# ---------------------------------------------------------------------------------------

def srgb_to_linear(c):
    """The sRGB transfer function, decoded (IEC 61966-2-1), elementwise on [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def quaternion_matrix(q):
    """3x3 rotation of a glTF quaternion (x, y, z, w), the usual formula (unit quaternion)."""
    x, y, z, w = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def node_matrix(node, label):
    """The node's local 4x4 transform: `matrix` (column-major) or T * R * S."""
    if "matrix" in node:
        m = node["matrix"]
        if not isinstance(m, list) or len(m) != 16:
            raise InputError(f"{label}.matrix: expected 16 numbers")
        return np.array(m, dtype=np.float64).reshape(4, 4).T
    t = node.get("translation", [0.0, 0.0, 0.0])
    r = node.get("rotation", [0.0, 0.0, 0.0, 1.0])
    s = node.get("scale", [1.0, 1.0, 1.0])
    if len(t) != 3 or len(r) != 4 or len(s) != 3:
        raise InputError(f"{label}: translation/rotation/scale have the wrong length")
    m = np.eye(4)
    m[:3, :3] = quaternion_matrix(r) @ np.diag(np.array(s, dtype=np.float64))
    m[:3, 3] = t
    return m


def rigid_camera_frame(world):
    """The rigid part of a camera's world matrix, as the project takes it: -Z (forward,
    the matrix's Z axis) kept, Y made orthogonal to it, X = Y x Z (scale, shear and any
    mirror removed). Returns (x, y, z, position) or None when degenerate."""
    z = world[:3, 2]
    y0 = world[:3, 1]
    t = world[:3, 3]
    zn = np.linalg.norm(z)
    if not (np.isfinite(zn) and zn > 0):
        return None
    z = z / zn
    y = y0 - z * np.dot(y0, z)
    yn = np.linalg.norm(y)
    if not (np.isfinite(yn) and yn > 0) or not np.all(np.isfinite(t)):
        return None
    y = y / yn
    x = np.cross(y, z)
    return x, y, z, t.copy()


def triangle_indices(mode, idx):
    """Triangle list (n, 3) of a TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN index list, by the
    glTF specification's formulas (strip: p_i = {v_i, v_(i+(1+i%2)), v_(i+(2-i%2))}; fan:
    p_i = {v_(i+1), v_(i+2), v_0})."""
    idx = np.asarray(idx, dtype=np.int64).reshape(-1)
    n = idx.size
    if mode == 4:
        return idx[: (n // 3) * 3].reshape(-1, 3)
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    i = np.arange(n - 2)
    if mode == 5:
        return np.stack([idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]], axis=1)
    if mode == 6:
        return np.stack([idx[i + 1], idx[i + 2], np.full(n - 2, idx[0])], axis=1)
    raise ValueError(mode)


# ---------------------------------------------------------------------------------------
# The glTF container: JSON, buffers, accessors, images.
# ---------------------------------------------------------------------------------------

class GltfFile:
    def __init__(self, path):
        self.path = path
        self.base_dir = os.path.dirname(os.path.abspath(path))
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InputError(f"cannot read {path}: {e.strerror}")
        self.bin_chunk = None
        if data[:4] == b"glTF":
            data = self._parse_glb(data)
        if data.startswith(b"\xef\xbb\xbf"):
            data = data[3:]
        try:
            self.doc = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise InputError(f"{path}: not valid glTF JSON ({e})")
        if not isinstance(self.doc, dict):
            raise InputError(f"{path}: the JSON root is not an object")
        version = str(self.doc.get("asset", {}).get("version", ""))
        if not version.startswith("2."):
            raise InputError(f"{path}: asset.version is {version!r}, not 2.x")
        self._buffers = {}
        self._images = {}

    def _parse_glb(self, data):
        if len(data) < 20:
            raise InputError(f"{self.path}: truncated GLB header")
        magic, version, length = struct.unpack_from("<III", data, 0)
        if magic != GLB_MAGIC or version != 2:
            raise InputError(f"{self.path}: not a version 2 GLB")
        if length > len(data):
            raise InputError(f"{self.path}: truncated GLB ({len(data)} of {length} bytes)")
        offset = 12
        json_chunk = None
        while offset + 8 <= length:
            chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
            start = offset + 8
            end = start + chunk_length
            if end > length:
                raise InputError(f"{self.path}: truncated GLB chunk at byte {offset}")
            if chunk_type == GLB_JSON and json_chunk is None:
                json_chunk = data[start:end]
            elif chunk_type == GLB_BIN and self.bin_chunk is None:
                self.bin_chunk = data[start:end]
            offset = end + ((4 - chunk_length % 4) % 4 if chunk_length % 4 else 0)
        if json_chunk is None:
            raise InputError(f"{self.path}: GLB without a JSON chunk")
        return json_chunk.rstrip(b" \x00")

    def get(self, key, index, label):
        items = self.doc.get(key, [])
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise InputError(f"{label}: index {index!r} out of bounds ({key} has {len(items)})")
        item = items[index]
        if not isinstance(item, dict):
            raise InputError(f"{key}[{index}] is not an object")
        return item

    def _uri_bytes(self, uri, label):
        if uri.startswith("data:"):
            head, sep, payload = uri.partition(",")
            if not sep:
                raise InputError(f"{label}: malformed data URI")
            if head.endswith(";base64"):
                try:
                    return base64.b64decode(payload, validate=False)
                except ValueError as e:
                    raise InputError(f"{label}: bad base64 in data URI ({e})")
            return urllib.parse.unquote_to_bytes(payload)
        file = os.path.join(self.base_dir, urllib.parse.unquote(uri))
        try:
            with open(file, "rb") as f:
                return f.read()
        except OSError as e:
            raise InputError(f"{label}: cannot read {uri!r}: {e.strerror}")

    def buffer(self, index):
        if index in self._buffers:
            return self._buffers[index]
        label = f"buffers[{index}]"
        b = self.get("buffers", index, label)
        if "uri" in b:
            data = self._uri_bytes(b["uri"], label)
        elif index == 0 and self.bin_chunk is not None:
            data = self.bin_chunk
        else:
            raise InputError(f"{label}: no uri and no GLB binary chunk")
        length = b.get("byteLength", len(data))
        if len(data) < length:
            raise InputError(f"{label}: {len(data)} bytes, but byteLength is {length}")
        self._buffers[index] = data
        return data

    def buffer_view(self, index, label):
        v = self.get("bufferViews", index, label)
        data = self.buffer(v.get("buffer"))
        start = v.get("byteOffset", 0)
        length = v.get("byteLength")
        if not isinstance(length, int) or start < 0 or start + length > len(data):
            raise InputError(
                f"bufferViews[{index}]: bytes {start}..{start}+{length} outside its buffer "
                f"({len(data)} bytes)")
        return memoryview(data)[start:start + length], v.get("byteStride")

    def _read_raw(self, view_index, byte_offset, count, ncomp, ctype, label, stride_ok=True):
        dtype, size, _ = COMPONENTS[ctype]
        elem = size * ncomp
        view, stride = self.buffer_view(view_index, label)
        if stride is None or not stride_ok:
            stride = elem
        if stride < elem:
            raise InputError(f"{label}: byteStride {stride} is smaller than an element ({elem})")
        if count == 0:
            return np.zeros((0, ncomp), dtype=dtype)
        need = byte_offset + (count - 1) * stride + elem
        if byte_offset < 0 or need > len(view):
            raise InputError(
                f"{label}: reads {need} bytes of a {len(view)}-byte buffer view")
        arr = np.ndarray(shape=(count, ncomp), dtype=np.dtype(dtype), buffer=view,
                         offset=byte_offset, strides=(stride, size))
        return np.array(arr)

    def accessor(self, index, label, types, ctypes, allow_normalized=(), integer=False):
        """Reads an accessor into (count, n) float64 (or int64 when `integer`); normalized
        integer components are mapped to [0, 1] / [-1, 1] as the specification says."""
        a = self.get("accessors", index, label)
        label = f"{label} (accessors[{index}])"
        atype = a.get("type")
        ctype = a.get("componentType")
        count = a.get("count")
        normalized = bool(a.get("normalized", False))
        if atype not in types:
            raise InputError(f"{label}: type {atype}, expected {' or '.join(types)}")
        if ctype not in COMPONENTS:
            raise InputError(f"{label}: unknown componentType {ctype}")
        if not isinstance(count, int) or count < 0:
            raise InputError(f"{label}: bad count {count!r}")
        ok = ctype in ctypes or (normalized and ctype in allow_normalized)
        if not ok or (normalized and ctype not in allow_normalized):
            kind = ("normalized " if normalized else "") + COMPONENT_NAMES[ctype]
            raise InputError(f"{label}: component type {kind} is not allowed here")
        ncomp = TYPE_SIZES[atype]
        if "bufferView" in a:
            raw = self._read_raw(a["bufferView"], a.get("byteOffset", 0), count, ncomp,
                                 ctype, label)
        else:
            raw = np.zeros((count, ncomp), dtype=COMPONENTS[ctype][0])
        if "sparse" in a:
            sp = a["sparse"]
            n = sp.get("count", 0)
            si = sp.get("indices", {})
            sv = sp.get("values", {})
            ict = si.get("componentType")
            if ict not in (5121, 5123, 5125):
                raise InputError(f"{label}.sparse.indices: bad componentType {ict}")
            ids = self._read_raw(si.get("bufferView"), si.get("byteOffset", 0), n, 1, ict,
                                 f"{label}.sparse.indices", stride_ok=False)[:, 0]
            vals = self._read_raw(sv.get("bufferView"), sv.get("byteOffset", 0), n, ncomp,
                                  ctype, f"{label}.sparse.values", stride_ok=False)
            if n and (ids.max() >= count):
                raise InputError(f"{label}.sparse: index {ids.max()} >= count {count}")
            raw = raw.copy()
            raw[ids.astype(np.int64)] = vals
        if integer:
            return raw.astype(np.int64)
        out = raw.astype(np.float64)
        if normalized:
            div = COMPONENTS[ctype][2]
            out = out / div
            if ctype in (5120, 5122):
                out = np.maximum(out, -1.0)
        return out

    def image(self, index, label, decode):
        """Image `index` as float64 (H, W, C) in [0, 1], C = 1..4; decode(bytes, label)."""
        if index in self._images:
            return self._images[index]
        img = self.get("images", index, label)
        label = f"images[{index}]"
        if "bufferView" in img:
            view, _ = self.buffer_view(img["bufferView"], label)
            data = bytes(view)
        elif "uri" in img:
            data = self._uri_bytes(img["uri"], label)
        else:
            raise InputError(f"{label}: neither uri nor bufferView")
        arr = decode(data, label)
        self._images[index] = arr
        return arr


# ---------------------------------------------------------------------------------------
# Mitsuba plugins written in Python (GltfSpot: scalar variants only).
# ---------------------------------------------------------------------------------------

_MI = None
# The variants whose plugins are registered (Mitsuba keeps plugins per variant).
_REGISTERED = set()


def mitsuba(variant=None):
    """Imports Mitsuba and selects `variant` (None: the one selected, else VARIANT), and
    registers this file's plugins for it, once per variant. A variant Mitsuba cannot select,
    or whose JIT backend does not load (llvm_* without a usable libLLVM), is an InputError."""
    global _MI
    if _MI is None:
        import mitsuba as mi
        _MI = mi
    mi = _MI
    want = variant or mi.variant() or VARIANT
    if mi.variant() != want:
        try:
            mi.set_variant(want)
        except Exception as e:
            raise InputError(f"Mitsuba cannot select the variant {want}: {e}")
        if not want.startswith("scalar"):
            try:  # Dr.Jit starts its backend (and finds libLLVM) at the first array.
                import drjit as dr
                dr.eval(mi.Float([1.0, 2.0]) + 1.0)
            except Exception as e:
                raise InputError(f"the variant {want} does not load: {e}")
    if want not in _REGISTERED:
        mi.set_log_level(mi.LogLevel.Warn)
        _register_plugins(mi)
        _REGISTERED.add(want)
    return mi


def _register_plugins(mi):
    """Registers the plugins below for the selected variant. GltfSpot is written for the
    scalar variants (the converter refuses spot lights under another one)."""

    class GltfSpot(mi.Emitter):
        """A KHR_lights_punctual spot light: radiant intensity I [W/sr] times the glTF
        falloff t^2, t = clamp((cos(theta) - cos(outer)) / (cos(inner) - cos(outer)), 0, 1),
        pure inverse square. A delta-position emitter (Mitsuba's own `spot` has another
        falloff)."""

        def __init__(self, props):
            mi.Emitter.__init__(self, props)
            self.m_flags = mi.EmitterFlags.DeltaPosition
            self.position = [props["px"], props["py"], props["pz"]]
            d = np.array([props["dx"], props["dy"], props["dz"]], dtype=np.float64)
            d /= np.linalg.norm(d)
            self.axis = [float(v) for v in d]
            self.intensity = [props["r"], props["g"], props["b"]]
            self.cos_inner = props["cos_inner"]
            self.cos_outer = props["cos_outer"]

        def falloff(self, to_point):  # unit vector from the light to the point
            c = sum(a * b for a, b in zip(to_point, self.axis))
            t = (c - self.cos_outer) / (self.cos_inner - self.cos_outer)
            t = min(max(t, 0.0), 1.0)
            return t * t

        def sample_direction(self, it, sample, active=True):
            p = it.p
            dx = self.position[0] - p[0]
            dy = self.position[1] - p[1]
            dz = self.position[2] - p[2]
            dist2 = dx * dx + dy * dy + dz * dz
            ds = mi.DirectionSample3f()
            ds.p = mi.Point3f(*self.position)
            ds.n = mi.Normal3f(0.0)
            ds.uv = mi.Point2f(0.0)
            ds.time = it.time
            ds.pdf = 1.0
            ds.delta = True
            ds.emitter = self
            if not dist2 > 0.0:
                ds.d = mi.Vector3f(0.0, 0.0, 1.0)
                ds.dist = 0.0
                return ds, mi.Color3f(0.0)
            dist = math.sqrt(dist2)
            ds.d = mi.Vector3f(dx / dist, dy / dist, dz / dist)
            ds.dist = dist
            f = self.falloff((-dx / dist, -dy / dist, -dz / dist)) / dist2
            return ds, mi.Color3f(*(v * f for v in self.intensity))

        def pdf_direction(self, it, ds, active=True):
            return 0.0

        def eval_direction(self, it, ds, active=True):
            if not ds.dist > 0.0:
                return mi.Color3f(0.0)
            d = ds.d
            f = self.falloff((-d[0], -d[1], -d[2])) / (ds.dist * ds.dist)
            return mi.Color3f(*(v * f for v in self.intensity))

        def eval(self, si, active=True):
            return mi.Color3f(0.0)

        def sample_wavelengths(self, si, sample, active=True):
            return mi.Color3f(0.0), mi.Color3f(1.0)

        def sample_ray(self, time, sample1, sample2, sample3, active=True):
            raise RuntimeError("gltf_spot: sample_ray (light tracing) is not implemented")

        def bbox(self):
            return mi.ScalarBoundingBox3f(mi.ScalarPoint3f(*self.position))

        def traverse(self, callback):
            pass

        def parameters_changed(self, keys):
            pass

        def to_string(self):
            return (f"GltfSpot[position={self.position}, axis={self.axis}, "
                    f"intensity={self.intensity}, cos_inner={self.cos_inner}, "
                    f"cos_outer={self.cos_outer}]")

    class ShapeSampledTexture(mi.Texture):
        """Delegates to a bitmap texture but reports is_spatially_varying() == False. Mitsuba's
        `area` emitter importance-samples a spatially varying radiance texture in UV space
        and maps the sample onto the shape through its UV parameterisation, which is only
        right for a one-to-one [0,1]^2 UV layout (not for REPEAT-wrapped, partial or
        overlapping UVs). With this wrapper it samples the shape by area (exact for any UV
        layout) and evaluates the texture at the sample's UV."""

        def __init__(self, props):
            mi.Texture.__init__(self, props)
            self.inner = props["inner"]

        def eval(self, si, active=True):
            return self.inner.eval(si, active)

        def eval_1(self, si, active=True):
            return self.inner.eval_1(si, active)

        def eval_3(self, si, active=True):
            return self.inner.eval_3(si, active)

        def mean(self):
            return self.inner.mean()

        def max(self):
            return self.inner.max()

        def is_spatially_varying(self):
            return False

        def traverse(self, callback):
            pass

        def parameters_changed(self, keys):
            pass

        def to_string(self):
            return f"ShapeSampledTexture[{self.inner}]"

    class ProductTexture(mi.Texture):
        """The product of two textures (base colour texture * COLOR_0)."""

        def __init__(self, props):
            mi.Texture.__init__(self, props)
            self.a = props["a"]
            self.b = props["b"]

        def eval(self, si, active=True):
            return self.a.eval(si, active) * self.b.eval(si, active)

        def eval_3(self, si, active=True):
            return self.a.eval_3(si, active) * self.b.eval_3(si, active)

        def eval_1(self, si, active=True):
            c = self.eval(si, active)
            return (c[0] + c[1] + c[2]) / 3.0

        def mean(self):
            return self.a.mean() * self.b.mean()

        def max(self):
            return self.a.max() * self.b.max()

        def is_spatially_varying(self):
            return True

        def traverse(self, callback):
            pass

        def parameters_changed(self, keys):
            pass

        def to_string(self):
            return f"ProductTexture[{self.a}, {self.b}]"

    mi.register_emitter("restir_gltf_spot", lambda props: GltfSpot(props))
    mi.register_texture("restir_shape_sampled", lambda props: ShapeSampledTexture(props))
    mi.register_texture("restir_product", lambda props: ProductTexture(props))


def decode_image(data, label):
    """PNG/JPEG bytes -> float64 (H, W, C) in [0, 1], decoded by mi.Bitmap (not linearised)."""
    mi = mitsuba()
    try:
        stream = mi.MemoryStream()
        stream.write(data)
        stream.seek(0)
        bmp = mi.Bitmap(stream)
    except Exception as e:  # Mitsuba raises RuntimeError for undecodable data
        raise InputError(f"{label}: cannot decode the image ({e})")
    arr = np.array(bmp)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.dtype == np.uint8:
        arr = arr.astype(np.float64) / 255.0
    elif arr.dtype == np.uint16:
        arr = arr.astype(np.float64) / 65535.0
    elif arr.dtype == np.uint32:
        arr = arr.astype(np.float64) / 4294967295.0
    else:
        arr = arr.astype(np.float64)
    if arr.shape[2] not in (1, 2, 3, 4):
        raise InputError(f"{label}: {arr.shape[2]} channels")
    return arr


def image_rgb(arr):
    """(H, W, C) -> (H, W, 3): grey is replicated, alpha dropped."""
    c = arr.shape[2]
    if c in (1, 2):
        return np.repeat(arr[:, :, :1], 3, axis=2)
    return arr[:, :, :3]


# ---------------------------------------------------------------------------------------
# The converter.
# ---------------------------------------------------------------------------------------

class Material:
    """What a glTF material becomes: Lambertian reflectance and one-sided emission."""

    def __init__(self):
        self.label = "the default material"
        self.base_factor = np.ones(3)
        self.base_texture = None  # image index
        self.emission = np.zeros(3)  # emissiveFactor * emissiveStrength
        self.emissive_texture = None  # image index
        self.double_sided = False
        self.problems = []

    @property
    def emissive(self):
        return bool(np.any(self.emission > 0))

    @property
    def textured(self):
        return self.base_texture is not None or (self.emissive and self.emissive_texture is not None)


class Converter:
    def __init__(self, gltf, width, height, lenient=False):
        self.g = gltf
        self.doc = gltf.doc
        self.width = width
        self.height = height
        self.lenient = lenient
        self.warnings = []
        self.problems = []  # unsupported features (errors unless lenient)
        self.materials = {}
        self.meshes = []  # (name, dict of numpy arrays, Material)
        self.lights = []  # scene-dict entries
        self.camera = None
        self.counts = {
            "meshes": 0, "triangles": 0, "emitters": 0, "emissive_triangles": 0,
            "lights": 0, "point_lights": 0, "spot_lights": 0, "directional_lights": 0,
            "mesh_instances": 0, "degenerate_triangles_dropped": 0,
        }
        self._bitmap_cache = {}

    def problem(self, msg):
        if msg not in self.problems:
            self.problems.append(msg)

    def warn(self, msg):
        if msg not in self.warnings:
            self.warnings.append(msg)

    # --- the file as a whole -----------------------------------------------------------

    def convert(self):
        doc = self.doc
        for ext in doc.get("extensionsRequired", []):
            if ext not in SUPPORTED_REQUIRED:
                self.problem(f"extensionsRequired lists {ext}, which the converter does not "
                             "read (the file says it cannot be drawn correctly without it)")
        for ext in doc.get("extensionsUsed", []):
            if ext not in SUPPORTED_REQUIRED and ext not in doc.get("extensionsRequired", []):
                self.warn(f"extensionsUsed lists {ext}, which is ignored where it is optional")
        roots = self._roots()
        self._walk(roots)
        if self.camera is None:
            raise InputError("the file has no camera (a perspective camera under the "
                             "default scene); the reference needs the file's camera")
        if self.problems:
            if not self.lenient:
                raise Unsupported(self.problems)
            for p in self.problems:
                self.warn("approximated (--lenient): " + p)
        return self

    def _roots(self):
        doc = self.doc
        scenes = doc.get("scenes", [])
        if "scene" in doc:
            scene = self.g.get("scenes", doc["scene"], "scene")
            return list(scene.get("nodes", []))
        if scenes:
            return list(scenes[0].get("nodes", []) if isinstance(scenes[0], dict) else [])
        self.warn("the file has no scene: rendering every root node")
        nodes = doc.get("nodes", [])
        children = {c for n in nodes if isinstance(n, dict) for c in n.get("children", [])}
        return [i for i in range(len(nodes)) if i not in children]

    def _walk(self, roots):
        visited = set()
        stack = [(r, np.eye(4)) for r in reversed(roots)]
        skinned = 0
        while stack:
            index, parent = stack.pop()
            label = f"nodes[{index}]"
            node = self.g.get("nodes", index, label)
            if index in visited:
                raise InputError(f"{label} is reached twice: the node graph is not a tree")
            visited.add(index)
            world = parent @ node_matrix(node, label)
            if self.camera is None and "camera" in node:
                self._camera(node, index, world)
            light = node.get("extensions", {}).get("KHR_lights_punctual")
            if light is not None and "light" in light:
                self._light(light["light"], index, world)
            if "mesh" in node:
                if "skin" in node:
                    skinned += 1
                self._mesh_instance(node["mesh"], index, world)
            children = node.get("children", [])
            stack.extend((c, world) for c in reversed(children))
        if skinned:
            self.problem(f"{skinned} skinned mesh instance(s): skins are not supported "
                         "(approximated by the bind pose)")

    # --- camera and lights -------------------------------------------------------------

    def _camera(self, node, index, world):
        ci = node["camera"]
        cam = self.g.get("cameras", ci, f"nodes[{index}].camera")
        skip = f"cameras[{ci}] on nodes[{index}]"
        if cam.get("type") != "perspective" or "perspective" not in cam:
            self.warn(f"{skip}: not a perspective camera; it is skipped")
            return
        yfov = cam["perspective"].get("yfov")
        if not isinstance(yfov, (int, float)) or not (0 < yfov < math.pi):
            self.warn(f"{skip}: yfov {yfov!r} is not in (0, pi); it is skipped")
            return
        frame = rigid_camera_frame(world)
        if frame is None:
            self.warn(f"{skip}: its node transform is degenerate; it is skipped")
            return
        x, y, z, t = frame
        self.camera = {"x": x, "y": y, "z": z, "position": t, "yfov": float(yfov),
                       "node": index, "camera": ci}

    def _light(self, li, index, world):
        label = f"KHR_lights_punctual.lights[{li}] on nodes[{index}]"
        lights = self.doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
        if not isinstance(li, int) or not 0 <= li < len(lights):
            raise InputError(f"nodes[{index}].extensions.KHR_lights_punctual.light: index "
                             f"{li!r} out of bounds")
        light = lights[li]
        color = np.array(light.get("color", [1.0, 1.0, 1.0]), dtype=np.float64)
        intensity = float(light.get("intensity", 1.0))
        if color.shape != (3,):
            raise InputError(f"{label}: color must have 3 components")
        if not (np.all(np.isfinite(color)) and np.all(color >= 0) and math.isfinite(intensity)
                and intensity >= 0):
            self.warn(f"{label}: negative or non-finite color/intensity replaced by 0")
            color = np.where(np.isfinite(color) & (color > 0), color, 0.0)
            intensity = intensity if (math.isfinite(intensity) and intensity > 0) else 0.0
        value = color * intensity
        position = world[:3, 3]
        direction = world[:3, :3] @ np.array([0.0, 0.0, -1.0])
        norm = np.linalg.norm(direction)
        if not (np.all(np.isfinite(position)) and np.isfinite(norm) and norm > 0):
            self.warn(f"{label}: its node transform is degenerate; the light is skipped")
            return
        direction = direction / norm
        kind = light.get("type")
        if not np.any(value > 0):
            self.warn(f"{label}: zero intensity; the light is skipped")
            return
        name = f"light_{len(self.lights)}"
        rgb = {"type": "rgb", "value": [float(v) for v in value]}
        if kind == "point":
            entry = {"type": "point", "position": [float(v) for v in position],
                     "intensity": rgb}
            self.counts["point_lights"] += 1
        elif kind == "directional":
            entry = {"type": "directional", "direction": [float(v) for v in direction],
                     "irradiance": rgb}
            self.counts["directional_lights"] += 1
        elif kind == "spot":
            spot = light.get("spot", {})
            inner = float(spot.get("innerConeAngle", 0.0))
            outer = float(spot.get("outerConeAngle", math.pi / 4))
            if not (0 <= inner < outer <= math.pi / 2):
                self.problem(f"{label}: cone angles inner {inner}, outer {outer} are outside "
                             "0 <= inner < outer <= pi/2 (clamped)")
                outer = min(max(outer, 0.0), math.pi / 2)
                inner = min(max(inner, 0.0), outer)
                if inner >= outer:
                    inner = max(0.0, outer - 1e-6)
            entry = {"type": "restir_gltf_spot",
                     "px": float(position[0]), "py": float(position[1]),
                     "pz": float(position[2]),
                     "dx": float(direction[0]), "dy": float(direction[1]),
                     "dz": float(direction[2]),
                     "r": float(value[0]), "g": float(value[1]), "b": float(value[2]),
                     "cos_inner": math.cos(inner), "cos_outer": math.cos(outer)}
            self.counts["spot_lights"] += 1
        else:
            raise InputError(f"{label}: unknown light type {kind!r}")
        self.lights.append((name, entry))
        self.counts["lights"] += 1

    # --- materials ---------------------------------------------------------------------

    def _texture_image(self, info, label, slot):
        """The image index of a textureInfo, with its checks (texCoord, transform)."""
        if not isinstance(info, dict) or "index" not in info:
            raise InputError(f"{label}.{slot}: no texture index")
        ti = info["index"]
        tex = self.g.get("textures", ti, f"{label}.{slot}.index")
        if info.get("texCoord", 0) != 0:
            self.problem(f"{label}: {slot} uses TEXCOORD_{info['texCoord']} (only TEXCOORD_0 "
                         "is supported)")
        if "KHR_texture_transform" in info.get("extensions", {}):
            self.problem(f"{label}: {slot} has KHR_texture_transform (not supported)")
        if "source" not in tex:
            self.problem(f"textures[{ti}] (used by {label}.{slot}) has no source image "
                         f"(extensions {sorted(tex.get('extensions', {}))}; the texture is "
                         "left out)")
            return None
        if "sampler" in tex:
            s = self.g.get("samplers", tex["sampler"], f"textures[{ti}].sampler")
            if (s.get("wrapS", 10497) != 10497 or s.get("wrapT", 10497) != 10497
                    or s.get("magFilter", 9729) != 9729):
                self.warn(f"textures[{ti}]: its sampler is ignored; REPEAT wrapping and "
                          "bilinear filtering are used, as the project does")
        return tex["source"]

    def material(self, index):
        if index in self.materials:
            return self.materials[index]
        m = Material()
        if index is None:
            m.problems.append("a primitive without a material uses glTF's default material, "
                              "which has metallicFactor 1 (not Lambertian)")
        else:
            mat = self.g.get("materials", index, "material")
            name = mat.get("name")
            label = f"materials[{index}]" + (f" ({name!r})" if name else "")
            m.label = label
            pbr = mat.get("pbrMetallicRoughness", {})
            exts = mat.get("extensions", {})
            factor = pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0])
            if len(factor) != 4:
                raise InputError(f"{label}.baseColorFactor: expected 4 numbers")
            m.base_factor = np.array(factor[:3], dtype=np.float64)
            metallic = float(pbr.get("metallicFactor", 1.0))
            spec_ext = exts.get("KHR_materials_specular")
            specular = 1.0 if spec_ext is None else float(spec_ext.get("specularFactor", 1.0))
            why = []
            if metallic != 0:
                why.append(f"metallicFactor {metallic:g}"
                           + (" (the glTF default)" if "metallicFactor" not in pbr else ""))
            if specular != 0:
                why.append(f"specularFactor {specular:g}"
                           + (" (KHR_materials_specular absent: the glTF default is 1)"
                              if spec_ext is None else
                              " (KHR_materials_specular's default is 1)"
                              if "specularFactor" not in spec_ext else ""))
            if why:
                m.problems.append(f"{label} is not Lambertian ({', '.join(why)}; Lambertian "
                                  "needs metallicFactor 0 and KHR_materials_specular "
                                  "specularFactor 0)")
            # With metallicFactor 0 and specularFactor 0 the metallic-roughness and
            # specular textures multiply 0: the material is exactly Lambertian anyway.
            if "baseColorTexture" in pbr:
                m.base_texture = (self._texture_image(pbr["baseColorTexture"], label,
                                                      "baseColorTexture"))
            if "normalTexture" in mat:
                m.problems.append(f"{label} has a normalTexture (normal maps are not "
                                  "supported)")
            if "occlusionTexture" in mat:
                self.warn(f"{label}: occlusionTexture ignored (as the project does)")
            mode = mat.get("alphaMode", "OPAQUE")
            if mode != "OPAQUE":
                m.problems.append(f"{label} has alphaMode {mode} (only OPAQUE is supported)")
            m.double_sided = bool(mat.get("doubleSided", False))
            emissive = mat.get("emissiveFactor", [0.0, 0.0, 0.0])
            if len(emissive) != 3:
                raise InputError(f"{label}.emissiveFactor: expected 3 numbers")
            strength = float(exts.get("KHR_materials_emissive_strength", {})
                             .get("emissiveStrength", 1.0))
            m.emission = np.array(emissive, dtype=np.float64) * strength
            if "emissiveTexture" in mat:
                img = self._texture_image(mat["emissiveTexture"], label, "emissiveTexture")
                if m.emissive:
                    m.emissive_texture = img
            for v, what in ((m.base_factor, "baseColorFactor"), (m.emission, "emission")):
                if not (np.all(np.isfinite(v)) and np.all(v >= 0)):
                    self.warn(f"{label}: negative or non-finite {what} replaced by 0")
                    v[~(np.isfinite(v) & (v >= 0))] = 0.0
            for ext in exts:
                if ext not in READ_MATERIAL_EXTENSIONS:
                    self.warn(f"{label}: extension {ext} ignored (as the project does)")
        for p in m.problems:
            self.problem(p)
        self.materials[index] = m
        return m

    # --- meshes ------------------------------------------------------------------------

    def _mesh_instance(self, mi_index, node_index, world):
        mesh = self.g.get("meshes", mi_index, f"nodes[{node_index}].mesh")
        self.counts["mesh_instances"] += 1
        name = mesh.get("name")
        mlabel = f"meshes[{mi_index}]" + (f" ({name!r})" if name else "")
        if not np.all(np.isfinite(world)):
            raise InputError(f"nodes[{node_index}]: non-finite world transform")
        linear = world[:3, :3]
        det = float(np.linalg.det(linear))
        normal_matrix = np.linalg.inv(linear).T if det != 0 else np.zeros((3, 3))
        for pi, prim in enumerate(mesh.get("primitives", [])):
            label = f"{mlabel}, primitive {pi}"
            mode = prim.get("mode", 4)
            if mode not in MODE_NAMES:
                raise InputError(f"{label}: unknown mode {mode!r}")
            if mode in (0, 1, 2, 3):
                self.problem(f"{label}: mode {MODE_NAMES[mode]} has no triangles (only "
                             "triangle modes are supported; skipped)")
                continue
            if prim.get("targets"):
                self.problem(f"{label}: morph targets are not supported (ignored)")
            attrs = prim.get("attributes", {})
            if "POSITION" not in attrs:
                raise InputError(f"{label}: no POSITION attribute")
            pos = self.g.accessor(attrs["POSITION"], f"{label} POSITION", ("VEC3",), (5126,))
            nv = pos.shape[0]

            def optional(sem, types, ctypes, norm=()):
                if sem not in attrs:
                    return None
                v = self.g.accessor(attrs[sem], f"{label} {sem}", types, ctypes, norm)
                if v.shape[0] != nv:
                    raise InputError(f"{label} {sem}: {v.shape[0]} elements but POSITION "
                                     f"has {nv}")
                return v

            normals = optional("NORMAL", ("VEC3",), (5126,))
            uvs = optional("TEXCOORD_0", ("VEC2",), (5126,), (5121, 5123))
            colors = optional("COLOR_0", ("VEC3", "VEC4"), (5126,), (5121, 5123))
            if "indices" in prim:
                idx = self.g.accessor(prim["indices"], f"{label} indices", ("SCALAR",),
                                      (5121, 5123, 5125), integer=True)[:, 0]
                if idx.size and (idx.min() < 0 or idx.max() >= nv):
                    raise InputError(f"{label} indices: index {int(idx.max())} out of range "
                                     f"({nv} vertices)")
            else:
                idx = np.arange(nv)
            tris = triangle_indices(mode, idx)
            material = self.material(prim.get("material"))
            if material.textured and uvs is None:
                self.problem(f"{label}: {material.label} has a texture but the primitive has "
                             "no TEXCOORD_0 (looked up at uv (0, 0))")
                uvs = np.zeros((nv, 2))
            # World space: positions by M, normals by M^-T.
            wpos = pos @ linear.T + world[:3, 3]
            if det < 0:  # a mirroring node: keep glTF's front (CCW in world space)
                tris = tris[:, [0, 2, 1]]
            p0, p1, p2 = wpos[tris[:, 0]], wpos[tris[:, 1]], wpos[tris[:, 2]]
            cross = np.cross(p1 - p0, p2 - p0)
            area2 = np.linalg.norm(cross, axis=1)
            keep = np.isfinite(area2) & (area2 > 0)
            dropped = int((~keep).sum())
            if dropped:
                self.counts["degenerate_triangles_dropped"] += dropped
            tris = tris[keep]
            cross = cross[keep]
            if tris.shape[0] == 0:
                continue
            wn = None
            if normals is not None:
                wn = normals @ normal_matrix.T
                ln = np.linalg.norm(wn, axis=1)
                used = np.unique(tris)
                bad = ~(np.isfinite(ln[used]) & (ln[used] > 0))
                if np.any(bad):
                    self.warn(f"{label}: zero or non-finite normals; face normals are used "
                              "for the whole primitive")
                    wn = None
                else:
                    wn = wn / np.where(ln > 0, ln, 1.0)[:, None]
            if material.emissive and wn is not None:
                # Mitsuba's area emitter emits on the side of the shading normal: emitters
                # get face normals (from the winding), which also shade their reflection.
                fn = cross / np.linalg.norm(cross, axis=1)[:, None]
                dev = min(float(np.min(np.sum(wn[tris[:, k]] * fn, axis=1))) for k in range(3))
                if dev < 0.9999:
                    self.warn(f"{label}: emissive, so shaded with face normals (its NORMALs "
                              "deviate from them; its reflection is approximate)")
                wn = None
            elif wn is not None:
                fn = cross / np.linalg.norm(cross, axis=1)[:, None]
                if any(np.any(np.sum(wn[tris[:, k]] * fn, axis=1) < 0) for k in range(3)):
                    self.warn(f"{label}: some vertex normals point to the back of their "
                              "triangle's winding; Mitsuba's one-sided diffuse follows the "
                              "shading normal there")
            # Compact to the vertices the triangles use.
            used, inverse = np.unique(tris.reshape(-1), return_inverse=True)
            faces = inverse.reshape(-1, 3)
            data = {
                "positions": wpos[used],
                "faces": faces,
                "normals": None if wn is None else wn[used],
                "uvs": None if uvs is None else uvs[used],
                "colors": None if colors is None else colors[used, :3],
            }
            mname = f"mesh_{len(self.meshes)}_node{node_index}_mesh{mi_index}_prim{pi}"
            self.meshes.append((mname, data, material))
            self.counts["meshes"] += 1
            self.counts["triangles"] += faces.shape[0]
            if material.emissive:
                self.counts["emitters"] += 1
                self.counts["emissive_triangles"] += faces.shape[0]

    # --- Mitsuba objects ---------------------------------------------------------------

    def _bitmap_texture(self, image, factor, kind):
        """A raw bilinear REPEAT bitmap texture of the sRGB-decoded image times `factor`."""
        key = (image, tuple(float(v) for v in factor), kind)
        if key in self._bitmap_cache:
            return self._bitmap_cache[key]
        mi = mitsuba()
        arr = self.g.image(image, f"{kind} image", decode_image)
        linear = srgb_to_linear(image_rgb(arr)) * np.asarray(factor)[None, None, :]
        bmp = mi.Bitmap(np.ascontiguousarray(linear.astype(np.float32)),
                        pixel_format=mi.Bitmap.PixelFormat.RGB)
        tex = {"type": "bitmap", "bitmap": bmp, "raw": True, "filter_type": "bilinear",
               "wrap_mode": "repeat"}
        self._bitmap_cache[key] = tex
        return tex

    def _reflectance(self, material, has_colors):
        if material.base_texture is not None:
            tex = self._bitmap_texture(material.base_texture, material.base_factor, "base")
            if has_colors:
                return {"type": "restir_product", "a": tex,
                        "b": {"type": "mesh_attribute", "name": "vertex_color"}}
            return tex
        if has_colors:  # the factor is premultiplied into the vertex colours
            return {"type": "mesh_attribute", "name": "vertex_color"}
        return {"type": "rgb", "value": [float(v) for v in material.base_factor]}

    def build_mitsuba_meshes(self):
        """The scene's meshes as mi.Mesh objects, in world space."""
        mi = mitsuba()
        out = []
        for name, d, material in self.meshes:
            has_colors = d["colors"] is not None
            bsdf = {"type": "diffuse", "reflectance": self._reflectance(material, has_colors)}
            if material.double_sided:
                bsdf = {"type": "twosided", "bsdf": bsdf}
            props = mi.Properties()
            props["bsdf"] = mi.load_dict(bsdf)
            if material.emissive:
                if material.emissive_texture is not None:
                    radiance = {"type": "restir_shape_sampled",
                                "inner": self._bitmap_texture(material.emissive_texture,
                                                              material.emission, "emissive")}
                else:
                    radiance = {"type": "rgb",
                                "value": [float(v) for v in material.emission]}
                props["emitter"] = mi.load_dict({"type": "area", "radiance": radiance})
            nv = d["positions"].shape[0]
            nf = d["faces"].shape[0]
            has_uv = d["uvs"] is not None
            has_n = d["normals"] is not None
            mesh = mi.Mesh(name, nv, nf, props, has_vertex_normals=has_n,
                           has_vertex_texcoords=has_uv)
            if has_colors:
                colors = d["colors"]
                if material.base_texture is None:
                    colors = colors * material.base_factor[None, :]
                mesh.add_attribute("vertex_color", 3,
                                   colors.astype(np.float32).reshape(-1).tolist())
            params = mi.traverse(mesh)
            params["vertex_positions"] = d["positions"].astype(np.float32).reshape(-1)
            params["faces"] = d["faces"].astype(np.uint32).reshape(-1)
            if has_n:
                params["vertex_normals"] = d["normals"].astype(np.float32).reshape(-1)
            if has_uv:
                params["vertex_texcoords"] = d["uvs"].astype(np.float32).reshape(-1)
            params.update()
            out.append((name, mesh))
        return out

    def sensor(self, spp):
        cam = self.camera
        x, y, z, t = cam["x"], cam["y"], cam["z"], cam["position"]
        # Mitsuba's perspective camera looks along its local +Z with +Y up and its local +X
        # to the image's LEFT; glTF's looks along -Z with +X to the right. Hence
        # to_world = [x y z t] * diag(-1, 1, -1, 1) (a rotation by pi about Y).
        m = np.eye(4)
        m[:3, 0] = -x
        m[:3, 1] = y
        m[:3, 2] = -z
        m[:3, 3] = t
        # Clip planes from the scene's extent (Mitsuba's defaults are 0.01 and 1e4).
        pts = [t[None, :]] + [d["positions"] for _, d, _ in self.meshes]
        allp = np.concatenate(pts, axis=0)
        extent = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0)))
        extent = max(extent, 1e-3)
        mi = mitsuba()
        return {
            "type": "perspective",
            "fov": math.degrees(cam["yfov"]),
            "fov_axis": "y",
            "near_clip": 1e-5 * extent,
            "far_clip": 10.0 * extent,
            "to_world": mi.ScalarTransform4f(m),
            "film": {
                "type": "hdrfilm", "width": self.width, "height": self.height,
                "pixel_format": "rgb", "component_format": "float32",
                "sample_border": False, "rfilter": {"type": "box"},
            },
            "sampler": {"type": "independent", "sample_count": spp},
        }


def integrator_dict(integrator, max_depth):
    """Mitsuba's integrator for the project's depth N (N scattering vertices; 1 = direct
    light only): Mitsuba's max_depth counts the camera segment too, so it is N + 1."""
    if integrator == "direct":
        return {"type": "direct", "emitter_samples": 1, "bsdf_samples": 1}
    # rr_depth past max_depth: Russian roulette never ends a path (no extra variance;
    # it would not bias the image either way).
    return {"type": "path", "max_depth": max_depth + 1, "rr_depth": max_depth + 2,
            "hide_emitters": False}


def pass_seed(seed, i):
    return (seed * 1000003 + i) % (2 ** 32)


def write_exrs(images):
    """Writes {path: image} as RGB float32 EXRs: all to temporary files first, then renamed,
    so that a failure leaves none of them."""
    mi = mitsuba()
    done = []
    try:
        for path, image in images.items():
            bmp = mi.Bitmap(np.ascontiguousarray(image.astype(np.float32)),
                            pixel_format=mi.Bitmap.PixelFormat.RGB)
            tmp = path + ".tmp.exr"
            bmp.write(tmp)
            done.append((tmp, path))
        for tmp, path in done:
            os.replace(tmp, path)
    except (OSError, RuntimeError) as e:
        for tmp, _ in done:
            if os.path.exists(tmp):
                os.remove(tmp)
        raise InputError(f"cannot write {path}: {e}")


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Render a glTF 2.0 scene with Mitsuba 3 (scalar_rgb by default) under the "
                    "project's scene conventions: the independent reference of the tests.")
    p.add_argument("scene", help="SCENE.gltf or SCENE.glb")
    p.add_argument("-o", "--output", required=True, help="mean image (RGB float32 EXR)")
    p.add_argument("--stderr", help="per-pixel standard error of the mean (RGB float32 EXR)")
    p.add_argument("--width", type=int, default=256)
    p.add_argument("--height", type=int, default=256)
    p.add_argument("--spp", type=int, default=256, help="samples per pixel in all")
    p.add_argument("--passes", type=int, default=8,
                   help="independent passes of spp/passes samples (for the standard error)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--integrator", choices=("direct", "path"), default="direct")
    p.add_argument("--max-depth", type=int, default=None,
                   help="the project's depth: scattering vertices of a path, 1 = direct "
                        "light only (Mitsuba's path max_depth is this + 1); default 1")
    p.add_argument("--json", help="write statistics and settings to this JSON file")
    p.add_argument("--lenient", action="store_true",
                   help="convert unsupported features approximately, with warnings")
    p.add_argument("--variant", default=VARIANT,
                   help=f"the Mitsuba variant (default {VARIANT}; e.g. llvm_ad_rgb, which "
                        "needs libLLVM: Dr.Jit loads the newest it finds, "
                        "DRJIT_LIBLLVM_PATH forces one)")
    return p.parse_args(argv)


def check_settings(args):
    for name in ("width", "height", "spp", "passes"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name} must be at least 1")
    if args.spp % args.passes:
        raise InputError(f"--spp {args.spp} is not a multiple of --passes {args.passes}")
    if args.stderr and args.passes < 2:
        raise InputError("--stderr needs --passes 2 or more")
    if args.max_depth is None:
        args.max_depth = 1
    if args.max_depth < 1:
        raise InputError("--max-depth must be at least 1 (1 = direct light only)")
    if args.integrator == "direct" and args.max_depth != 1:
        raise InputError("--integrator direct renders depth 1 (direct light) only; use "
                         "--integrator path for --max-depth above 1")
    if args.seed < 0:
        raise InputError("--seed must be non-negative")


def run(args):
    t0 = time.perf_counter()
    check_settings(args)
    mi = mitsuba(args.variant)
    gltf = GltfFile(args.scene)
    conv = Converter(gltf, args.width, args.height, lenient=args.lenient).convert()
    if conv.counts["spot_lights"] and not args.variant.startswith("scalar"):
        raise InputError(f"spot lights (the restir_gltf_spot plugin) need a scalar variant, "
                         f"not {args.variant}")
    spp_pass = args.spp // args.passes
    scene_dict = {"type": "scene", "sensor": conv.sensor(spp_pass),
                  "integrator": integrator_dict(args.integrator, args.max_depth)}
    for name, mesh in conv.build_mitsuba_meshes():
        scene_dict[name] = mesh
    for name, entry in conv.lights:
        scene_dict[name] = entry
    try:
        scene = mi.load_dict(scene_dict)
    except Exception as e:
        raise InputError(f"Mitsuba could not build the scene: {e}")
    t1 = time.perf_counter()
    seeds = [pass_seed(args.seed, i) for i in range(args.passes)]
    total = np.zeros((args.height, args.width, 3))
    total2 = np.zeros((args.height, args.width, 3))
    pass_seconds = []
    for s in seeds:
        ts = time.perf_counter()
        img = np.array(mi.render(scene, seed=s, spp=spp_pass), dtype=np.float64)[:, :, :3]
        pass_seconds.append(time.perf_counter() - ts)
        total += img
        total2 += img * img
    t2 = time.perf_counter()
    n = args.passes
    mean = total / n
    stderr = None
    if n >= 2:
        var = np.maximum(total2 - n * mean * mean, 0.0) / (n - 1)
        stderr = np.sqrt(var / n)
    if not np.all(np.isfinite(mean)):
        conv.warn(f"{int((~np.isfinite(mean)).sum())} non-finite values in the mean image")
    images = {args.output: mean}
    if args.stderr:
        images[args.stderr] = stderr
    write_exrs(images)
    t3 = time.perf_counter()
    if args.json:
        stats = {
            "renderer": "mitsuba",
            "mitsuba_version": mi.__version__,
            "variant": args.variant,
            "scene": args.scene,
            "exact": not conv.problems,
            "settings": {
                "width": args.width, "height": args.height, "spp": args.spp,
                "passes": args.passes, "spp_per_pass": spp_pass, "seed": args.seed,
                "pass_seeds": seeds, "integrator": args.integrator,
                "max_depth": args.max_depth, "lenient": args.lenient,
                "mitsuba_integrator": integrator_dict(args.integrator, args.max_depth),
                "rfilter": "box", "sampler": "independent", "output": args.output,
                "stderr": args.stderr,
            },
            "camera": {"node": conv.camera["node"], "camera": conv.camera["camera"],
                       "yfov": conv.camera["yfov"],
                       "position": [float(v) for v in conv.camera["position"]]},
            "seconds": {"convert": t1 - t0, "render": t2 - t1, "passes": pass_seconds,
                        "write": t3 - t2, "total": t3 - t0},
            "counts": conv.counts,
            "mean": [float(v) for v in mean.reshape(-1, 3).mean(axis=0)],
            "warnings": conv.warnings,
        }
        try:
            with open(args.json, "w") as f:
                json.dump(stats, f, indent=2)
                f.write("\n")
        except OSError as e:
            raise InputError(f"cannot write {args.json}: {e.strerror}")
    for w in conv.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return mean, stderr, conv


def main(argv=None):
    args = parse_args(argv)
    try:
        run(args)
    except Unsupported as e:
        problems = e.args[0]
        print(f"error: {args.scene} cannot be converted exactly; unsupported:", file=sys.stderr)
        for p in problems:
            print(f"  - {p}", file=sys.stderr)
        print("(--lenient converts it approximately, as Lambertian with the base colour)",
              file=sys.stderr)
        return EXIT_UNSUPPORTED
    except InputError as e:
        print(f"error: {args.scene}: {e}", file=sys.stderr)
        return EXIT_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
