#!/usr/bin/env python3
"""Whether satstereo.dask fuses tiles while jobs still run, on a synthetic scene, and the bytes.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/dask_overlap.py SYNTH_DIR OUT_DIR [--max-pairs 6]

SYNTH_DIR: a `satstereo synth` folder (its views, labels and AOI). Plans the scene's AOI, runs the plan
on a LocalCluster of two worker processes of one thread, and reads Dask's task stream: when the
fusion tasks started against when the last job ended. Then compares dsm.tif with the CLI's
`satstereo dsm` of the same configuration (SATSTEREO_CLI, default build/apps/satstereo/satstereo).
The figures go to benchmarks/README.md.
"""

import argparse
import json
import os
import pathlib
import subprocess
import time

import distributed

import satstereo
import satstereo.dask


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("synth", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--max-pairs", type=int, default=6)
    args = parser.parse_args()
    manifest = json.loads((args.synth / "manifest.json").read_text())
    images = sorted(str(p) for p in args.synth.glob("view_??.ntf"))
    labels = sorted(str(p) for p in args.synth.glob("view_??_labels.tif"))
    aoi = manifest["scene"]["aoi_lonlat"]
    config = {"aoi_lonlat": aoi, "selection": {"max_pairs": args.max_pairs}}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "config.json").write_text(json.dumps(config))
    cli = os.environ.get("SATSTEREO_CLI", "build/apps/satstereo/satstereo")
    subprocess.run([cli, "dsm", *images, "--labels", *labels, "--config", str(args.out / "config.json"), "--out",
                    str(args.out / "cli"), "--overwrite", "-q"], check=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            start = time.time()
            with distributed.get_task_stream(client) as stream:
                satstereo.dask.dsm(images, args.out / "dask", config, client=client, labels=labels,
                                   overwrite=True)
            wall = time.time() - start
    plan = satstereo.read_plan(args.out / "dask")
    jobs = {j["name"] for j in plan["jobs"]}
    tiles = {t["name"] for t in plan["fusion_tiles"]}
    job_ends, tile_starts = [], []
    for task in stream.data:
        name = str(task["key"]).rsplit("-", 1)[-1]
        for span in task["startstops"]:
            if span["action"] != "compute":
                continue
            if name in jobs:
                job_ends.append(span["stop"])
            elif name in tiles:
                tile_starts.append(span["start"])
    last_job = max(job_ends)
    before = sum(1 for t in tile_starts if t < last_job)
    same = (args.out / "cli" / "dsm.tif").read_bytes() == (args.out / "dask" / "dsm.tif").read_bytes()
    print(f"{len(jobs)} jobs, {len(tiles)} fusion tiles; {before} fusion tasks started before the last job ended, "
          f"the first {last_job - min(tile_starts):.1f} s before it; wall {wall:.1f} s; "
          f"dsm.tif {'the same bytes as the CLI' if same else 'DIFFERS from the CLI'}")


if __name__ == "__main__":
    main()
