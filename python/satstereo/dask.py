"""Dask as an engine of satstereo's stages: a plan's jobs and fusion tiles as Dask tasks.

The stages have files as their contract (DIR/plan.json, DIR/jobs/<job>/, DIR/fused/<tile>.tile), so
any `distributed` client runs them: a LocalCluster, dask-jobqueue on Slurm or PBS, Kubernetes. Every
worker needs the run folder on a shared file system and satstereo importable. Each job is one task,
each fusion tile one task that depends on the jobs it needs only (the plan names them), so a tile
is fused as soon as its own jobs are done, while others still run; the finish runs in the calling
process once every tile is fused. Idempotent like the other engines: a finished job or tile is
reused, so running again after a lost worker does only what is missing.

    from distributed import Client
    import satstereo, satstereo.dask
    client = Client("scheduler:8786")
    satstereo.plan(images, "run")
    report = satstereo.dask.run("run", client)
    report = satstereo.dask.dsm(images, "run2", client=client, labels=labels)  # plan, then run
"""

import os
import uuid
import warnings

import satstereo


def _run_job(run_dir, job_id, threads, retries):
    summary = satstereo.run_jobs(run_dir, [job_id], threads=threads, retries=retries)
    return {"id": job_id, "failed": [f["reason"] for f in summary["failed"]], "outside": summary["outside"],
            "retried": summary["retried"]}


def _fuse_tile(run_dir, tile_id, threads, allow_missing, *jobs):
    # jobs: the outcomes of the tile's own jobs (Dask passes them once they are done). None: fuse
    # without the failed ones, as satstereo dsm does.
    missing_ok = any(job["failed"] for job in jobs) if allow_missing is None else allow_missing
    return satstereo.fuse_tiles(run_dir, [tile_id], allow_missing=missing_ok, threads=threads)


def run(run_dir, client, *, threads_per_task=1, allow_missing=None, progress=None, retries=0):
    """Runs a planned run folder's jobs and fusion tiles on `client`, then finishes it here.

    threads_per_task: the kernels' threads of each task (match the workers' threads).
    retries: a job that fails for the machine (I/O, memory) is run again up to this many times in its
    task, as `satstereo run --retries` (a lost worker's tasks Dask itself runs again elsewhere).
    allow_missing: fuse and finish without the jobs that failed. None (default) does as `satstereo dsm`:
    the run goes on without failed jobs, and fails (satstereo.Error) when every job failed.
    progress: progress(fraction, message) as tasks end; False cancels the tasks left (CancelledError).
    Returns report.json as a dict, as satstereo.finish does.
    """
    from distributed import as_completed

    run_dir = os.path.abspath(str(run_dir))
    plan = satstereo.read_plan(run_dir)
    # Task keys name the job and this call, so no two calls share a result on one cluster.
    tag = uuid.uuid4().hex[:8]
    jobs = {
        job["id"]: client.submit(_run_job, run_dir, job["id"], threads_per_task, retries,
                                 key=f"satstereo-{tag}-{job['name']}", pure=False)
        for job in plan["jobs"]
    }
    tiles = [
        client.submit(_fuse_tile, run_dir, tile["id"], threads_per_task, allow_missing,
                      *[jobs[i] for i in tile["jobs"]], key=f"satstereo-{tag}-{tile['name']}", pure=False)
        for tile in plan["fusion_tiles"]
    ]
    total = len(jobs) + len(tiles) + 1  # the finish last
    done = 0
    failed = []

    def report(message, fraction=None):
        nonlocal done
        done += 1
        if progress is not None and progress(done / total if fraction is None else fraction, message) is False:
            for future in list(jobs.values()) + tiles:
                future.cancel()
            raise satstereo.CancelledError(f"dask: cancelled by the progress callback after {done} of {total} tasks")

    job_futures = set(jobs.values())
    for result in as_completed(list(jobs.values()) + tiles):
        outcome = result.result()
        if result in job_futures:
            failed.extend(outcome["failed"])
            report(f"job {outcome['id']}")
        else:
            report("fusion tile")
    if jobs and len(failed) == len(jobs) and allow_missing is not True:
        raise satstereo.Error(f"dask: every job failed; the first: {failed[0]}")
    finished = satstereo.finish(run_dir, allow_missing=bool(failed) if allow_missing is None else allow_missing)
    report("finished", 1.0)
    return finished


def dsm(images=None, out=None, config=None, client=None, *, overwrite=False, threads_per_task=1, progress=None,
        retries=0, **kwargs):
    """Plans here (satstereo.plan with the same arguments, in satstereo.dsm's order), then runs the
    plan on `client` (run). The order of before, dsm(client, images, out, config), still works for
    now, with a DeprecationWarning."""
    if hasattr(images, "submit") and not hasattr(client, "submit"):
        warnings.warn("satstereo.dask.dsm(client, images, out, ...) is deprecated: call "
                      "satstereo.dask.dsm(images, out, client=client, ...), the order of satstereo.dsm",
                      DeprecationWarning, stacklevel=2)
        client, images, out, config = images, out, config, client
    if client is None:
        raise satstereo.InvalidInputError("satstereo.dask.dsm: client (a distributed.Client) is needed")
    satstereo.plan(images, out, config, overwrite=overwrite, **kwargs)
    return run(out, client, threads_per_task=threads_per_task, progress=progress, retries=retries)
