"""The package as a Python user meets it: the names it exports, the docstrings with units and
conventions, the option classes with the C++ names and defaults, the exception hierarchy, and type
stubs that match the module."""

import importlib.util
import pathlib
import pydoc

import pytest

import satstereo

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_every_exported_name_exists_and_has_a_docstring():
    for name in satstereo.__all__:
        value = getattr(satstereo, name)
        if callable(value):
            assert value.__doc__ and len(value.__doc__) > 20, name


def test_help_states_the_conventions():
    text = pydoc.render_doc(satstereo.match, renderer=pydoc.plaintext)
    assert "x_right = x_left - d" in text and "NaN = invalid" in text
    assert "GIL" in text and "False cancels" in text
    assert "metres above the WGS 84 ellipsoid" in satstereo.Rpc.project.__doc__
    assert "x_right = x_left - d" in satstereo.triangulate.__doc__


def test_option_classes_have_the_cpp_names_and_defaults():
    o = satstereo.SgmOptions()
    assert (o.min_disparity, o.max_disparity, o.method, o.paths) == (0, 63, "sgm", 8)
    assert "p2" in dir(o) and "P2" not in dir(o)
    o.max_disparity = 127
    assert o.to_dict()["max_disparity"] == 127
    assert satstereo.SgmOptions(max_disparity=127) == o
    assert repr(o) == "satstereo.SgmOptions(max_disparity=127)"
    with pytest.raises(satstereo.InvalidInputError, match="max_disparity"):
        o.max_disparity = "many"
    with pytest.raises(satstereo.InvalidInputError, match="penalties"):
        satstereo.SgmOptions(p1=30, p2=5).check()
    config = satstereo.PipelineConfig(fusion={"min_points": 3})
    assert config.fusion["min_points"] == 3 and config.fusion["label_fusion"] == "vote"
    assert "resolution_m" in satstereo.PipelineConfig.__doc__ and "grid cell" in satstereo.PipelineConfig.__doc__
    with pytest.raises(AttributeError):
        satstereo.FusionOptions().no_such_field


def test_errors_are_a_hierarchy_with_the_cli_codes():
    codes = {satstereo.InvalidInputError: 3, satstereo.MissingRpcError: 4, satstereo.DegenerateGeometryError: 5,
             satstereo.NoOverlapError: 6, satstereo.NumericalFailureError: 7, satstereo.IoError: 8,
             satstereo.OutOfMemoryBudgetError: 9, satstereo.CancelledError: 10}
    for cls, code in codes.items():
        assert issubclass(cls, satstereo.Error) and cls.exit_code == code
    assert issubclass(satstereo.InvalidInputError, ValueError) and issubclass(satstereo.IoError, OSError)
    assert satstereo.NoOverlapError.category == "no overlap"


def test_the_type_stubs_are_current():
    spec = importlib.util.spec_from_file_location("make_stubs", ROOT / "python" / "tools" / "make_stubs.py")
    make_stubs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_stubs)
    assert make_stubs.STUB.read_text() == make_stubs.stubs(), "run python/tools/make_stubs.py"
    for name in satstereo.__all__:
        if name != "__version__":
            assert f" {name}" in make_stubs.STUB.read_text(), name
