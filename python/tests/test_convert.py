"""trajrt.convert runs the converter (converter/trajrt_convert) and writes the same
bytes tests/convert_all.sh wrote into build/models."""
import os

import pytest

import trajrt

from conftest import BUILD_DIR, SHARED_DIR

SRC = os.path.join(SHARED_DIR, "trajectron", "models", "eth_vel")


def test_convert_matches_convert_all(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a relative output path names the caller's folder
    written = trajrt.convert(os.path.join(SRC, "model_registrar-100.pt"), os.path.join(SRC, "config.json"), "eth_ucy",
                             "eth_vel.trajrt")
    out = tmp_path / "eth_vel.trajrt"
    assert written == str(out)
    assert out.read_bytes() == open(os.path.join(BUILD_DIR, "models", "eth_vel.trajrt"), "rb").read()
    model = trajrt.Model.load(str(out))
    assert model.agent_types == ["PEDESTRIAN"]


def test_convert_error(tmp_path):
    with pytest.raises(trajrt.Error) as e:
        trajrt.convert(str(tmp_path / "missing.pt"), os.path.join(SRC, "config.json"), "eth_ucy",
                       str(tmp_path / "x.trajrt"))
    assert "missing.pt" in e.value.message
