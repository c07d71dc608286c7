#!/usr/bin/env python3
"""What the Python bindings cost over the C++ calls they wrap, and whether two threads match at once.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_bench.py [--repeats 7]

- match: satstereo.match on a 1024 x 1024 uint16 pair (the Pleiades image of ../shared/data and a
  copy shifted by 7 columns), 128 disparities, against the same MatchStereo call timed inside C++
  (satstereo._satstereo._match_seconds_in_cpp: no conversion, no GIL). Target: within 5 %.
- project: Rpc.project on 1 M points against ProjectBatch timed inside C++ on the same arrays
  (Rpc._project_seconds_in_cpp). Target: within 10 %.
- GIL: two threads each running match at once against one thread running it twice in a row; with
  the GIL released the two threads take less than 1.5x one match (on 2 cores or more; the kernels'
  OpenMP threads are set to 1 for this part so that each thread is one core).
Medians of --repeats runs, alternating the two sides; the figures go to benchmarks/README.md.
"""

import argparse
import os
import pathlib
import statistics
import threading
import time

import numpy as np
from osgeo import gdal

import satstereo
from satstereo import _satstereo as core

DATA = pathlib.Path(os.environ.get("SATSTEREO_DATA_DIR", pathlib.Path(__file__).resolve().parents[2] / "shared" / "data"))


def timed(function):
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def pairwise(a, b):
    """The median and range of the ratios of the runs made one after the other."""
    ratios = sorted(x / y for x, y in zip(a, b))
    return f"pair ratios median {statistics.median(ratios):.3f} ({ratios[0]:.3f} - {ratios[-1]:.3f})"


def pair():
    dataset = gdal.Open(str(DATA / "s2p_pleiades/input_pair/img_01.tif"))
    left = dataset.GetRasterBand(1).ReadAsArray()[:1024, :1024].astype(np.uint16)
    right = np.roll(left, -7, axis=1)
    return np.ascontiguousarray(left), np.ascontiguousarray(right)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    left, right = pair()
    options = dict(min_disparity=-64, max_disparity=63)

    python_s, cpp_s = [], []
    satstereo.match(left, right, **options)  # warm-up: pages, Highway dispatch
    for _ in range(args.repeats):
        python_s.append(timed(lambda: satstereo.match(left, right, **options)))
        cpp_s.append(core._match_seconds_in_cpp(left, right, 1, **options)[0])
    m_py, m_cpp = statistics.median(python_s), statistics.median(cpp_s)
    print(f"match 1024 x 1024 x 128: Python {m_py * 1e3:.1f} ms, C++ {m_cpp * 1e3:.1f} ms, "
          f"ratio of medians {m_py / m_cpp:.3f}, {pairwise(python_s, cpp_s)}")

    rpc = satstereo.Rpc.read(str(DATA / "s2p_pleiades/input_pair/img_01.tif"))
    rng = np.random.default_rng(0)
    lon, lat = rpc.localize(rng.uniform(0, 1024, 1_000_000), rng.uniform(0, 1024, 1_000_000), 2300.0)
    h = rng.uniform(2200, 2400, 1_000_000)
    python_s, cpp_s = [], []
    rpc.project(lon, lat, h)
    for _ in range(args.repeats):
        python_s.append(timed(lambda: rpc.project(lon, lat, h)))
        cpp_s.append(rpc._project_seconds_in_cpp(lon, lat, h, 1)[0])
    p_py, p_cpp = statistics.median(python_s), statistics.median(cpp_s)
    print(f"project 1 M points: Python {p_py * 1e3:.2f} ms ({1 / p_py:.1f} M points/s), C++ "
          f"{p_cpp * 1e3:.2f} ms ({1 / p_cpp:.1f} M points/s), ratio of medians {p_py / p_cpp:.3f}, "
          f"{pairwise(python_s, cpp_s)}")

    satstereo.set_threads(1)

    def two_threads():
        threads = [threading.Thread(target=lambda: satstereo.match(left, right, **options)) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    serial_s, parallel_s = [], []
    for _ in range(args.repeats):
        serial_s.append(timed(lambda: satstereo.match(left, right, **options)))
        parallel_s.append(timed(two_threads))
    s1, s2 = statistics.median(serial_s), statistics.median(parallel_s)
    print(f"GIL: one match {s1 * 1e3:.1f} ms, two threads matching at once {s2 * 1e3:.1f} ms, "
          f"ratio of medians {s2 / s1:.3f}, {pairwise(parallel_s, serial_s)}")


if __name__ == "__main__":
    main()
