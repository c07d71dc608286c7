"""Rectification, triangulation, fusion and pair selection from Python on real data: s2p's Pleiades
pair (a tile of it, end to end) and the WHU-TLC ZY-3 triple. The checks are independent of the
bindings: the points project back to their pixels through the RPCs (GDAL's OSR for the CRS), the
fused heights are the medians NumPy computes, and the pairs are those the CLI selects."""

import json

import numpy as np
import pytest
from osgeo import osr

import satstereo


@pytest.fixture(scope="module")
def pleiades(data):
    folder = data("s2p_pleiades/input_pair")
    left, right = str(folder / "img_01.tif"), str(folder / "img_02.tif")
    tile = satstereo.rectify_tile(left, right, (500, 150, 300, 300), (2240.0, 2410.0))
    match = satstereo.match(tile["left"], tile["right"], min_disparity=tile["min_disparity"],
                            max_disparity=tile["max_disparity"], left_valid=tile["left_mask"],
                            right_valid=tile["right_mask"])
    return {"left": left, "right": right, "tile": tile, "match": match,
            "left_rpc": satstereo.Rpc.read(left), "right_rpc": satstereo.Rpc.read(right)}


def test_rectify_tile_gives_crops_maps_and_a_range(pleiades):
    t = pleiades["tile"]
    assert t["left"].dtype == np.uint16 and t["left"].shape == t["right"].shape == t["left_mask"].shape
    assert t["left_map"].shape == (3, 3)
    assert t["min_disparity"] < t["max_disparity"]
    assert t["residual_max_px"] < 0.5 and t["height_range_source"] == "given"
    # The tile's centre is inside the rectified crop.
    centre = t["left_map"] @ np.array([650.0, 300.0, 1.0])
    u, v = centre[:2] / centre[2]
    assert 0 < u < t["left"].shape[1] and 0 < v < t["left"].shape[0]
    # resample through the same map gives the same crop.
    crop, mask = satstereo.resample(pleiades["left"], t["left_map"], t["left"].shape[1], t["left"].shape[0])
    np.testing.assert_array_equal(crop, t["left"])
    np.testing.assert_array_equal(mask, t["left_mask"])
    with pytest.raises(satstereo.NoOverlapError):
        satstereo.rectify_tile(pleiades["left"], pleiades["right"], (5000, 5000, 100, 100), (2240.0, 2410.0))
    with pytest.raises(satstereo.InvalidInputError, match="grid"):
        satstereo.rectify_tile(pleiades["left"], pleiades["right"], (500, 150, 300, 300), (2240.0, 2410.0), grid=1)


def test_triangulated_points_project_back_to_their_pixels(pleiades):
    t, m = pleiades["tile"], pleiades["match"]
    cloud = satstereo.triangulate(m["disparity"], pleiades["left_rpc"], pleiades["right_rpc"], t, epsg=32740,
                                  confidence=m["confidence"], pair_id=7)
    n = cloud["summary"]["triangulated"]
    assert n > 0.5 * np.isfinite(m["disparity"]).sum()
    assert cloud["epsg"] == 32740 and len(cloud["height"]) == n and np.all(cloud["pair"] == 7)
    assert np.all((cloud["height"] > 2200) & (cloud["height"] < 2450))
    # Back to lon / lat with GDAL's OSR, then into the left image with the RPC: each point lands on the
    # left pixel of a valid disparity (the pixel centres of the rectified grid, mapped by left_map).
    wgs84, utm = osr.SpatialReference(), osr.SpatialReference()
    wgs84.ImportFromEPSG(4326)
    utm.ImportFromEPSG(32740)
    for s in (wgs84, utm):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    to_lonlat = osr.CoordinateTransformation(utm, wgs84)
    pick = np.linspace(0, n - 1, 200).astype(int)
    lonlat = np.array(to_lonlat.TransformPoints(np.c_[cloud["easting"][pick], cloud["northing"][pick]]))
    col, row = pleiades["left_rpc"].project(lonlat[:, 0], lonlat[:, 1], cloud["height"][pick])
    uvw = t["left_map"] @ np.vstack([col, row, np.ones_like(col)])
    u, v = uvw[0] / uvw[2], uvw[1] / uvw[2]
    # The pointing correction moved the right image by shift_px across the epipolar lines; the RPCs' rays
    # keep that parallax, and their midpoint sits half of it off the left pixel's row.
    half_shift = abs(t["pointing"]["shift_px"]) / 2
    assert np.max(np.abs(u - np.round(u))) < 0.05
    assert np.max(np.abs(v - np.round(v))) < half_shift + 0.05
    valid = np.isfinite(m["disparity"][np.round(v).astype(int), np.round(u).astype(int)])
    assert np.all(valid)


