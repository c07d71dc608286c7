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

import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy.typing as npt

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
)
from . import _satstereo as _core

# The types of the signatures below (python/tools/make_stubs.py writes the stubs from them).
Path = Union[str, os.PathLike]
Progress = Optional[Callable[[float, str], Optional[bool]]]
Array = npt.NDArray[Any]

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


# Each public function once, with its types: the stubs are made from these definitions.


@_with_doc(_core.set_threads)
def set_threads(threads: int) -> None:
    _core.set_threads(threads)


@_with_doc(_core.rectify_tile)
def rectify_tile(left_image: Path, right_image: Path, tile: Sequence[int],
                 height_range: Optional[Sequence[float]] = None, *, left_rpc: Optional[Rpc] = None,
                 right_rpc: Optional[Rpc] = None, correct_pointing: bool = True, left_labels: Path = "",
                 options: Union[RectifyOptions, Mapping[str, Any], None] = None, **kwargs: Any) -> dict[str, Any]:
    return _core.rectify_tile(left_image, right_image, tile, height_range, left_rpc, right_rpc, correct_pointing,
                              left_labels, **_options.merged(RectifyOptions, options, kwargs))


@_with_doc(_core.resample)
def resample(image: Path, map: npt.ArrayLike, width: int, height: int,
             nearest: bool = False) -> tuple[Array, Optional[Array]]:
    return _core.resample(image, map, width, height, nearest)


@_with_doc(_core.match)
def match(left: Array, right: Array, options: Union[SgmOptions, Mapping[str, Any], None] = None, *,
          left_valid: Optional[Array] = None, right_valid: Optional[Array] = None, labels: Optional[Array] = None,
          water_invalid: bool = True, workspace: Optional[MatchWorkspace] = None, progress: Progress = None,
          **kwargs: Any) -> dict[str, Any]:
    return _core.match(left, right, left_valid=left_valid, right_valid=right_valid, labels=labels,
                       water_invalid=water_invalid, workspace=workspace, progress=progress,
                       **_options.sgm_values(options, kwargs, left))


@_with_doc(_core.wls)
def wls(left_image: Array, result: Mapping[str, Any], min_disparity: int, max_disparity: int,
        options: Union[WlsOptions, Mapping[str, Any], None] = None, *, left_valid: Optional[Array] = None,
        **kwargs: Any) -> dict[str, Any]:
    return _core.wls(left_image, result, min_disparity, max_disparity, left_valid=left_valid,
                     **_options.merged(WlsOptions, options, kwargs))


@_with_doc(_core.match_opencv)
def match_opencv(left: Array, right: Array, options: Union[OpenCvSgbmOptions, Mapping[str, Any], None] = None,
                 **kwargs: Any) -> dict[str, Any]:
    return _core.match_opencv(left, right, **_options.merged(OpenCvSgbmOptions, options, kwargs))


@_with_doc(_core.triangulate)
def triangulate(disparity: Array, left_rpc: Rpc, right_rpc: Rpc, rectified: Mapping[str, Any],
                options: Union[TriangulationOptions, Mapping[str, Any], None] = None, *, epsg: int = 0,
                pair_id: int = 0, labels: Optional[Array] = None, intensity: Optional[Array] = None,
                confidence: Optional[Array] = None, **kwargs: Any) -> dict[str, Any]:
    return _core.triangulate(disparity, left_rpc, right_rpc, rectified, epsg=epsg, pair_id=pair_id, labels=labels,
                             intensity=intensity, confidence=confidence,
                             **_options.merged(TriangulationOptions, options, kwargs))


@_with_doc(_core.fuse)
def fuse(clouds: Sequence[Mapping[str, Any]], resolution: float = 0.5,
         options: Union[FusionOptions, Mapping[str, Any], None] = None, *, epsg: int = 0,
         bounds: Optional[Sequence[float]] = None, pair_days: Sequence[float] = (),
         pair_angles: Sequence[float] = (), progress: Progress = None, **kwargs: Any) -> dict[str, Any]:
    return _core.fuse(list(clouds), resolution, epsg=epsg, bounds=bounds, pair_days=list(pair_days),
                      pair_angles=list(pair_angles), progress=progress, **_options.merged(FusionOptions, options, kwargs))


@_with_doc(_core.select_pairs)
def select_pairs(images: Sequence[Path], options: Union[PairSelectionOptions, Mapping[str, Any], None] = None, *,
                 aoi: Optional[Sequence[float]] = None, height_range: Optional[Sequence[float]] = None,
                 **kwargs: Any) -> dict[str, Any]:
    return _core.select_pairs([str(i) for i in images], aoi=aoi, height_range=height_range,
                              **_options.merged(PairSelectionOptions, options, kwargs))


