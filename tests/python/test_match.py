"""The matchers from Python on Middlebury Cones (Pandora's copy): the same disparities as the CLI's
`satstereo match`, options as keyword arguments or objects, cancellation through the callback, the
GIL released while matching, and the metrics as `satstereo eval stereo` gives them."""

import json
import sys
import threading

import numpy as np
import pytest
from osgeo import gdal

import satstereo


@pytest.fixture(scope="module")
def cones(data):
    folder = data("middlebury_cones_pandora")
    read = lambda name: gdal.Open(str(folder / name)).ReadAsArray()  # noqa: E731
    return {
        "folder": folder,
        "left": read("Cones_LEFT.tif"),
        "right": read("Cones_RIGHT.tif"),
        "truth": read("Cones_LEFT_GT.tif").astype(np.float32),
    }


def read_tif(path):
    return gdal.Open(str(path)).ReadAsArray()


def test_match_gives_the_cli_disparities(cones, cli, tmp_path):
    out = tmp_path / "d.tif"
    cli("match", cones["folder"] / "Cones_LEFT.tif", cones["folder"] / "Cones_RIGHT.tif", "--out", out,
        "--disparity-range", 0, 63, "-q")
    # The CLI widens 8-bit images to 16 bits; so does this call.
    result = satstereo.match(cones["left"].astype(np.uint16), cones["right"].astype(np.uint16), min_disparity=0,
                             max_disparity=63)
    d = result["disparity"]
    assert d.dtype == np.float32 and d.shape == cones["left"].shape
    np.testing.assert_array_equal(d, read_tif(out))  # NaN where the CLI has NaN
    np.testing.assert_array_equal(result["confidence"], read_tif(tmp_path / "d_confidence.tif"))
    s = result["summary"]
    assert s["valid_pixels"] == int(np.isfinite(d).sum())
    assert s["width"] == 450 and s["disparities"] == 64 and s["simd_target"]


def test_options_objects_and_keywords_are_one_thing(cones):
    left, right = cones["left"], cones["right"]
    options = satstereo.SgmOptions(min_disparity=0, max_disparity=63, method="sgm", paths=8)
    a = satstereo.match(left, right, options)
    b = satstereo.match(left, right, min_disparity=0, max_disparity=63, method="sgm", paths=8)
    c = satstereo.match(left, right, options.to_dict())
    np.testing.assert_array_equal(a["disparity"], b["disparity"])
    np.testing.assert_array_equal(a["disparity"], c["disparity"])
    # A keyword wins over the object.
    narrow = satstereo.match(left, right, options, max_disparity=31)
    assert np.nanmax(narrow["disparity"]) <= 31.5
    # The C++ defaults, by the C++ names.
    assert {f["name"]: f["default"] for f in satstereo.SgmOptions.fields()}["p2"] == satstereo.SgmOptions().p2 == 48
    with pytest.raises(satstereo.InvalidInputError, match="bogus"):
        satstereo.match(left, right, bogus=3)
    with pytest.raises(satstereo.InvalidInputError, match="P1 <= P2"):
        satstereo.match(left, right, p1=20, p2=10)
    with pytest.raises(satstereo.InvalidInputError, match="uint8 or uint16"):
        satstereo.match(left.astype(np.float32), right.astype(np.float32))
    with pytest.raises(satstereo.InvalidInputError, match="2-D"):
        satstereo.match(left[0], right[0])


def test_no_copy_of_strided_views_and_a_copy_of_others(cones):
    # A crop of rows with contiguous rows is read in place; a column-strided view is converted.
    left, right = cones["left"], cones["right"]
    crop = satstereo.match(left[10:200, 20:300], right[10:200, 20:300], min_disparity=0, max_disparity=63)
    copied = satstereo.match(np.ascontiguousarray(left[10:200, 20:300]), np.ascontiguousarray(right[10:200, 20:300]),
                             min_disparity=0, max_disparity=63)
    np.testing.assert_array_equal(crop["disparity"], copied["disparity"])
    flipped = satstereo.match(left[:, ::-1][:, ::-1], right[:, ::-1][:, ::-1], min_disparity=0, max_disparity=63)
    full = satstereo.match(left, right, min_disparity=0, max_disparity=63)
    np.testing.assert_array_equal(flipped["disparity"], full["disparity"])


