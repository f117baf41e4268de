"""trajrt.OnlinePredictor: the window encoder streamed frame by frame equals the
offline Predictor on the full scene (trajrt/online_predictor.h)."""
import json

import numpy as np
import pytest

import trajrt


def frames_until(layout, t_end):
    """The ETH scene as online frames 0..t_end (full state rows)."""
    frames = []
    for t in range(t_end + 1):
        frame = []
        for a in layout["agents"]:
            row = t - a["first_timestep"]
            if 0 <= row < len(a["states"]):
                frame.append({"id": a["id"], "type": a["type"], "state": np.asarray(a["states"][row])})
        frames.append(frame)
    return frames


def test_window_stream_equals_offline(model, predictor, eth_scene):
    t = 120
    layout = json.loads(eth_scene.to_json())
    online = trajrt.OnlinePredictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene))
    for frame in frames_until(layout, t):
        online.step(frame)
    assert online.last_t == t
    got = online.predict(all_modes=True)
    ref = predictor.predict(eth_scene, t, all_modes=True)
    assert len(ref) > 0 and sorted(got.agent_ids) == sorted(ref.agent_ids)
    order = [got.agent_ids.index(i) for i in ref.agent_ids]
    np.testing.assert_array_equal(got.ml[order], ref.ml)
    np.testing.assert_array_equal(got.modes[order], ref.modes)
    np.testing.assert_array_equal(got.pz[order], ref.pz)


def test_incremental_positions_only(model, eth_scene):
    layout = json.loads(eth_scene.to_json())
    online = trajrt.OnlinePredictor(model, encoder="incremental", max_agents=len(eth_scene),
                                    max_neighbors=len(eth_scene))
    for frame in frames_until(layout, 40):
        online.step([{"id": a["id"], "type": a["type"], "x": float(a["state"][0]), "y": float(a["state"][1])}
                     for a in frame])
    out = online.predict(num_samples=4, seed=2)
    assert len(out) == len([a for a in frames_until(layout, 40)[-1]])
    assert np.isfinite(out.ml).all() and out.samples.shape == (len(out), 4, 12, 2)
    online.reset()
    assert online.num_tracked == 0 and online.last_t == -1


def test_online_precision_bf16_as_offline(model, eth_scene):
    """precision="bf16" reaches both encoder modes; the window stream then equals the offline
    bf16 Predictor bit for bit, and a fallback to fp32 warns (the property says which runs)."""
    import warnings
    t = 40
    layout = json.loads(eth_scene.to_json())
    offline = trajrt.Predictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene), precision="bf16")
    for encoder in ("window", "incremental"):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            online = trajrt.OnlinePredictor(model, encoder=encoder, max_agents=len(eth_scene),
                                            max_neighbors=len(eth_scene), precision="bf16")
        assert online.precision == offline.precision
        assert (online.precision == "fp32") == any("bf16" in str(w.message) for w in caught)
    online = trajrt.OnlinePredictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene), precision="bf16")
    for frame in frames_until(layout, t):
        online.step(frame)
    got, ref = online.predict(all_modes=True), offline.predict(eth_scene, t, all_modes=True)
    assert len(ref) > 0
    order = [got.agent_ids.index(i) for i in ref.agent_ids]
    np.testing.assert_array_equal(got.modes[order], ref.modes)
    fp32 = trajrt.Predictor(model, max_agents=len(eth_scene), max_neighbors=len(eth_scene)).predict(
        eth_scene, t, all_modes=True)
    if offline.precision == "bf16":  # the keyword changed the decoder (not silently fp32)
        assert not np.array_equal(fp32.modes, ref.modes)
    with pytest.raises(trajrt.Error):
        trajrt.OnlinePredictor(model, precision="fp16")