@_with_doc(_core.eval_stereo)
def eval_stereo(disparity: Array, ground_truth: Array,
                options: Union[StereoEvalOptions, Mapping[str, Any], None] = None, *, mask: Optional[Array] = None,
                labels: Optional[Array] = None, ground_truth_labels: Optional[Array] = None,
                **kwargs: Any) -> dict[str, Any]:
    return _core.eval_stereo(disparity, ground_truth, mask=mask, labels=labels,
                             ground_truth_labels=ground_truth_labels,
                             **_options.merged(StereoEvalOptions, options, kwargs))


@_with_doc(_core.eval_dsm)
def eval_dsm(dsm: Path, ground_truth: Path, options: Union[DsmEvalOptions, Mapping[str, Any], None] = None, *,
             labels: Path = "", ground_truth_labels: Path = "", **kwargs: Any) -> dict[str, Any]:
    return _core.eval_dsm(str(dsm), str(ground_truth), labels=str(labels),
                          ground_truth_labels=str(ground_truth_labels),
                          **_options.merged(DsmEvalOptions, options, kwargs))


@_with_doc(_core.eval_uncertainty)
def eval_uncertainty(run_dir: Path, ground_truth: Path,
                     options: Union[DsmEvalOptions, Mapping[str, Any], None] = None, **kwargs: Any) -> dict[str, Any]:
    return _core.eval_uncertainty(str(run_dir), str(ground_truth), **_options.merged(DsmEvalOptions, options, kwargs))


@_with_doc(_core.read_run_rasters)
def read_run_rasters(run_dir: Path) -> dict[str, Any]:
    return _core.read_run_rasters(str(run_dir))


def _config(images, config, kwargs):
    values = _options.merged(PipelineConfig, config, kwargs)
    if images is not None:
        values["images"] = [str(i) for i in images]
    return PipelineConfig(**values).to_dict()  # checked by the call it is given to


@_with_doc(_core.plan)
def plan(images: Optional[Sequence[Path]] = None, out: Optional[Path] = None,
         config: Union[PipelineConfig, Mapping[str, Any], None] = None, *, overwrite: bool = False,
         progress: Progress = None, **kwargs: Any) -> str:
    if out is None:
        raise InvalidInputError("plan: out (the run folder) is needed")
    return _core.plan(_config(images, config, kwargs), str(out), overwrite=overwrite, progress=progress)


@_with_doc(_core.read_plan)
def read_plan(run_dir: Path) -> dict[str, Any]:
    return _core.read_plan(run_dir)


@_with_doc(_core.run_jobs)
def run_jobs(run_dir: Path, ids: Optional[Sequence[int]] = None, *, threads: Optional[int] = None, retries: int = 0,
             progress: Progress = None) -> dict[str, Any]:
    return _core.run_jobs(run_dir, ids, threads=threads, retries=retries, progress=progress)


@_with_doc(_core.fuse_tiles)
def fuse_tiles(run_dir: Path, ids: Optional[Sequence[int]] = None, *, allow_missing: bool = False,
               threads: Optional[int] = None, progress: Progress = None) -> dict[str, Any]:
    return _core.fuse_tiles(run_dir, ids, allow_missing=allow_missing, threads=threads, progress=progress)


@_with_doc(_core.finish)
def finish(run_dir: Path, *, allow_missing: bool = False, progress: Progress = None) -> dict[str, Any]:
    return _core.finish(run_dir, allow_missing=allow_missing, progress=progress)


@_with_doc(_core.dsm)
def dsm(images: Optional[Sequence[Path]] = None, out: Optional[Path] = None,
        config: Union[PipelineConfig, Mapping[str, Any], None] = None, *, resume: bool = False,
        overwrite: bool = False, progress: Progress = None, **kwargs: Any) -> dict[str, Any]:
    if out is None:
        raise InvalidInputError("dsm: out (the run folder) is needed")
    return _core.dsm(_config(images, config, kwargs), str(out), resume=resume, overwrite=overwrite,
                     progress=progress)


__all__ = [
    "CancelledError", "DegenerateGeometryError", "DsmEvalOptions", "Error", "FusionOptions", "InvalidInputError",
    "IoError", "MatchWorkspace", "MissingRpcError", "NoOverlapError", "NumericalFailureError", "OpenCvSgbmOptions",
    "Options", "OutOfMemoryBudgetError", "PairSelectionOptions", "PipelineConfig", "RectifyOptions", "Rpc",
    "SgmOptions", "StereoEvalOptions", "TriangulationOptions", "WlsOptions", "dsm", "eval_dsm", "eval_stereo",
    "eval_uncertainty", "finish", "fuse", "fuse_tiles", "match", "match_opencv", "plan", "read_plan",
    "read_run_rasters", "rectify_tile", "resample",
    "run_jobs", "select_pairs", "set_threads", "triangulate", "wls", "__version__",
]
