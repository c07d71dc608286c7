"""The Python reproductions of a hostile probe (issue 38): what crashed the interpreter, wrapped a value
or returned a number where the CLI refuses now raises its error class."""

import threading

import numpy as np
import pytest
from osgeo import gdal

import satstereo


def _pair():
    rng = np.random.default_rng(0)
    left = (rng.random((160, 240)) * 4000).astype(np.uint16)
    return left, np.roll(left, -5, axis=1)


def test_threads_sharing_one_workspace_raise_instead_of_crashing():
    # Three threads on one MatchWorkspace: SIGSEGV.
    left, right = _pair()
    shared = satstereo.MatchWorkspace()
    errors, done = [], []

    def work():
        try:
            for _ in range(4):
                satstereo.match(left, right, min_disparity=0, max_disparity=15, workspace=shared)
            done.append(1)
        except satstereo.InvalidInputError as e:
            errors.append(str(e))

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert done, "no thread could use the workspace"
    assert all("in use by another call" in e for e in errors)
    # Once the others are done, the workspace serves again.
    satstereo.match(left, right, min_disparity=0, max_disparity=15, workspace=shared)


def test_values_a_label_or_pair_cannot_hold_are_refused_not_wrapped():
    left, right = _pair()
    # 300 became 44 (a label code nobody gave).
    with pytest.raises(satstereo.InvalidInputError, match="labels holds 300"):
        satstereo.match(left, right, min_disparity=0, max_disparity=15, labels=np.full(left.shape, 300))
    with pytest.raises(satstereo.InvalidInputError, match="labels holds -1"):
        satstereo.match(left, right, min_disparity=0, max_disparity=15, labels=np.full(left.shape, -1))
    with pytest.raises(satstereo.InvalidInputError, match="fractions"):
        satstereo.match(left, right, min_disparity=0, max_disparity=15, labels=np.full(left.shape, 2.5))
    # Codes given as int64 that fit are taken as they are.
    satstereo.match(left, right, min_disparity=0, max_disparity=15, labels=np.full(left.shape, 6, dtype=np.int64))
    cloud = {"easting": np.array([437000.0, 437001.0]), "northing": np.array([3355700.0, 3355701.0]),
             "height": np.array([1.0, 2.0])}
    with pytest.raises(satstereo.InvalidInputError, match="a cloud's pair holds 70000"):
        satstereo.fuse([dict(cloud, pair=[70000, 1])], 0.5, epsg=32617)
    with pytest.raises(satstereo.InvalidInputError, match="a cloud's label holds 300"):
        satstereo.fuse([dict(cloud, label=[300, 6])], 0.5, epsg=32617)


def test_triangulate_refuses_a_pair_id_points_cannot_keep(tiny_city):
    rpc = satstereo.Rpc.read(tiny_city / "view_00.ntf")
    for pair_id in (-1, 70000):
        with pytest.raises(satstereo.InvalidInputError, match="pair_id must be in"):
            satstereo.triangulate(np.zeros((4, 4), np.float32), rpc, rpc, {}, pair_id=pair_id)


def test_a_ground_point_far_outside_the_rpc_raises_as_the_cli_refuses(tiny_city, data):
    rpc = satstereo.Rpc.read(tiny_city / "view_00.ntf")
    # (10, 10) is some 9,000 km from the scene: the polynomial gave (1.8e7, 2.6e6).
    with pytest.raises(satstereo.InvalidInputError, match="far outside the RPC's validity volume"):
        rpc.project(10, 10, 0)
    with pytest.raises(satstereo.InvalidInputError, match="in height"):
        rpc.localize(100, 100, 1e9)
    col, row = rpc.project(-81.6557, 30.3322, 10)
    assert np.isfinite(col) and np.isfinite(row)
    assert np.isnan(rpc.project(np.nan, 30.3322, 10)[0])
    # An RPC refitted to a crop keeps its scene's image offsets: every pixel localizes, as with GDAL.
    crop = data("s2p_pleiades/input_pair/img_01.tif")
    lon, lat = satstereo.Rpc.read(crop).localize(500, 500, 1300)
    transformer = gdal.Transformer(gdal.Open(str(crop)), None, ["METHOD=RPC", "RPC_HEIGHT=1300"])
    ok, (glon, glat, _) = transformer.TransformPoint(0, 500.5, 500.5, 0)
    assert ok and abs(lon - glon) < 1e-7 and abs(lat - glat) < 1e-7


def test_a_folder_where_the_plan_belongs_is_an_io_error(tmp_path):
    # "internal error: basic_filebuf::underflow" (a bare RuntimeError).
    (tmp_path / "run" / "plan.json").mkdir(parents=True)
    with pytest.raises(satstereo.IoError, match="is a folder, not a file"):
        satstereo.run_jobs(tmp_path / "run")
    with pytest.raises(satstereo.IoError, match="is a folder, not a file"):
        satstereo.read_plan(tmp_path / "run")


def test_keyword_fields_take_a_trailing_underscore():
    # WlsOptions' "lambda" is a Python keyword: the stub did not parse, and no call could name it.
    options = satstereo.WlsOptions(lambda_=5000.0)
    assert options.lambda_ == 5000.0 and options.to_dict()["lambda"] == 5000.0
    options.lambda_ = 7000.0
    assert options.to_dict()["lambda"] == 7000.0
    assert satstereo.SgmOptions.satellite().to_dict()["method"] == "mgm"
