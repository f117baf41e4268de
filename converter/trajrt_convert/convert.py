"""Conversion pipeline: read config + environment + checkpoint, check, build graphs, write."""
import hashlib
import json
import math
import os
import struct

from . import CONVERTER_VERSION
from .checkpoint import CheckpointError, load_registrar
from .environments import EnvironmentError_, load_environment, standardization
from .graph_builder import AgentBuilder, refuse_unrunnable, state_layout
from .params import ConversionError, ParamStore
from .writer import write_model

__all__ = ["convert", "ConversionError"]

REQUIRED_CONFIG_KEYS = ("state", "pred_state", "dynamic", "prediction_horizon", "maximum_history_length",
                        "minimum_history_length", "N", "K", "GMM_components", "dec_rnn_dim",
                        "enc_rnn_dim_history", "enc_rnn_dim_edge", "enc_rnn_dim_edge_influence",
                        "enc_rnn_dim_future", "edge_encoding", "edge_state_combine_method",
                        "edge_influence_combine_method", "dynamic_edges", "edge_addition_filter",
                        "edge_removal_filter", "incl_robot_node", "use_map_encoding")


# K^N joint latent modes at most (the loader's limit, graph/src/validate_model.cpp).
MAX_JOINT_MODES = 1024


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


# How the model file records the combine methods. Only some of them run (see _refuse_unrunnable).
STATE_COMBINE_ENUM = {"sum": "Sum", "mean": "Mean", "max": "Max"}
INFLUENCE_COMBINE_ENUM = {"attention": "Attention", "sum": "Sum", "mean": "Mean", "max": "Max", "bi-rnn": "BiRnn"}


def _check_config(c):
    missing = [k for k in REQUIRED_CONFIG_KEYS if k not in c]
    if missing:
        raise ConversionError(f"config.json lacks {', '.join(missing)}")
    if c["dynamic_edges"] not in ("yes", "no"):
        raise ConversionError(f"dynamic_edges '{c['dynamic_edges']}' is not 'yes' or 'no'")
    if c["edge_influence_combine_method"] not in INFLUENCE_COMBINE_ENUM:
        raise ConversionError(f"unknown edge_influence_combine_method '{c['edge_influence_combine_method']}'")
    refuse_unrunnable(c)
    if c["edge_state_combine_method"] not in STATE_COMBINE_ENUM:
        raise ConversionError(f"edge_state_combine_method '{c['edge_state_combine_method']}' has no value in "
                              f"the trajrt model file (one of: {', '.join(STATE_COMBINE_ENUM)})")
    if int(c["N"]) < 1 or int(c["K"]) < 1:
        raise ConversionError(f"N = {c['N']}, K = {c['K']}: the latent needs N >= 1 and K >= 1")
    if int(c["K"]) ** int(c["N"]) > MAX_JOINT_MODES:
        raise ConversionError(f"K^N = {c['K']}^{c['N']} joint latent modes: trajrt decodes at most {MAX_JOINT_MODES}")


def _override_attention_radii(env, overrides):
    """What the original's train.py and evaluate.py do with config["override_attention_radius"]
    before building the scene graphs: each "SRC DST RADIUS" entry sets
    env.attention_radius[(SRC, DST)] = float(RADIUS). Returns a copy of env with them applied."""
    if not overrides:
        return env
    if not isinstance(overrides, list):
        raise ConversionError(f"override_attention_radius must be a list of \"SRC DST RADIUS\" strings, "
                              f"found {overrides!r}")
    radii = dict(env["attention_radius"])
    for entry in overrides:
        parts = entry.split(" ") if isinstance(entry, str) else []
        if len(parts) != 3:
            raise ConversionError(f"override_attention_radius entry {entry!r} is not \"SRC DST RADIUS\"")
        src, dst, radius = parts
        for t in (src, dst):
            if t not in env["node_types"]:
                raise ConversionError(f"override_attention_radius entry {entry!r}: environment {env['name']} "
                                      f"has no node type {t}")
        try:
            value = float(radius)
        except ValueError:
            raise ConversionError(f"override_attention_radius entry {entry!r}: radius is not a number")
        if not math.isfinite(value) or value <= 0:
            raise ConversionError(f"override_attention_radius entry {entry!r}: radius must be finite and > 0")
        radii[f"{src}->{dst}"] = value
    return dict(env, attention_radius=radii)


