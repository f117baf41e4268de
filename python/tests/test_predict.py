"""The Python outputs against the C++ CLI (`trajrt predict --json`), bit for bit:
the CLI writes each float32 through nlohmann::json, which prints the shortest
decimal that reads back to the same double, so float32(value) is the exact output."""
import json
import warnings

import numpy as np
import pytest

import trajrt

from conftest import CLI, ETH_MODEL, ETH_SCENE, run_cli

# A quiet and a busy timestep of the ETH test scene (agents predicted at each: 5 and 25).
TIMESTEPS = (10, 960)


@pytest.mark.parametrize("t", TIMESTEPS)
def test_predict_equals_cli(predictor, eth_scene, t):
    ref = run_cli("predict", "--model", ETH_MODEL, "--data", ETH_SCENE, "--t", str(t), "--json")
    out = predictor.predict(eth_scene, t, all_modes=True)
    assert len(ref["agents"]) > 0
    assert out.agent_ids == [a["id"] for a in ref["agents"]]
    assert out.agent_types == [a["type"] for a in ref["agents"]]
    ml = np.array([a["ml"] for a in ref["agents"]], dtype=np.float32)
    modes = np.array([[m["traj"] for m in a["modes"]] for a in ref["agents"]], dtype=np.float32)
    pz = np.array([[m["p"] for m in a["modes"]] for a in ref["agents"]], dtype=np.float32)
    assert out.ml.dtype == np.float32 and out.ml.shape == ml.shape == (len(ref["agents"]), 12, 2)
    assert out.modes.shape == modes.shape == (len(ref["agents"]), out.num_modes, 12, 2)
    np.testing.assert_array_equal(out.ml, ml)
    np.testing.assert_array_equal(out.modes, modes)
    np.testing.assert_array_equal(out.pz, pz)


def test_outputs_shapes_and_copies(predictor, eth_scene, model):
    out = predictor.predict(eth_scene, 960, all_modes=True, num_samples=7, seed=3, most_likely_distribution=True,
                            full_distribution=True, keep_condition=True)
    A, M, PH = len(out), out.num_modes, model.prediction_horizon
    assert M == model.latent_k ** model.latent_n
    assert out.samples.shape == (A, 7, PH, 2)
    assert out.ml_mus.shape == (A, PH, 2) and out.ml_covs.shape == (A, PH, 2, 2)
    assert out.ml_controls.shape == (A, PH, 5) and out.mode_controls.shape == (A, M, PH, 5)
    assert out.full_log_weights.shape == (A, PH, M) and out.full_covs.shape == (A, PH, M, 2, 2)
    assert all(c.ndim == 1 and c.size > 0 for c in out.condition)
    np.testing.assert_allclose(out.pz.sum(axis=1), 1.0, rtol=1e-5)
    # The argmax-z mode fed back with the GMM mode is the most likely path.
    for a in range(A):
        np.testing.assert_array_equal(out.modes[a, out.most_likely_z[a]], out.ml[a])
    # Outputs are copies: the next predict does not change them.
    kept = out.ml.copy()
    predictor.predict(eth_scene, 10)
    np.testing.assert_array_equal(out.ml, kept)
    # Same seed, same samples.
    again = predictor.predict(eth_scene, 960, most_likely=False, num_samples=7, seed=3)
    np.testing.assert_array_equal(again.samples, out.samples)
    assert out.ml is not None and again.ml is None


def test_pruning_and_only_agents(predictor, eth_scene):
    full = predictor.predict(eth_scene, 960, all_modes=True)
    pruned = predictor.predict(eth_scene, 960, all_modes=True, prune_topk=3)
    assert (pruned.num_kept_modes <= 3).all() and (pruned.mode_kept.sum(axis=1) == pruned.num_kept_modes).all()
    assert np.isnan(pruned.modes[~pruned.mode_kept]).all()
    np.testing.assert_array_equal(pruned.pz_unpruned, full.pz)
    some = [int(full.scene_index[1]), int(full.scene_index[3])]
    only = predictor.predict(eth_scene, 960, only_agents=some)
    assert list(only.scene_index) == some
    np.testing.assert_array_equal(only.ml, full.ml[[1, 3]])


