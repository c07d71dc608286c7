"""satstereo: digital surface models and semantic label maps from incidental satellite images with
RPC camera models, with classical methods (census + SGM / MGM matching, median fusion).

Conventions (as the C++ library's):
- Images are 2-D NumPy arrays (rows, columns); uint8 or uint16 images are matched at their depth.
  Arrays whose rows are contiguous are read without a copy; results are NumPy arrays that own the
  library's buffers (rows padded to 64 bytes, so not C-contiguous: np.ascontiguousarray copies).
- Disparities: x_right = x_left - d, in pixels, float32, NaN = invalid.
- RPC pixels: RPC00B convention, integers are pixel centres. Heights: metres above the WGS 84
  ellipsoid. Ground: lon, lat in degrees; grids and clouds in a projected CRS (UTM by default).
- Errors raise satstereo.Error subclasses (InvalidInputError, IoError, NoOverlapError, ...) with
  `category` and `exit_code` (the CLI's).
- Long calls release the GIL; `progress(fraction, message)` callbacks may return False to cancel
  (CancelledError).
- Options are keyword arguments with the C++ names and defaults, or option objects
  (satstereo.SgmOptions(...)): both are checked by the C++ Check().
The stages of a run (plan, run_jobs, fuse_tiles, finish) have files as their contract, so any
engine runs them: satstereo.dask runs them on a Dask cluster.
"""

from . import _options
from ._satstereo import (
    CancelledError,
    DegenerateGeometryError,
    Error,
    InvalidInputError,
    IoError,
    MatchWorkspace,
    MissingRpcError,
    NoOverlapError,
    NumericalFailureError,
    OutOfMemoryBudgetError,
    Rpc,
    __version__,
    finish,
    fuse_tiles,
    read_plan,
    resample,
    run_jobs,
    set_threads,
)
from . import _satstereo as _core

Options = _options.Options
SgmOptions = _options.CLASSES["SgmOptions"]
WlsOptions = _options.CLASSES["WlsOptions"]
OpenCvSgbmOptions = _options.CLASSES["OpenCvSgbmOptions"]
RectifyOptions = _options.CLASSES["RectifyOptions"]
TriangulationOptions = _options.CLASSES["TriangulationOptions"]
FusionOptions = _options.CLASSES["FusionOptions"]
PairSelectionOptions = _options.CLASSES["PairSelectionOptions"]
StereoEvalOptions = _options.CLASSES["StereoEvalOptions"]
DsmEvalOptions = _options.CLASSES["DsmEvalOptions"]
PipelineConfig = _options.CLASSES["PipelineConfig"]


def _with_doc(core):
    def wrap(function):
        function.__doc__ = core.__doc__.split("\n", 1)[1].lstrip() if "\n" in core.__doc__ else core.__doc__
        return function

    return wrap


@_with_doc(_core.match)
def match(left, right, options=None, *, left_valid=None, right_valid=None, labels=None, water_invalid=True,
          workspace=None, progress=None, **kwargs):
    return _core.match(left, right, left_valid=left_valid, right_valid=right_valid, labels=labels,
                       water_invalid=water_invalid, workspace=workspace, progress=progress,
                       **_options.sgm_values(options, kwargs, left))


@_with_doc(_core.wls)
def wls(left_image, result, min_disparity, max_disparity, options=None, *, left_valid=None, **kwargs):
    return _core.wls(left_image, result, min_disparity, max_disparity, left_valid=left_valid,
                     **_options.merged(WlsOptions, options, kwargs))


@_with_doc(_core.match_opencv)
def match_opencv(left, right, options=None, **kwargs):
    return _core.match_opencv(left, right, **_options.merged(OpenCvSgbmOptions, options, kwargs))


@_with_doc(_core.rectify_tile)
def rectify_tile(left_image, right_image, tile, height_range=None, *, left_rpc=None, right_rpc=None,
                 correct_pointing=True, left_labels="", options=None, **kwargs):
    return _core.rectify_tile(left_image, right_image, tile, height_range, left_rpc, right_rpc, correct_pointing,
                              left_labels, **_options.merged(RectifyOptions, options, kwargs))


@_with_doc(_core.triangulate)
def triangulate(disparity, left_rpc, right_rpc, rectified, options=None, *, epsg=0, pair_id=0, labels=None,
                intensity=None, confidence=None, **kwargs):
    return _core.triangulate(disparity, left_rpc, right_rpc, rectified, epsg=epsg, pair_id=pair_id, labels=labels,
                             intensity=intensity, confidence=confidence,
                             **_options.merged(TriangulationOptions, options, kwargs))


@_with_doc(_core.fuse)
def fuse(clouds, resolution=0.5, options=None, *, epsg=0, bounds=None, progress=None, **kwargs):
    return _core.fuse(list(clouds), resolution, epsg=epsg, bounds=bounds, progress=progress,
                      **_options.merged(FusionOptions, options, kwargs))


@_with_doc(_core.select_pairs)
def select_pairs(images, options=None, *, aoi=None, height_range=None, **kwargs):
    return _core.select_pairs([str(i) for i in images], aoi=aoi, height_range=height_range,
                              **_options.merged(PairSelectionOptions, options, kwargs))


@_with_doc(_core.eval_stereo)
def eval_stereo(disparity, ground_truth, options=None, *, mask=None, labels=None, ground_truth_labels=None,
                **kwargs):
    return _core.eval_stereo(disparity, ground_truth, mask=mask, labels=labels,
                             ground_truth_labels=ground_truth_labels,
                             **_options.merged(StereoEvalOptions, options, kwargs))


@_with_doc(_core.eval_dsm)
def eval_dsm(dsm, ground_truth, options=None, *, labels="", ground_truth_labels="", **kwargs):
    return _core.eval_dsm(str(dsm), str(ground_truth), labels=str(labels),
                          ground_truth_labels=str(ground_truth_labels),
                          **_options.merged(DsmEvalOptions, options, kwargs))


def _config(images, config, kwargs):
    values = _options.merged(PipelineConfig, config, kwargs)
    if images is not None:
        values["images"] = [str(i) for i in images]
    return PipelineConfig(**values).to_dict()  # checked by the call it is given to


@_with_doc(_core.plan)
def plan(images=None, out=None, config=None, *, overwrite=False, progress=None, **kwargs):
    if out is None:
        raise InvalidInputError("plan: out (the run folder) is needed")
    return _core.plan(_config(images, config, kwargs), str(out), overwrite=overwrite, progress=progress)


@_with_doc(_core.dsm)
def dsm(images=None, out=None, config=None, *, resume=False, overwrite=False, progress=None, **kwargs):
    if out is None:
        raise InvalidInputError("dsm: out (the run folder) is needed")
    return _core.dsm(_config(images, config, kwargs), str(out), resume=resume, overwrite=overwrite,
                     progress=progress)


__all__ = [
    "CancelledError", "DegenerateGeometryError", "DsmEvalOptions", "Error", "FusionOptions", "InvalidInputError",
    "IoError", "MatchWorkspace", "MissingRpcError", "NoOverlapError", "NumericalFailureError", "OpenCvSgbmOptions",
    "Options", "OutOfMemoryBudgetError", "PairSelectionOptions", "PipelineConfig", "RectifyOptions", "Rpc",
    "SgmOptions", "StereoEvalOptions", "TriangulationOptions", "WlsOptions", "dsm", "eval_dsm", "eval_stereo",
    "finish", "fuse", "fuse_tiles", "match", "match_opencv", "plan", "read_plan", "rectify_tile", "resample",
    "run_jobs", "select_pairs", "set_threads", "triangulate", "wls", "__version__",
]
