"""Mismatch warnings: a scene at another dt is predicted with a trajrt.MismatchWarning
(the CLI's warning line); the model's own dt warns nothing; real errors still raise."""
import warnings

import numpy as np
import pytest

import trajrt


def _track(dt):
    return [("ped", "PEDESTRIAN", 0, np.array([[0.25 * i, 0.0, 0.25 / dt, 0.0, 0.0, 0.0] for i in range(8)]))]


def test_other_dt_warns_and_still_predicts(model):
    predictor = trajrt.Predictor(model, max_agents=4)
    with pytest.warns(trajrt.MismatchWarning, match=r"the scene's dt is 0\.5 s but the model was trained at dt 0\.4 s"):
        out = predictor.predict(_track(0.5), 7, dt=0.5)
    assert out.ml.shape == (1, model.prediction_horizon, 2)
    scene = trajrt.as_scene(_track(0.5), dt=0.5)
    assert len(scene.mismatches(model)) == 1


def test_model_dt_warns_nothing(model):
    predictor = trajrt.Predictor(model, max_agents=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", trajrt.MismatchWarning)
        predictor.predict(_track(0.4), 7, dt=0.4)
        predictor.predict(_track(0.4), 7, dt=model.dt)
    assert trajrt.as_scene(_track(0.4), dt=0.4).mismatches(model) == []


def test_warning_can_be_made_an_error_and_errors_stay_errors(model):
    predictor = trajrt.Predictor(model, max_agents=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", trajrt.MismatchWarning)
        with pytest.raises(trajrt.MismatchWarning):
            predictor.predict(_track(0.5), 7, dt=0.5)
    with pytest.raises(trajrt.Error):
        predictor.predict([("ped", "CYCLIST", 0, _track(0.4)[0][3])], 7, dt=0.4)
