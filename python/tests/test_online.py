"""trajrt.OnlinePredictor: the window encoder streamed frame by frame equals the
offline Predictor on the full scene (trajrt/online_predictor.h)."""
import json

import numpy as np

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
