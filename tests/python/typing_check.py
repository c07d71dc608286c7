"""Every public name of satstereo used once with the types its stubs give: mypy --strict reads this
file (tests/python/CMakeLists: python/mypy), it is never run. A stub that does not parse, a
signature that drifts from the module or a type a caller cannot use fails that test."""

from typing import Any

import numpy as np

import satstereo


def every_binding(left_path: str, right_path: str, run: str) -> list[Any]:
    satstereo.set_threads(2)
    rpc = satstereo.Rpc.read(left_path)
    right_rpc = satstereo.Rpc.from_coefficients(rpc.coefficients())
    col, row = rpc.project(np.array([0.0]), np.array([0.0]), np.array([0.0]))
    lon, lat = rpc.localize(col, row, np.zeros(1))
    fit: dict[str, Any] = rpc.fit_projection([0, 0, 100, 100], 0.0, 50.0)
    checked: dict[str, Any] = rpc.validate()
    cropped: satstereo.Rpc = rpc.crop(10.0, 10.0).scale(0.5)
    tile = satstereo.rectify_tile(left_path, right_path, [0, 0, 256, 256], (0.0, 50.0), grid=10,
                                  options=satstereo.RectifyOptions(heights=5))
    image, mask = satstereo.resample(left_path, tile["left_map"], 256, 256)
    options = satstereo.SgmOptions.satellite()
    options.check()
    result = satstereo.match(tile["left"], tile["right"], options, workspace=satstereo.MatchWorkspace(),
                             progress=lambda fraction, message: True, p2=32)
    filtered = satstereo.wls(tile["left"], result, -64, 63, satstereo.WlsOptions(lambda_=8000.0))
    baseline = satstereo.match_opencv(tile["left"], tile["right"], min_disparity=-64, max_disparity=63)
    cloud = satstereo.triangulate(result["disparity"], rpc, right_rpc, tile, epsg=32631)
    fused = satstereo.fuse([cloud], 0.5, satstereo.FusionOptions(min_points=1), progress=None)
    pairs = satstereo.select_pairs([left_path, right_path], max_pairs=1)
    stereo = satstereo.eval_stereo(result["disparity"], result["disparity"], satstereo.StereoEvalOptions())
    dsm_scores = satstereo.eval_dsm("dsm.tif", "gt.tif", satstereo.DsmEvalOptions())
    config = satstereo.PipelineConfig(images=[left_path, right_path])
    plan_path: str = satstereo.plan(out=run, config=config, overwrite=True)
    plan = satstereo.read_plan(run)
    jobs = satstereo.run_jobs(run, [job["id"] for job in plan["jobs"]], threads=1, retries=1)
    tiles = satstereo.fuse_tiles(run, allow_missing=True)
    report = satstereo.finish(run)
    again = satstereo.dsm([left_path, right_path], run + "2", resume=False, max_pairs=1)
    fields: list[dict[str, Any]] = satstereo.PipelineConfig.fields()
    try:
        satstereo.SgmOptions(p1=-1).check()
    except satstereo.InvalidInputError as e:
        assert e.category is not None and e.exit_code == 3
    errors = (satstereo.Error, satstereo.MissingRpcError, satstereo.DegenerateGeometryError,
              satstereo.NoOverlapError, satstereo.NumericalFailureError, satstereo.IoError,
              satstereo.OutOfMemoryBudgetError, satstereo.CancelledError)
    return [satstereo.__version__, lon, lat, fit, checked, cropped, image, mask, filtered, baseline, fused, pairs,
            stereo, dsm_scores, plan_path, jobs, tiles, report, again, fields, errors,
            satstereo.TriangulationOptions(), satstereo.PairSelectionOptions(), satstereo.OpenCvSgbmOptions(),
            satstereo.Options.fields()]
