"""restir from Python: ReSTIR DI on wgpu compute shaders, glTF scenes in, numpy images out.

    import restir
    scene = restir.load("scene.gltf")            # or a bundled scene: restir.load("many-lights")
    image = restir.render(scene, width=256, height=256, spp=64, method="restir", aovs=True)
    image.radiance                               # (H, W, 3) float32, linear Rec.709
    image.albedo, image.normal, image.depth      # with aovs=True
    image.stats                                  # what `restir render --stats-json` writes
    restir.write_exr("out.exr", image)

Every keyword of `render` and `Renderer` is an option of `restir render`, in snake case, with
the CLI's default and validation: the keywords are parsed by the CLI's own parser
(`help(restir.render)` lists them). Errors are SceneError, SettingsError (a ValueError) and
DeviceError, with the CLI's messages. The GIL is released while the GPU renders, and Ctrl-C
stops a render after its current iteration (KeyboardInterrupt).
"""

from __future__ import annotations

import atexit
import dataclasses
import inspect
import os
import textwrap
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union

import numpy as np

from . import _restir
from ._restir import DeviceError, Scene, SceneError, SettingsError

__all__ = [
    "DeviceError",
    "Image",
    "Renderer",
    "Scene",
    "SceneError",
    "SettingsError",
    "load",
    "options",
    "read_exr",
    "render",
    "write_exr",
]
__version__ = _restir.__version__

atexit.register(_restir._cleanup)

load = _restir.load


def options() -> List[Dict[str, Any]]:
    """The keywords of `render` and `Renderer`: one dict per `restir render` option (name,
    option, kind, type, default as the CLI writes it, choices, help), read from the CLI's
    parser."""
    return _restir.render_options()


def _python_default(o: Dict[str, Any]) -> Any:
    """An option's CLI default as the Python value that stands for it."""
    d = o["default"]
    if o["kind"] == "flag":
        return False
    if d is None:
        return None
    t = o["type"]
    if t == "int" or (t == "int_or_auto" and d != "auto"):
        return int(d)
    if t == "float":
        return float(d)
    if t == "bool":
        return d == "true"
    return d


_PY_TYPES = {
    "int": "int",
    "float": "float",
    "bool": "bool",
    "str": "str",
    "int_or_auto": "Union[int, str]",
    "path": "Union[str, os.PathLike]",
    "color": "Tuple[float, float, float]",
    "region": "Tuple[int, int, int, int]",
    "frames": "Union[range, int, str]",
}


def _annotation(o: Dict[str, Any]) -> str:
    t = "bool" if o["kind"] != "value" else _PY_TYPES[o["type"]]
    if o["kind"] == "paired_flag" or (o["kind"] == "value" and o["default"] is None):
        return f"Optional[{t}]"
    return t


def _parameters() -> List[inspect.Parameter]:
    return [
        inspect.Parameter(
            o["name"],
            inspect.Parameter.KEYWORD_ONLY,
            default=_python_default(o),
            annotation=_annotation(o),
        )
        for o in _restir.render_options()
    ]


def _options_doc() -> str:
    lines = []
    for o in _restir.render_options():
        choices = f" ({' | '.join(o['choices'])})" if o["choices"] else ""
        lines.append(f"{o['name']}: {_annotation(o)} = {_python_default(o)!r}{choices}")
        lines.append(f"    {o['option']}: " + " ".join(o["help"].split()))
    body = "\n".join(
        textwrap.fill(l, 96, subsequent_indent="        ") if l.startswith("    ") else l
        for l in lines
    )
    return body


@dataclasses.dataclass
class Image:
    """A rendered image: float32 numpy arrays, row-major from the top-left pixel.

    radiance: (H, W, 3) linear Rec.709 radiance (the EXR's R, G, B);
    variance: (H, W, 3) per-pixel sample variance of the iterations (None from read_exr);
    albedo, normal: (H, W, 3), depth: (H, W) (distance from the camera, 0 where the ray
        escaped), with aovs=True, else None; motion: (H, W, 2), with reuse across frames;
    stats: what `restir render --stats-json` writes (None from read_exr);
    iterations: samples per pixel rendered; origin, full_size: the region's place in the
        full image (a render with `region` or `tile`).
    """

    radiance: np.ndarray
    variance: Optional[np.ndarray] = None
    albedo: Optional[np.ndarray] = None
    normal: Optional[np.ndarray] = None
    depth: Optional[np.ndarray] = None
    motion: Optional[np.ndarray] = None
    stats: Optional[Dict[str, Any]] = None
    iterations: int = 0
    origin: Tuple[int, int] = (0, 0)
    full_size: Optional[Tuple[int, int]] = None
    exr_settings: str = "{}"

    def __array__(self, dtype=None, copy=None):
        return self.radiance if dtype is None else self.radiance.astype(dtype)

    def __repr__(self) -> str:
        h, w = self.radiance.shape[:2]
        aovs = [n for n in ("albedo", "normal", "depth", "motion") if getattr(self, n) is not None]
        return f"restir.Image({w} x {h}, {self.iterations} iterations, aovs={aovs})"


def _image(d: Dict[str, Any]) -> Image:
    return Image(**d)


def render(scene: Union[Scene, str, os.PathLike, None] = None, **options: Any):
    """Renders `scene` (a Scene, a file, a bundled scene's name, or None: the bundled Cornell
    box) as `restir render` would, and returns an Image (with `frames`, a list of them).

    The keywords are `restir render`'s options in snake case with its defaults (below);
    a flag is True or False, an option with a `--no-` form True, False or None (its default).
    Raises SceneError, SettingsError (a ValueError) or DeviceError with the CLI's message,
    and KeyboardInterrupt on Ctrl-C (after the current iteration).
    """
    out = _restir.render(scene, **options)
    if isinstance(out, list):
        return [_image(d) for d in out]
    return _image(out)


