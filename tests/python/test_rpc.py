"""satstereo.Rpc against GDAL's RPC transformer (an independent implementation) on the Pleiades
image of s2p's test data, on arrays of several shapes, and its errors."""

import numpy as np
import pytest
from osgeo import gdal

import satstereo

# GDAL's RPC transformer puts pixel centres at +0.5 (rpc/rpc_model.h, kGdalRpcPixelOffset).
GDAL_OFFSET = 0.5


@pytest.fixture(scope="module")
def image(data):
    return str(data("s2p_pleiades/input_pair/img_01.tif"))


def test_project_equals_gdal_on_arrays_of_any_shape(image):
    rpc = satstereo.Rpc.read(image)
    rng = np.random.default_rng(1)
    col0, row0 = rng.uniform(0, 1024, (2, 12, 5))
    h = rng.uniform(-50, 400, (12, 5))
    lon, lat = rpc.localize(col0, row0, h)
    assert lon.shape == (12, 5) and lat.shape == (12, 5)
    col, row = rpc.project(lon, lat, h)
    transformer = gdal.Transformer(gdal.Open(image), None, ["METHOD=RPC"])
    points, ok = transformer.TransformPoints(1, list(zip(lon.ravel(), lat.ravel(), h.ravel())))
    assert all(ok)
    gdal_col = np.array([p[0] for p in points]).reshape(12, 5) - GDAL_OFFSET
    gdal_row = np.array([p[1] for p in points]).reshape(12, 5) - GDAL_OFFSET
    assert np.max(np.abs(col - gdal_col)) < 1e-6
    assert np.max(np.abs(row - gdal_row)) < 1e-6
    # And localization is its inverse.
    assert np.max(np.abs(col - col0)) < 1e-6 and np.max(np.abs(row - row0)) < 1e-6


def test_scalars_and_lists_broadcast(image):
    rpc = satstereo.Rpc.read(image)
    lon, lat = rpc.localize(500.0, 500.0, 100.0)
    assert lon.shape == ()
    col, row = rpc.project(float(lon), float(lat), [[0.0, 100.0], [200.0, 300.0]])
    assert col.shape == (2, 2)
    assert abs(col[0, 1] - 500.0) < 1e-6 and abs(row[0, 1] - 500.0) < 1e-6


def test_coefficients_round_trip_and_validation(image):
    rpc = satstereo.Rpc.read(image)
    c = rpc.coefficients()
    assert len(c["LINE_NUM_COEFF"]) == 20
    again = satstereo.Rpc.from_coefficients(c)
    lon, lat = np.array([55.65, 55.651]), np.array([-21.232, -21.234])
    for a, b in zip(rpc.project(lon, lat, 100.0), again.project(lon, lat, 100.0)):
        np.testing.assert_array_equal(a, b)
    report = rpc.validate()
    assert report["ok"] and report["issues"] == []
    assert report["max_round_trip_px"] < 1e-6


def test_crop_and_scale_move_the_pixels(image):
    rpc = satstereo.Rpc.read(image)
    lon, lat = rpc.localize([100.0, 700.0], [200.0, 900.0], 100.0)
    col, row = rpc.crop(50, 80).project(lon, lat, 100.0)
    np.testing.assert_allclose(col, [50.0, 650.0], atol=1e-6)
    np.testing.assert_allclose(row, [120.0, 820.0], atol=1e-6)
    col, row = rpc.scale(0.5).project(lon, lat, 100.0)
    np.testing.assert_allclose(col, [0.5 * 100.5 - 0.5, 0.5 * 700.5 - 0.5], atol=1e-6)


def test_the_projection_fit_is_certified_on_its_check_grid(image):
    fit = satstereo.Rpc.read(image).fit_projection((0, 0, 1000, 1000), 0.0, 300.0)
    assert fit["P"].shape == (3, 4)
    assert fit["num_check_points"] > fit["num_fit_points"] > 0
    assert fit["max_px"] < 0.5 and fit["rms_px"] <= fit["max_px"]


def test_bad_input_raises_its_class(image, tmp_path):
    with pytest.raises(satstereo.IoError) as e:
        satstereo.Rpc.read(str(tmp_path / "missing.tif"))
    assert e.value.exit_code == 8 and e.value.category == "I/O" and "missing.tif" in str(e.value)
    assert isinstance(e.value, OSError)
    c = satstereo.Rpc.read(image).coefficients()
    c["LINE_SCALE"] = 0
    with pytest.raises(satstereo.InvalidInputError, match="LINE_SCALE"):
        satstereo.Rpc.from_coefficients(c)
    plain = tmp_path / "plain.tif"
    gdal.GetDriverByName("GTiff").Create(str(plain), 8, 8, 1, gdal.GDT_Byte)
    with pytest.raises(satstereo.MissingRpcError) as e:
        satstereo.Rpc.read(str(plain))
    assert e.value.exit_code == satstereo.MissingRpcError.exit_code == 4