def test_fusion_is_the_median_of_each_cell(pleiades):
    t, m = pleiades["tile"], pleiades["match"]
    cloud = satstereo.triangulate(m["disparity"], pleiades["left_rpc"], pleiades["right_rpc"], t, epsg=32740)
    fused = satstereo.fuse([cloud], 1.0, min_neighbours=0)
    g = fused["geotransform"]
    assert fused["crs"] == "EPSG:32740" and g[1] == 1.0 and g[5] == -1.0
    col = np.floor((cloud["easting"] - g[0]) / g[1]).astype(int)
    row = np.floor((cloud["northing"] - g[3]) / g[5]).astype(int)
    dsm = fused["dsm"]
    checked = 0
    for cell in zip(*np.unique(np.c_[row, col], axis=0)[::97].T):
        heights = cloud["height"][(row == cell[0]) & (col == cell[1])]
        if len(heights) % 2 == 1:
            assert abs(dsm[cell] - np.median(heights)) < 1e-3, cell
            checked += 1
    assert checked > 10
    assert fused["summary"]["points_in"] == len(cloud["height"])
    assert int(np.sum(fused["count"])) == len(cloud["height"])
    with pytest.raises(satstereo.InvalidInputError, match="no point cloud"):
        satstereo.fuse([], 1.0)


def _scattered_cloud(n=5000):
    rng = np.random.default_rng(3)
    return {"easting": 437000 + 60 * rng.random(n), "northing": 3355700 + 60 * rng.random(n),
            "height": 10 * rng.random(n)}


def test_a_fusion_callback_that_stops_or_raises_ends_the_call_not_the_interpreter():
    # The fusion reports progress from its OpenMP loop: a cancellation or the callback's exception
    # used to leave the loop's critical section and terminate the process (SIGABRT).
    cloud = _scattered_cloud()
    with pytest.raises(satstereo.CancelledError, match="fusion"):
        satstereo.fuse([cloud], 0.5, epsg=32617, tile_cells=32, progress=lambda f, m: False)

    def broken(fraction, message):
        raise KeyError("from the fusion callback")

    with pytest.raises(KeyError, match="from the fusion callback"):
        satstereo.fuse([cloud], 0.5, epsg=32617, tile_cells=32, progress=broken)
    seen = []
    fused = satstereo.fuse([cloud], 0.5, epsg=32617, tile_cells=32, progress=lambda f, m: seen.append(f))
    assert fused["summary"]["points_in"] == 5000 and len(seen) == fused["summary"]["tiles"] > 1


def test_pair_selection_is_the_clis(data, cli):
    folder = data("whu_tlc_dev")
    images = [f"{folder}/image/{v}/base0126block0066.png:{folder}/rpc/{v}/base0126block0066.rpc" for v in range(3)]
    selection = satstereo.select_pairs(images)
    assert len(selection["pairs"]) == 3 and selection["selected"]
    for p in selection["pairs"]:
        assert p["intersection_deg"] > 0 and "reason" in p
    printed = json.loads(cli("pairs", *images, "--json", "-q").stdout)
    assert selection == {k: v for k, v in printed.items() if k not in ("aoi", "height_range")}
    with pytest.raises(satstereo.InvalidInputError, match="min_intersection"):
        satstereo.select_pairs(images, min_intersection_deg=-5)