def test_the_progress_callback_cancels_and_its_errors_surface(cones):
    calls = []

    def stop(fraction, message):
        calls.append((fraction, message))
        return False

    with pytest.raises(satstereo.CancelledError) as e:
        satstereo.match(cones["left"], cones["right"], max_disparity=63, progress=stop)
    assert e.value.exit_code == 10 and len(calls) == 1

    def broken(fraction, message):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        satstereo.match(cones["left"], cones["right"], max_disparity=63, progress=broken)
    seen = []
    satstereo.match(cones["left"], cones["right"], max_disparity=63, progress=lambda f, m: seen.append(f))
    assert seen and seen == sorted(seen) and 0 <= seen[0] and seen[-1] <= 1


def test_the_gil_is_released_while_matching(cones):
    # With a switch interval of 100 s the interpreter never takes the GIL from a running thread: the
    # watcher thread can run while the main thread is inside match only if match released the GIL.
    left = np.tile(cones["left"], (2, 2))
    right = np.tile(cones["right"], (2, 2))
    inside = threading.Event()
    finished = threading.Event()
    seen_inside = []

    def watch():
        while not finished.is_set():
            if inside.is_set():
                seen_inside.append(1)
            finished.wait(0.001)

    watcher = threading.Thread(target=watch)
    previous = sys.getswitchinterval()
    sys.setswitchinterval(100)
    try:
        watcher.start()
        inside.set()
        satstereo.match(left, right, max_disparity=63)
        inside.clear()
    finally:
        finished.set()
        sys.setswitchinterval(previous)
        watcher.join()
    assert len(seen_inside) > 0


def test_two_threads_match_at_once_with_the_same_results(cones):
    results = [None, None]

    def work(k):
        results[k] = satstereo.match(cones["left"], cones["right"], max_disparity=63,
                                     workspace=satstereo.MatchWorkspace())["disparity"]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = satstereo.match(cones["left"], cones["right"], max_disparity=63)["disparity"]
    np.testing.assert_array_equal(results[0], alone)
    np.testing.assert_array_equal(results[1], alone)


def test_wls_and_the_opencv_baseline(cones, cli, tmp_path):
    out = tmp_path / "w.tif"
    cli("match", cones["folder"] / "Cones_LEFT.tif", cones["folder"] / "Cones_RIGHT.tif", "--out", out,
        "--disparity-range", 0, 63, "--wls", "-q")
    left16, right16 = cones["left"].astype(np.uint16), cones["right"].astype(np.uint16)
    m = satstereo.match(left16, right16, min_disparity=0, max_disparity=63)
    w = satstereo.wls(left16, m, 0, 63)
    np.testing.assert_array_equal(w["disparity"], read_tif(out))
    assert w["summary"]["filtered_pixels"] > 0
    o = satstereo.match_opencv(cones["left"], cones["right"], min_disparity=0, max_disparity=63, mode="sgbm3way")
    errors = np.abs(o["disparity"] - cones["truth"])[np.isfinite(o["disparity"]) & (cones["truth"] > 0)]
    assert np.median(errors) < 1.0
    with pytest.raises(satstereo.InvalidInputError, match="mode"):
        satstereo.match_opencv(cones["left"], cones["right"], mode="fast")


def test_stereo_metrics_equal_the_cli(cones, cli, tmp_path):
    m = satstereo.match(cones["left"].astype(np.uint16), cones["right"].astype(np.uint16), min_disparity=0,
                        max_disparity=63)
    disparity = tmp_path / "d.tif"
    cli("match", cones["folder"] / "Cones_LEFT.tif", cones["folder"] / "Cones_RIGHT.tif", "--out", disparity,
        "--disparity-range", 0, 63, "-q")
    truth = cones["truth"].copy()
    truth[truth <= 0] = np.nan  # Middlebury's 0 is "unknown"
    gt_file = tmp_path / "gt.tif"
    ds = gdal.GetDriverByName("GTiff").Create(str(gt_file), truth.shape[1], truth.shape[0], 1, gdal.GDT_Float32)
    ds.GetRasterBand(1).WriteArray(truth)
    ds = None
    metrics = satstereo.eval_stereo(m["disparity"], truth)
    printed = json.loads(cli("eval", "stereo", "--disparity", disparity, "--gt", gt_file, "--json", "-q").stdout)
    assert metrics == printed
    assert 0 < metrics["epe"] < 5 and 0 <= metrics["d1"] < 0.5
