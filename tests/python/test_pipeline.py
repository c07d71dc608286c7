"""The run's stages from Python on the tiny synthetic city: satstereo.dsm gives the CLI's bytes, the
four stages one by one give the same, the Dask engine on a LocalCluster of two worker processes
gives the same again, and bad input raises its class with the CLI's exit code."""

import json
import os

import numpy
import pytest

import satstereo
import satstereo.dask

OUTPUTS = ("dsm.tif", "labels.tif", "count.tif", "spread.tif", "uncertainty.tif", "ortho.tif")


def inputs(city):
    images = [city / f"view_0{v}.ntf" for v in range(3)]
    labels = [str(city / f"view_0{v}_labels.tif") for v in range(3)]
    return images, labels


def same_outputs(a, b):
    for name in OUTPUTS:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.fixture(scope="module")
def cli_run(tiny_city, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    images, labels = inputs(tiny_city)
    cli("dsm", *images, "--labels", *labels, "--out", out, "-q")
    return out


def test_dsm_gives_the_cli_bytes(tiny_city, cli_run, tmp_path):
    images, labels = inputs(tiny_city)
    fractions = []
    report = satstereo.dsm(images, tmp_path / "run", labels=labels, progress=lambda f, m: fractions.append(f))
    same_outputs(cli_run, tmp_path / "run")
    assert report["jobs"]["done"] == report["jobs"]["total"] > 0
    assert fractions and fractions[-1] == pytest.approx(1.0)
    config = satstereo.PipelineConfig(images=[str(i) for i in images], labels=labels)
    again = satstereo.dsm(out=tmp_path / "again", config=config)
    assert again["grid"] == report["grid"]
    same_outputs(cli_run, tmp_path / "again")


def test_dsm_metrics_equal_the_cli(tiny_city, cli_run, cli):
    truth, labels, truth_labels = tiny_city / "gt" / "dsm.tif", cli_run / "labels.tif", tiny_city / "gt" / "labels.tif"
    metrics = satstereo.eval_dsm(cli_run / "dsm.tif", truth, labels=labels, ground_truth_labels=truth_labels)
    printed = json.loads(cli("eval", "dsm", "--dsm", cli_run / "dsm.tif", "--gt", truth, "--labels", labels,
                             "--gt-labels", truth_labels, "--json", "-q").stdout)
    assert metrics == printed
    assert metrics["median_abs_dz_m"] < 1.0 and 0 < metrics["miou"] <= 1
    with pytest.raises(satstereo.InvalidInputError, match="threshold_m"):
        satstereo.eval_dsm(cli_run / "dsm.tif", truth, threshold_m=0)


def test_the_run_rasters_and_the_uncertainty_calibration_equal_the_cli(tiny_city, cli_run, cli):
    rasters = satstereo.read_run_rasters(cli_run)
    dsm, b68, b90 = rasters["dsm"], rasters["bound68"], rasters["bound90"]
    assert b68.shape == dsm.shape and b68.dtype == numpy.float32
    # Bounds exactly where there are heights, and the 90 % one never below the 68 % one.
    assert (numpy.isfinite(b68) == numpy.isfinite(dsm)).all()
    assert (b90[numpy.isfinite(dsm)] >= b68[numpy.isfinite(dsm)]).all()
    assert "change" not in rasters  # the median policy writes no change.tif
    truth = tiny_city / "gt" / "dsm.tif"
    calibration = satstereo.eval_uncertainty(cli_run, truth, crop_to_dsm=True)
    printed = json.loads(cli("eval", "uncertainty", "--run", cli_run, "--gt", truth, "--crop-to-dsm", "--json",
                             "-q").stdout)
    assert calibration == printed
    assert len(calibration["deciles"]) == 10 and 0.3 < calibration["within68"] < calibration["within90"] <= 1


def test_dsm_on_the_zy3_triple_gives_the_cli_bytes(data, cli, tmp_path):
    folder = data("whu_tlc_dev")
    images = [f"{folder}/image/{v}/base0126block0066.png:{folder}/rpc/{v}/base0126block0066.rpc" for v in range(3)]
    cli("dsm", *images, "--out", tmp_path / "cli", "-q")
    report = satstereo.dsm(images, tmp_path / "python")
    for name in ("dsm.tif", "count.tif", "spread.tif", "uncertainty.tif", "ortho.tif"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "python" / name).read_bytes(), name
    assert report["jobs"]["done"] > 0 and len(report["pairs"]) == 3


def test_the_four_stages_give_the_same_bytes(tiny_city, cli_run, tmp_path):
    images, labels = inputs(tiny_city)
    run = tmp_path / "run"
    plan_file = satstereo.plan(images, run, labels=labels)
    assert os.path.exists(plan_file)
    plan = satstereo.read_plan(run)
    jobs = [j["id"] for j in plan["jobs"]]
    first = satstereo.run_jobs(run, jobs[:1])
    assert first["selected"] == 1
    rest = satstereo.run_jobs(run)
    assert rest["reused"] >= 1 and rest["failed"] == [] and rest["failed_elsewhere"] == 0
    fused = satstereo.fuse_tiles(run)
    assert fused["selected"] == len(plan["fusion_tiles"])
    report = satstereo.finish(run)
    assert "grid" in report
    same_outputs(cli_run, run)


def test_the_dask_engine_gives_the_same_bytes(tiny_city, cli_run, tmp_path):
    distributed = pytest.importorskip("distributed")
    images, labels = inputs(tiny_city)
    run = tmp_path / "run"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            with pytest.warns(DeprecationWarning, match="the order of satstereo.dsm"):
                report = satstereo.dask.dsm(client, images, run, labels=labels)  # the order of before
            workers = {w["id"] for w in client.scheduler_info()["workers"].values()}
            assert len(workers) == 2
            # Idempotent: a second run reuses every job and tile.
            again = satstereo.dask.run(run, client, retries=1)
    same_outputs(cli_run, run)
    assert report["grid"] == again["grid"]


def test_bad_input_raises_its_class(tiny_city, tmp_path):
    images, _ = inputs(tiny_city)
    with pytest.raises(satstereo.IoError) as e:
        satstereo.dsm([images[0], tmp_path / "missing.ntf"], tmp_path / "a")
    assert e.value.exit_code == 8 and "missing.ntf" in str(e.value)
    assert not (tmp_path / "a").exists()
    with pytest.raises(satstereo.NoOverlapError) as e:
        satstereo.dsm(images, tmp_path / "b", aoi_lonlat=[0, 0, 1, 1])
    assert e.value.exit_code == 6
    with pytest.raises(satstereo.InvalidInputError, match="resolution_m"):
        satstereo.dsm(images, tmp_path / "c", resolution_m=-1)
    with pytest.raises(satstereo.InvalidInputError, match="at least two images"):
        satstereo.plan(images[:1], tmp_path / "d")
    with pytest.raises(satstereo.CancelledError):
        satstereo.dsm(images, tmp_path / "e", progress=lambda f, m: f < 0.2)


def test_dask_fuses_each_tile_when_its_own_jobs_are_done(tiny_city, cli, tmp_path):
    """Many processing and fusion tiles: a fusion task starts before the last job ends (Dask's task
    stream), the progress reaches 1.0, and the bytes are the CLI's for the same configuration."""
    distributed = pytest.importorskip("distributed")
    images, labels = inputs(tiny_city)
    config = {"tile_size_px": 128, "fusion": {"tile_cells": 64}}
    config_file = tmp_path / "config.json"
    config_file.write_text(json.dumps(config))
    cli("dsm", *images, "--labels", *labels, "--config", config_file, "--out", tmp_path / "cli", "-q")
    fractions = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            with distributed.get_task_stream(client) as stream:
                satstereo.dask.dsm(images, tmp_path / "run", config, client=client, labels=labels,
                                   progress=lambda f, m: fractions.append(f))
    plan = satstereo.read_plan(tmp_path / "run")
    job_names = {j["name"] for j in plan["jobs"]}
    tile_names = {t["name"] for t in plan["fusion_tiles"]}
    assert len(job_names) > 4 and len(tile_names) > 4

    def computed(task):
        return [s for s in task["startstops"] if s["action"] == "compute"]

    job_ends, tile_starts = [], []
    for task in stream.data:
        name = str(task["key"]).rsplit("-", 1)[-1]
        for span in computed(task):
            if name in job_names:
                job_ends.append(span["stop"])
            elif name in tile_names:
                tile_starts.append(span["start"])
    assert len(job_ends) == len(job_names) and len(tile_starts) == len(tile_names)
    assert min(tile_starts) < max(job_ends), "every fusion task waited for the last job"
    assert fractions[-1] == pytest.approx(1.0)
    assert fractions == sorted(fractions)
    same_outputs(tmp_path / "cli", tmp_path / "run")
