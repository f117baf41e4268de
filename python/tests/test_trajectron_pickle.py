"""Trajectron++'s processed environments from Python (trajrt.trajectron.load_environment):
the same predictions as the CLI on the pickle and as the raw file, the evaluation of a
pickle as `trajrt eval --data X.pkl`, and a pickle that names another global refused."""
import json
import os
import pickle

import numpy as np
import pytest

import trajrt
import trajrt.trajectron
from trajrt import _core

from conftest import ETH_MODEL, SHARED_DIR, run_cli

ETH_PICKLE = os.path.join(SHARED_DIR, "trajectron", "processed", "eth_test.pkl")


@pytest.fixture(scope="module")
def environment():
    return trajrt.trajectron.load_environment(ETH_PICKLE)


def test_environment_holds_the_scenes(environment, model):
    assert len(environment) >= 1 and len(list(environment)) == len(environment)
    scene = environment[0]
    assert isinstance(scene, trajrt.Scene) and len(scene) > 300
    assert scene.name.startswith("eth") and scene.dt == pytest.approx(0.4)
    assert scene.mismatches(model) == []  # the model's own data set: its statistics


@pytest.mark.parametrize("t", (10, 960))
def test_pickle_scene_predicts_as_cli_and_raw_file(environment, predictor, eth_scene, t):
    ref = run_cli("predict", "--model", ETH_MODEL, "--data", ETH_PICKLE, "--t", str(t), "--json")
    out = predictor.predict(environment[0], t, all_modes=True)
    assert len(ref["agents"]) > 0 and out.agent_ids == [a["id"] for a in ref["agents"]]
    np.testing.assert_array_equal(out.ml, np.array([a["ml"] for a in ref["agents"]], dtype=np.float32))
    modes = np.array([[m["traj"] for m in a["modes"]] for a in ref["agents"]], dtype=np.float32)
    np.testing.assert_array_equal(out.modes, modes)
    # The pickle stores what the raw file's central derivative computes: the same predictions
    # to float rounding. Its nodes come in process_data.py's order, the raw file's agents by
    # first timestep, and that order is the order of the neighbour sums (bit for bit in the
    # same order: tests/eval/pickle_vs_raw_eval_test.cpp).
    raw = predictor.predict(eth_scene, t, all_modes=True)
    assert sorted(raw.agent_ids) == sorted(out.agent_ids)
    order = [raw.agent_ids.index(i) for i in out.agent_ids]
    np.testing.assert_allclose(raw.ml[order], out.ml, rtol=0, atol=1e-5)
    np.testing.assert_allclose(raw.modes[order], out.modes, rtol=0, atol=1e-5)


def test_pickle_evaluation_equals_cli(model):
    ref = run_cli("eval", "--model", ETH_MODEL, "--data", ETH_PICKLE, "--metrics", "ml", "--json")
    evaluator = _core.Evaluator(model, [ETH_PICKLE], "central", ["ml"])
    records = evaluator.evaluate(evaluator.timesteps())
    assert json.loads(_core.reduce_records([records], ["ml"])) == ref  # bit for bit
    assert round(ref["ml_ade"], 2) == 0.71 and round(ref["ml_fde"], 2) == 1.66  # the published eth vel ML


class _RunsCode:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_pickle_naming_another_global_is_refused(tmp_path):
    marker = tmp_path / "ran"
    hostile = tmp_path / "hostile.pkl"
    hostile.write_bytes(pickle.dumps(_RunsCode(str(marker)), protocol=4))
    with pytest.raises(trajrt.Error) as err:
        trajrt.trajectron.load_environment(hostile)
    assert err.value.code == "invalid_argument"
    assert f"'{os.system.__module__}.system'" in err.value.message  # named: 'posix.system'
    assert not marker.exists()


def test_missing_file_is_an_error(tmp_path):
    with pytest.raises(trajrt.Error) as err:
        trajrt.trajectron.load_environment(tmp_path / "none.pkl")
    assert err.value.code == "io_error"
