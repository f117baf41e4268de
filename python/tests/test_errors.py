"""Failures raise trajrt.Error carrying the StatusCode name and the Status message."""
import os

import numpy as np
import pytest

import trajrt

from conftest import ETH_MODEL


def agent(states, id_="1", type_="PEDESTRIAN"):
    return {"id": id_, "type": type_, "first_timestep": 0, "states": np.asarray(states, dtype=np.float64)}


def test_error_is_an_exception_type():
    assert issubclass(trajrt.Error, Exception)


def test_missing_model_file():
    with pytest.raises(trajrt.Error) as e:
        trajrt.Model.load("/nonexistent/model.trajrt")
    assert e.value.code == "not_found" and "/nonexistent/model.trajrt" in e.value.message
    assert str(e.value).startswith("not_found: ")


def test_corrupt_model_file(tmp_path):
    bad = tmp_path / "bad.trajrt"
    bad.write_bytes(open(ETH_MODEL, "rb").read()[:1000])
    with pytest.raises(trajrt.Error) as e:
        trajrt.Model.load(str(bad))
    assert e.value.code == "corrupt_model"


def test_bad_scenes(model):
    p = trajrt.Predictor(model, max_agents=2, max_neighbors=2, max_samples=10)
    track = np.zeros((10, 6))
    track[:, 0] = np.arange(10) * 0.1
    with pytest.raises(trajrt.Error) as e:  # wrong state size
        p.predict([agent(np.zeros((10, 5)))], 9, dt=0.4)
    assert e.value.code == "invalid_argument" and "state" in e.value.message
    nan = track.copy()
    nan[9, 1] = np.nan
    with pytest.raises(trajrt.Error) as e:
        p.predict([agent(nan)], 9, dt=0.4)
    assert e.value.code == "invalid_argument"
    with pytest.raises(trajrt.Error) as e:  # more agents than max_agents
        p.predict([agent(track, str(i)) for i in range(3)], 9, dt=0.4)
    assert e.value.code == "capacity_exceeded"
    with pytest.raises(trajrt.Error) as e:  # more samples than max_samples
        p.predict([agent(track)], 9, num_samples=11, dt=0.4)
    assert e.value.code == "capacity_exceeded"
    with pytest.raises(trajrt.Error) as e:
        p.predict([agent(track, type_="CYCLIST")], 9, dt=0.4)
    assert e.value.code in ("not_found", "invalid_argument") and "CYCLIST" in e.value.message
    with pytest.warns(trajrt.MismatchWarning):  # dt mismatch: a warning, not an error (test_mismatch.py)
        p.predict([agent(track)], 9, dt=0.5)
    with pytest.raises(trajrt.Error) as e:  # a field missing from an agent
        p.predict([{"id": "1", "type": "PEDESTRIAN", "states": track}], 9, dt=0.4)
    assert "agents[0].first_timestep" in e.value.message
    # The predictor stays usable after errors.
    assert len(p.predict([agent(track)], 9, dt=0.4)) == 1


def test_bad_options(model):
    with pytest.raises(trajrt.Error) as e:
        trajrt.Predictor(model, kernel_path="sse1")
    assert "sse1" in e.value.message
    with pytest.raises(trajrt.Error) as e:
        trajrt.Predictor(model, precision="fp16")
    assert e.value.code == "invalid_argument" and "fp16" in e.value.message
    with pytest.raises(trajrt.Error) as e:
        trajrt.OnlinePredictor(model, encoder="psychic")
    assert e.value.code == "invalid_argument" and "psychic" in e.value.message


def test_bad_files():
    with pytest.raises(trajrt.Error) as e:
        trajrt.Scene.read_eth_ucy("/nonexistent.txt")
    assert "/nonexistent.txt" in e.value.message
    with pytest.raises(trajrt.Error) as e:
        trajrt.Scene.from_json("{\"dt\": 0.4, \"agents\": [], \"extra\": 1}")
    assert "extra" in e.value.message


def test_bad_online_frame(model):
    online = trajrt.OnlinePredictor(model, max_agents=4)
    online.step([{"id": "a", "type": "PEDESTRIAN", "x": 0.0, "y": 0.0}])
    with pytest.raises(trajrt.Error) as e:  # duplicate id: nothing changes
        online.step([{"id": "b", "type": "PEDESTRIAN", "x": 0.0, "y": 0.0},
                     {"id": "b", "type": "PEDESTRIAN", "x": 1.0, "y": 0.0}])
    assert e.value.code == "invalid_argument"
    assert online.last_t == 0 and online.num_tracked == 1
    with pytest.raises(trajrt.Error):  # not consecutive
        online.step([], t=5)
