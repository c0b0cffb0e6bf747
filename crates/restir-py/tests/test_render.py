"""The Python renders against the CLI's, bit for bit; shapes, dtypes, progressive rendering,
EXR round trips."""

import json

import numpy as np
import pytest

import restir

SMALL = dict(width=32, height=32, spp=4)


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def assert_same_bits(a, b, what):
    assert a.shape == b.shape, what
    differ = np.count_nonzero(bits(a) != bits(b))
    assert differ == 0, f"{what}: {differ} values differ"


def test_shapes_and_dtypes():
    image = restir.render(**SMALL, aovs=True)
    assert isinstance(image, restir.Image)
    for name, shape in [
        ("radiance", (32, 32, 3)),
        ("variance", (32, 32, 3)),
        ("albedo", (32, 32, 3)),
        ("normal", (32, 32, 3)),
        ("depth", (32, 32)),
    ]:
        a = getattr(image, name)
        assert a.shape == shape and a.dtype == np.float32, name
        assert a.flags["C_CONTIGUOUS"] and a.flags["OWNDATA"] or a.base is not None
    assert image.motion is None
    assert image.iterations == 4
    assert image.stats["iterations"] == 4 and image.stats["settings"]["width"] == 32
    assert set(image.stats["seconds"]) >= {"load", "render", "compile"}
    assert np.asarray(image).shape == (32, 32, 3)
    plain = restir.render(**SMALL)
    assert plain.albedo is None and plain.depth is None


@pytest.mark.parametrize(
    "method,args",
    [
        ("nee", []),
        ("ris", ["--candidates", "4"]),
        ("restir", ["--bias", "pairwise", "--reuse-iterations"]),
    ],
)
def test_the_python_render_is_the_cli_render(tmp_path, cli, method, args):
    exr, stats = tmp_path / "cli.exr", tmp_path / "cli.json"
    cli("render", "-o", exr, "--width", 32, "--height", 32, "--spp", 4, "--method", method,
        "--aovs", "--stats-json", stats, *args)
    kwargs = {a[2:].replace("-", "_"): True for a in args if a.startswith("--reuse")}
    if "--candidates" in args:
        kwargs["candidates"] = 4
    if "--bias" in args:
        kwargs["bias"] = "pairwise"
    image = restir.render(**SMALL, method=method, aovs=True, **kwargs)
    theirs = restir.read_exr(exr)
    for name in ("radiance", "albedo", "normal", "depth"):
        assert_same_bits(getattr(image, name), getattr(theirs, name), f"{method} {name}")
    assert image.stats["settings"] == json.load(open(stats))["settings"]
    # The EXR that restir.write_exr writes is the CLI's: the same channels and pixels, the
    # same restir.settings and restir.iterations attributes (the byte order of the header's
    # attributes is a hash map's, which differs between any two runs).
    ours = tmp_path / "py.exr"
    restir.write_exr(ours, image)
    back = restir.read_exr(ours)
    assert back.exr_settings == theirs.exr_settings and back.iterations == theirs.iterations
    for name in ("radiance", "albedo", "normal", "depth"):
        assert_same_bits(getattr(back, name), getattr(theirs, name), f"written {name}")


def test_a_generated_scene_with_an_environment_matches_the_cli(tmp_path, cli):
    scene = tmp_path / "room.gltf"
    cli("generate-test-scene", "room", 7, "-o", scene)
    exr = tmp_path / "cli.exr"
    cli("render", scene, "-o", exr, "--width", 32, "--height", 24, "--spp", 3,
        "--env-color", "0.2,0.3,0.4", "--max-depth", 2, "--aovs")
    image = restir.render(restir.load(scene), width=32, height=24, spp=3,
                          env_color=(0.2, 0.3, 0.4), max_depth=2, aovs=True)
    theirs = restir.read_exr(exr)
    for name in ("radiance", "albedo", "normal", "depth"):
        assert_same_bits(getattr(image, name), getattr(theirs, name), name)


def test_frames_match_the_cli(tmp_path, cli):
    cli("render", "-o", tmp_path / "f.%d.exr", "--width", 24, "--height", 24, "--spp", 2,
        "--frames", "0..1", "--orbit", 4, "--aovs")
    images = restir.render(width=24, height=24, spp=2, frames=range(0, 2), orbit=4.0, aovs=True)
    assert len(images) == 2
    for f, image in enumerate(images):
        theirs = restir.read_exr(tmp_path / f"f.{f}.exr")
        assert_same_bits(image.radiance, theirs.radiance, f"frame {f}")
        assert_same_bits(image.motion, theirs.motion, f"frame {f} motion")
        assert image.stats["frame"] == f


def test_steps_accumulate_to_the_render_of_their_sum():
    r = restir.Renderer(**SMALL, method="restir", reuse_iterations=True)
    whole = r.render()
    assert r.step(1) == 1
    assert r.step(3) == 4
    assert_same_bits(r.image().radiance, whole.radiance, "steps 1 + 3 against spp 4")
    # Per-render options replace the constructor's.
    assert r.render(spp=2).iterations == 2
    with pytest.raises(restir.SettingsError, match="the scene's"):
        r.render(bvh="bvh2")


def test_set_camera_moves_the_view():
    r = restir.Renderer(**SMALL)
    before = r.render().radiance
    cam = r.camera
    r.set_camera(position=[p + 0.3 for p in cam["position"]], yfov=30)
    assert not np.array_equal(before, r.render().radiance)
    assert abs(r.camera["yfov_degrees"] - 30) < 1e-4


def test_scene_properties():
    scene = restir.load("many-lights")
    assert scene.triangles.shape[1:] == (3, 3) and scene.triangles.dtype == np.float32
    assert scene.lights > 100
    lo, hi = scene.bounds
    assert all(a < b for a, b in zip(lo, hi))
    assert len(scene.cameras) == 1 and "position" in scene.cameras[0]
    assert restir.load().triangles.shape[0] == restir.load("cornell-box").triangles.shape[0]


def test_exr_round_trip(tmp_path):
    image = restir.render(**SMALL, aovs=True)
    restir.write_exr(tmp_path / "a.exr", image)
    back = restir.read_exr(tmp_path / "a.exr")
    for name in ("radiance", "albedo", "normal", "depth"):
        assert_same_bits(getattr(back, name), getattr(image, name), name)
    restir.write_exr(tmp_path / "b.exr", np.ones((4, 5, 3), np.float32))
    assert restir.read_exr(tmp_path / "b.exr").radiance.shape == (4, 5, 3)
    with pytest.raises(OSError):
        restir.write_exr(tmp_path / "missing" / "c.exr", image)