def test_deadline(predictor, eth_scene):
    # The budget itself is tested deterministically in C++ (tests/runtime/deadline_test.cpp);
    # here: the keyword reaches the request, and what any budget returns is consistent.
    full = predictor.predict(eth_scene, 960, all_modes=True)
    budgeted = predictor.predict(eth_scene, 960, all_modes=True, deadline_us=1)
    np.testing.assert_array_equal(budgeted.ml, full.ml)
    assert budgeted.mode_kept[np.arange(len(full)), full.most_likely_z].all()
    held = budgeted.mode_kept
    np.testing.assert_array_equal(budgeted.modes[held], full.modes[held])
    assert np.isnan(budgeted.modes[~held]).all()
    np.testing.assert_allclose(budgeted.covered_mass, np.where(held, full.pz, 0).sum(axis=1), atol=1e-6)
    huge = predictor.predict(eth_scene, 960, all_modes=True, deadline_us=10**9)
    np.testing.assert_array_equal(huge.modes, full.modes)
    assert (huge.covered_mass == 1).all()
    with pytest.raises(trajrt.Error, match="deadline_us"):
        predictor.predict(eth_scene, 960, deadline_us=-1)


def test_scene_dict_and_numpy_paths(predictor, eth_scene):
    ref = predictor.predict(eth_scene, 960, all_modes=True)
    layout = json.loads(eth_scene.to_json())  # the JSON scene layout of docs/scene_format.md
    from_dict = predictor.predict(layout, 960, all_modes=True)
    agents = [dict(id=a["id"], type=a["type"], first_timestep=a["first_timestep"],
                   states=np.asarray(a["states"], dtype=np.float64), is_robot=a.get("is_robot", False))
              for a in layout["agents"]]
    from_numpy = predictor.predict(agents, 960, all_modes=True, dt=layout["dt"])
    as_tuples = trajrt.Scene.from_agents([(a["id"], a["type"], a["first_timestep"], a["states"]) for a in agents],
                                         layout["dt"])
    from_tuples = predictor.predict(as_tuples, 960)
    for out in (from_dict, from_numpy):
        assert out.agent_ids == ref.agent_ids
        np.testing.assert_array_equal(out.ml, ref.ml)
        np.testing.assert_array_equal(out.modes, ref.modes)
    np.testing.assert_array_equal(from_tuples.ml, ref.ml)


def test_scene_dict_errors_name_the_field(predictor):
    bad = {"dt": 0.4, "agents": [{"id": "1", "type": "PEDESTRIAN", "first_timestep": 0,
                                  "states": [[0, 0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]}]}
    with pytest.raises(trajrt.Error) as e:
        predictor.predict(bad, 1)
    assert e.value.code == "invalid_argument" and "agents[0].states[1]" in e.value.message


def test_bf16_equals_cli_bf16(model, eth_scene):
    """precision="bf16" is the CLI's --precision bf16, bit for bit; where the kernel path
    has no bf16 product both run fp32, and the Python side warns (the property says which ran)."""
    ref = run_cli("predict", "--model", ETH_MODEL, "--data", ETH_SCENE, "--t", "960", "--precision", "bf16", "--json")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        p = trajrt.Predictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene), max_samples=0,
                             precision="bf16")
    assert p.precision in ("fp32", "bf16")
    assert (p.precision == "fp32") == any("bf16" in str(w.message) for w in caught)
    out = p.predict(eth_scene, 960, all_modes=True)
    np.testing.assert_array_equal(out.ml, np.array([a["ml"] for a in ref["agents"]], dtype=np.float32))
    np.testing.assert_array_equal(out.modes, np.array([[m["traj"] for m in a["modes"]] for a in ref["agents"]],
                                                      dtype=np.float32))
