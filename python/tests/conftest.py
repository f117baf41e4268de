"""Shared fixtures: the build tree (TRAJRT_BUILD_DIR, set by CTest), the converted
models (tests/convert_all.sh fills build/models) and the ETH test scene."""
import json
import os
import subprocess

import pytest

import trajrt

BUILD_DIR = os.environ.get("TRAJRT_BUILD_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SHARED_DIR = os.environ.get("TRAJRT_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
ETH_SCENE = os.path.join(SHARED_DIR, "trajectron", "raw", "eth", "test", "biwi_eth.txt")
ETH_MODEL = os.path.join(BUILD_DIR, "models", "eth_vel.trajrt")
CLI = os.path.join(BUILD_DIR, "bin", "trajrt")


def run_cli(*args):
    """The last stdout line of `trajrt ARGS` parsed as JSON (the --json outputs)."""
    proc = subprocess.run([CLI, *args], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="session")
def model():
    return trajrt.Model.load(ETH_MODEL)


@pytest.fixture(scope="session")
def eth_scene(model):
    # The model's dt (float32 0.4), as `trajrt predict` and `trajrt eval` read the file.
    return trajrt.Scene.read_eth_ucy(ETH_SCENE, "central", model.dt, model)


@pytest.fixture(scope="session")
def predictor(model, eth_scene):
    return trajrt.Predictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene), max_samples=2000)
