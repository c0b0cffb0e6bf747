"""The extension module's behaviour: exceptions with the CLI's messages, Ctrl-C, the GIL,
memory over many renders."""

import _thread
import threading
import time

import pytest

import restir


def test_a_missing_or_malformed_scene_is_a_scene_error(tmp_path, cli):
    with pytest.raises(restir.SceneError, match="nope.gltf"):
        restir.load(tmp_path / "nope.gltf")
    bad = tmp_path / "bad.gltf"
    bad.write_text("{ not json")
    with pytest.raises(restir.SceneError) as e:
        restir.load(bad)
    theirs = cli("render", bad, "-o", tmp_path / "x.exr", check=False).stderr
    assert str(e.value) in theirs, (str(e.value), theirs)


def test_a_bad_option_is_a_settings_error_with_the_cli_message(tmp_path, cli):
    with pytest.raises(restir.SettingsError) as e:
        restir.render(width=8, height=8, neighbors=1000)
    assert isinstance(e.value, ValueError)
    theirs = cli("render", "--neighbors", 1000, "-o", tmp_path / "x.exr", check=False).stderr
    assert str(e.value) in theirs, (str(e.value), theirs)
    with pytest.raises(restir.SettingsError, match="bogus"):
        restir.render(method="bogus")
    with pytest.raises(restir.SettingsError, match="at least 1 x 1"):
        restir.render(width=0)
    with pytest.raises(TypeError, match="unexpected keyword"):
        restir.render(widht=8)
    with pytest.raises(TypeError, match="flag"):
        restir.render(aovs="yes")


def test_an_impossible_size_is_a_device_error():
    # Reuse across frames keeps the whole image in one tile: 16384 x 16384 pixels are more
    # than one tile's buffers may hold on any device.
    with pytest.raises(restir.DeviceError, match="tiles"):
        restir.render(width=16384, height=16384, spp=1, frames=0)


def test_ctrl_c_stops_a_render_within_an_iteration():
    r = restir.Renderer(width=96, height=96, spp=100000)
    start = time.perf_counter()
    r.render(spp=2)
    iteration = (time.perf_counter() - start) / 2
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        r.render()
    late = time.perf_counter() - start - 0.5
    timer.join()
    assert late < 2 * iteration + 0.2, (late, iteration)
    # The renderer still works.
    assert r.render(spp=1).iterations == 1


def test_the_gil_is_released_while_the_gpu_renders():
    r = restir.Renderer(width=64, height=64, spp=12)
    r.render(spp=1)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    r.render()
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(during) > 0.3 * (end - start) / 0.005, (len(during), end - start)


def rss_kib():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def test_two_hundred_renders_keep_memory_flat():
    r = restir.Renderer(width=32, height=32, spp=1, aovs=True)
    for _ in range(20):
        r.render()
    restir.render(width=32, height=32, spp=1)
    before = rss_kib()
    for _ in range(200):
        image = r.render()
        assert image.radiance.shape == (32, 32, 3)
    for _ in range(10):
        restir.render(width=32, height=32, spp=1)
    after = rss_kib()
    assert after < 1.10 * before, (before, after)


def test_help_shows_the_options():
    doc = restir.render.__doc__
    for name in ("max_depth", "light_sampler", "time_budget", "--neighbors"):
        assert name in doc, name
    import inspect

    params = inspect.signature(restir.render).parameters
    assert params["width"].default == 512 and params["method"].default == "restir"
    assert params["reuse_iterations"].default is None and params["aovs"].default is False