class Renderer:
    """A renderer of one scene with one set of options, keeping the device, the scene's
    buffers, the compiled pipelines and the frame buffers between calls.

        r = restir.Renderer(scene, width=256, height=256, spp=64)
        image = r.render()                   # a full render (`spp` or `time_budget`)
        image = r.render(spp=16, seed=3)     # other per-render options
        r.step(4); r.step(4); r.image()      # progressive: 8 iterations, as spp=8 renders
        r.set_camera(position=(0, 1, 3), target=(0, 1, 0), yfov=40)
        for image in r.frames(): ...         # the `frames` option's animation

    The keywords are render()'s (`help(restir.render)`).
    """

    def __init__(self, scene: Union[Scene, str, os.PathLike, None] = None, **options: Any):
        self._options = dict(options)
        self._native = _restir.Renderer(scene, **options)

    def render(self, **options: Any) -> Image:
        """A full render: the constructor's options, with these in place of theirs (all but
        env*, default_light and bvh, which are the scene's)."""
        if not options:
            return _image(self._native.render())
        return _image(self._native.render(**{**self._options, **options}))

    def step(self, iterations: int = 1) -> int:
        """Renders `iterations` more iterations of the progressive image (started again by
        set_camera and render); returns the iterations accumulated. After N iterations the
        image is what render(spp=N) gives."""
        return self._native.step(iterations)

    def image(self) -> Image:
        """The progressive image so far."""
        return _image(self._native.image())

    @property
    def iterations(self) -> int:
        """Iterations accumulated by step()."""
        return self._native.iterations

    def set_camera(self, position=None, target=None, up=None, yfov=None) -> None:
        """Moves the camera of the next renders: from `position` towards `target`, `up` up,
        `yfov` degrees of vertical field of view (None keeps the current one)."""
        self._native.set_camera(position, target, up, yfov)

    @property
    def camera(self) -> Dict[str, Any]:
        """The camera of the next renders: position, forward, up, yfov_degrees."""
        import json

        return json.loads(self._native.camera)

    def render_frame(self, frame: int) -> Image:
        """Frame `frame` of the animation: the camera at time frame / fps (the scene's
        animation, `orbit` or `camera_path`), with reuse across frames as `temporal` says."""
        return _image(self._native.render_frame(frame))

    def frames(self) -> Iterator[Image]:
        """The frames of the `frames` option, in order (as `restir render --frames`)."""
        span = self._native.frame_range
        if span is None:
            raise SettingsError("frames() renders the `frames` option's range: give frames=")
        for f in range(span[0], span[1] + 1):
            yield self.render_frame(f)


def write_exr(path: Union[str, os.PathLike], image: Union[Image, np.ndarray]) -> None:
    """Writes an Image (or an (H, W, 3|4) float32 array) as `restir render` writes its EXR:
    RGBA radiance, and the AOV channels the image has (albedo.{R,G,B}, normal.{X,Y,Z},
    depth.Z, motion.{X,Y}). Raises OSError where the file cannot be written."""
    if not isinstance(image, Image):
        image = Image(radiance=np.ascontiguousarray(image, dtype=np.float32))
    f32 = lambda a: None if a is None else np.ascontiguousarray(a, dtype=np.float32)
    _restir.write_exr(
        os.fspath(path),
        f32(image.radiance),
        albedo=f32(image.albedo),
        normal=f32(image.normal),
        depth=f32(image.depth),
        motion=f32(image.motion),
        iterations=image.iterations,
        settings_json=image.exr_settings,
        origin=tuple(image.origin),
        full_size=None if image.full_size is None else tuple(image.full_size),
    )


def read_exr(path: Union[str, os.PathLike]) -> Image:
    """Reads an EXR (as `restir render` writes them, or any RGB EXR) into an Image: radiance
    from R, G, B, and albedo, normal, depth and motion where the file has them."""
    d = _restir.read_exr(os.fspath(path))
    ch = d["channels"]

    def stack(*names):
        if not all(n in ch for n in names):
            return None
        return np.ascontiguousarray(np.stack([ch[n] for n in names], axis=-1))

    radiance = stack("R", "G", "B")
    if radiance is None:
        raise OSError(f"{os.fspath(path)} has no R, G, B channels")
    depth = ch.get("depth.Z")
    attrs = d["attributes"]
    return Image(
        radiance=radiance,
        albedo=stack("albedo.R", "albedo.G", "albedo.B"),
        normal=stack("normal.X", "normal.Y", "normal.Z"),
        depth=None if depth is None else np.ascontiguousarray(depth),
        motion=stack("motion.X", "motion.Y"),
        iterations=int(attrs.get("restir.iterations", 0)),
        origin=tuple(d["origin"]),
        full_size=tuple(d["full_size"]),
        exr_settings=attrs.get("restir.settings", "{}"),
    )


# The keywords of render() and Renderer() in their signatures and help: read from the CLI's
# parser when the module loads, so that they are the CLI's options by construction.
_SIGNATURE_DOC = "\n\nOptions (restir render's, in snake case):\n\n" + textwrap.indent(_options_doc(), "    ")
render.__signature__ = inspect.Signature(
    [inspect.Parameter("scene", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None)]
    + _parameters(),
    return_annotation="Union[Image, List[Image]]",
)
render.__doc__ = inspect.cleandoc(render.__doc__) + _SIGNATURE_DOC
Renderer.__init__.__signature__ = inspect.Signature(
    [
        inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
        inspect.Parameter("scene", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),
    ]
    + _parameters()
)
Renderer.__doc__ = inspect.cleandoc(Renderer.__doc__) + _SIGNATURE_DOC
