"""Fixtures of the Python suite (run by ctest as python/bindings): the data folder, the CLI, a tiny
synthetic city. Real data missing: the test skips, or fails under CI=true, as the C++ tests do."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _data_dir():
    return pathlib.Path(os.environ.get("SATSTEREO_DATA_DIR", ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def data():
    """The path of a file or folder of ../shared/data, or a skip (a failure under CI=true)."""

    def path(relative):
        p = _data_dir() / relative
        if not p.exists():
            message = f"test data {relative} is missing under {_data_dir()}"
            if os.environ.get("CI") == "true":
                pytest.fail(message + " (CI=true: data must be present)")
            pytest.skip(message + "; put ../shared/data beside the repository or set SATSTEREO_DATA_DIR")
        return p

    return path


@pytest.fixture(scope="session")
def cli():
    """Runs the satstereo binary of this build; returns the completed process."""
    binary = os.environ.get("SATSTEREO_CLI")
    if not binary:
        pytest.fail("SATSTEREO_CLI (the satstereo binary) is not set: run the suite through ctest")

    def run(*args, check=True):
        result = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"satstereo {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
        return result

    return run


@pytest.fixture(scope="session")
def tiny_city(tmp_path_factory, cli):
    """The synthetic 'tiny' city (three views with labels and the true DSM)."""
    folder = tmp_path_factory.mktemp("city") / "city"
    cli("synth", "--preset", "tiny", "--out", folder, "-q")
    return folder