def _hyperparameters(c):
    return {
        "prediction_horizon": int(c["prediction_horizon"]),
        "minimum_history_length": int(c["minimum_history_length"]),
        "maximum_history_length": int(c["maximum_history_length"]),
        "latent_n": int(c["N"]), "latent_k": int(c["K"]),
        "gmm_components": int(c["GMM_components"]),
        "dec_rnn_dim": int(c["dec_rnn_dim"]),
        "enc_rnn_dim_history": int(c["enc_rnn_dim_history"]),
        "enc_rnn_dim_edge": int(c["enc_rnn_dim_edge"]),
        "enc_rnn_dim_edge_influence": int(c["enc_rnn_dim_edge_influence"]),
        "enc_rnn_dim_future": int(c["enc_rnn_dim_future"]),
        "p_z_x_mlp_dims": int(c["p_z_x_MLP_dims"]) if c.get("p_z_x_MLP_dims") is not None else 0,
        "edge_encoding": bool(c["edge_encoding"]),
        "edge_state_combine": STATE_COMBINE_ENUM[c["edge_state_combine_method"]],
        "edge_influence_combine": INFLUENCE_COMBINE_ENUM[c["edge_influence_combine_method"]],
        "dynamic_edges": c["dynamic_edges"] == "yes",
        "edge_addition_filter": [float(v) for v in c["edge_addition_filter"]],
        "edge_removal_filter": [float(v) for v in c["edge_removal_filter"]],
        "edge_connection_threshold": 0.01,
        "incl_robot_node": bool(c["incl_robot_node"]),
        "use_map_encoding": bool(c["use_map_encoding"]),
        "offline_scene_graph": c.get("offline_scene_graph", "yes") == "yes",
        "log_p_yt_xz_max": float(c.get("log_p_yt_xz_max", 6)),
    }


def write_dump(path, tensors):
    """TRJDUMP1: u32 count, then per tensor u32 name_len, name, u32 ndim, i32 dims, u64 nbytes, fp32 data."""
    with open(path, "wb") as f:
        f.write(b"TRJDUMP1")
        f.write(struct.pack("<I", len(tensors)))
        for name, (arr, _) in tensors.items():
            raw = name.encode()
            data = arr.astype("<f4", copy=False).tobytes()
            f.write(struct.pack("<I", len(raw)) + raw)
            f.write(struct.pack("<I", arr.ndim) + struct.pack(f"<{arr.ndim}i", *arr.shape))
            f.write(struct.pack("<Q", len(data)) + data)


def convert(ckpt_path, config_path, env_spec, out_path, seed=None, dump_path=None):
    try:
        with open(config_path) as f:
            config = json.load(f)
    except (OSError, ValueError) as e:
        raise ConversionError(f"cannot read config {config_path}: {e}")
    _check_config(config)
    try:
        env = load_environment(env_spec)
    except EnvironmentError_ as e:
        raise ConversionError(str(e))
    env = _override_attention_radii(env, config.get("override_attention_radius"))

    if ckpt_path is None:
        store = ParamStore(None, seed=seed)
    else:
        try:
            checkpoint, _ = load_registrar(ckpt_path)
        except CheckpointError as e:
            raise ConversionError(str(e))
        store = ParamStore(checkpoint)

    # Predicted agent types: the pred_state entries, in environment order.
    for t in config["pred_state"]:
        if t not in env["node_types"]:
            raise ConversionError(f"config predicts {t}, which environment {env['name']} does not have")
    if config["incl_robot_node"] and not env.get("robot_type"):
        raise ConversionError(f"config has incl_robot_node but environment {env['name']} names no robot_type")
    agents = []
    for t in env["node_types"]:
        if t in config["pred_state"]:
            agents.append(AgentBuilder(config, env, t, store).build())

    node_types = []
    try:
        for t in env["node_types"]:
            if t not in config["state"]:
                continue
            layout = state_layout(config["state"][t])
            mean, std = standardization(env, t, layout)
            node_types.append({"name": t, "state": layout, "mean": mean, "std": std})
    except EnvironmentError_ as e:
        raise ConversionError(str(e))

    tensors = store.all_tensors()
    provenance = {
        "checkpoint_file": os.path.basename(ckpt_path) if ckpt_path else "",
        "checkpoint_sha256": _sha256(ckpt_path) if ckpt_path else "",
        "config_file": os.path.basename(config_path),
        "config_sha256": _sha256(config_path),
        "converter_version": CONVERTER_VERSION,
        "random_init_seed": int(seed) if seed is not None else -1,
    }
    robot_state = state_layout(config["state"][env["robot_type"]]) if config["incl_robot_node"] else []
    size = write_model(out_path, provenance=provenance, env=env, node_types=node_types,
                       hyperparameters=_hyperparameters(config), robot_state=robot_state, agents=agents,
                       tensors=tensors)
    if dump_path:
        write_dump(dump_path, tensors)
    n_inf = sum(a.size for a, training in tensors.values() if not training)
    return {"bytes": size, "agents": [a["node_type"] for a in agents], "inference_params": n_inf,
            "total_params": sum(a.size for a, _ in tensors.values())}
