"""Environment presets: what a Trajectron++ model needs at inference that config.json does not hold.

Standardization and attention radii belong to the data set's Environment
(experiments/*/process_data.py), not to the model config.
"""
import json
import math

ETH_UCY = {
    "name": "eth_ucy",
    "dt": 0.4,
    "node_types": ["PEDESTRIAN"],
    "standardization": {
        "PEDESTRIAN": {
            "position": {"x": {"mean": 0, "std": 1}, "y": {"mean": 0, "std": 1}},
            "velocity": {"x": {"mean": 0, "std": 2}, "y": {"mean": 0, "std": 2}},
            "acceleration": {"x": {"mean": 0, "std": 1}, "y": {"mean": 0, "std": 1}},
        }
    },
    "attention_radius": {"PEDESTRIAN->PEDESTRIAN": 3.0},
    "robot_type": None,
}

NUSCENES = {
    "name": "nuscenes",
    "dt": 0.5,
    "node_types": ["VEHICLE", "PEDESTRIAN"],
    "standardization": {
        "PEDESTRIAN": {
            "position": {"x": {"mean": 0, "std": 1}, "y": {"mean": 0, "std": 1}},
            "velocity": {"x": {"mean": 0, "std": 2}, "y": {"mean": 0, "std": 2}},
            "acceleration": {"x": {"mean": 0, "std": 1}, "y": {"mean": 0, "std": 1}},
        },
        "VEHICLE": {
            "position": {"x": {"mean": 0, "std": 80}, "y": {"mean": 0, "std": 80}},
            "velocity": {"x": {"mean": 0, "std": 15}, "y": {"mean": 0, "std": 15},
                         "norm": {"mean": 0, "std": 15}},
            "acceleration": {"x": {"mean": 0, "std": 4}, "y": {"mean": 0, "std": 4},
                             "norm": {"mean": 0, "std": 4}},
            "heading": {"x": {"mean": 0, "std": 1}, "y": {"mean": 0, "std": 1},
                        "\u00b0": {"mean": 0, "std": math.pi}, "d\u00b0": {"mean": 0, "std": 1}},
        },
    },
    "attention_radius": {
        "PEDESTRIAN->PEDESTRIAN": 10.0,
        "PEDESTRIAN->VEHICLE": 20.0,
        "VEHICLE->PEDESTRIAN": 20.0,
        "VEHICLE->VEHICLE": 30.0,
    },
    "robot_type": "VEHICLE",
}

PRESETS = {"eth_ucy": ETH_UCY, "nuscenes": NUSCENES}


class EnvironmentError_(Exception):
    pass


def load_environment(spec):
    """`spec` is a preset name or the path of a JSON file with the same keys as the presets."""
    if spec in PRESETS:
        return PRESETS[spec]
    try:
        with open(spec) as f:
            env = json.load(f)
    except (OSError, ValueError) as e:
        raise EnvironmentError_(f"--env {spec}: not a preset ({', '.join(PRESETS)}) and not a readable JSON file: {e}")
    for key in ("dt", "node_types", "standardization", "attention_radius"):
        if key not in env:
            raise EnvironmentError_(f"environment file {spec}: missing key '{key}'")
    env.setdefault("name", spec)
    env.setdefault("robot_type", None)
    return env


def attention_radius(env, src, dst):
    key = f"{src}->{dst}"
    if key not in env["attention_radius"]:
        raise EnvironmentError_(f"environment {env['name']}: no attention radius for edge type {key}")
    return float(env["attention_radius"][key])


def standardization(env, node_type, state_layout):
    """Mean and std per state dim, in the model's state layout order."""
    table = env["standardization"].get(node_type)
    if table is None:
        raise EnvironmentError_(f"environment {env['name']}: no standardization for node type {node_type}")
    mean, std = [], []
    for quantity, axis in state_layout:
        try:
            entry = table[quantity][axis]
        except KeyError:
            raise EnvironmentError_(
                f"environment {env['name']}: no standardization for {node_type} {quantity}.{axis}")
        mean.append(float(entry["mean"]))
        std.append(float(entry["std"]))
    return mean, std
