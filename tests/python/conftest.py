"""Fixtures of the Python tests: the built package (PYTHONPATH=build/python, set by CTest), the
command-line program they compare against, and the repository's configs."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("MACDEC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
MACDEC_BIN = os.environ.get("MACDEC_BIN", str(SOURCE_DIR / "build" / "experiments" / "macdec"))
SAR = SOURCE_DIR / "configs" / "scenarios" / "sar.json"
SAR_OBSTACLES = SOURCE_DIR / "configs" / "scenarios" / "sar-obstacles.json"
DECTIGER = SOURCE_DIR / "configs" / "problems" / "dectiger.dpomdp"


def run_cli(*args, cwd=None):
    """Runs `macdec ARGS` and returns its standard output; fails the test on a non-zero exit."""
    r = subprocess.run([MACDEC_BIN, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, f"macdec {' '.join(map(str, args))} failed: {r.stderr}"
    return r.stdout


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


@pytest.fixture(scope="session")
def macdec():
    import macdec as m
    return m


@pytest.fixture(scope="session")
def sar(macdec):
    return macdec.Scenario.load(str(SAR))


@pytest.fixture(scope="session")
def sar_obstacles(macdec):
    return macdec.Scenario.load(str(SAR_OBSTACLES))


@pytest.fixture(scope="session")
def dectiger(macdec):
    return macdec.Problem.load(str(DECTIGER))
