"""Tensor files shared by `trajrt bench --dump-inputs`, bench/ort_bench.js and bench/side_by_side.py.

Format "trajrt-bench-inputs-1": one line of JSON (a header whose "tensors" list gives each tensor's
name, dtype (float32 or int64), shape and byte offset into the data), "\\n", then the raw
little-endian tensors.
"""
import glob
import json
import os

import numpy as np

FORMAT = "trajrt-bench-inputs-1"
_DTYPES = {"float32": "<f4", "int64": "<i8"}


def read_tensors(path):
    """(header dict, OrderedDict-like dict name -> ndarray)."""
    with open(path, "rb") as f:
        raw = f.read()
    nl = raw.index(b"\n")
    header = json.loads(raw[:nl])
    if header.get("format") != FORMAT:
        raise ValueError(f"{path}: format {header.get('format')!r}, expected {FORMAT}")
    data = memoryview(raw)[nl + 1:]
    out = {}
    for t in header["tensors"]:
        dt = np.dtype(_DTYPES[t["dtype"]])
        n = int(np.prod(t["shape"])) if t["shape"] else 1
        out[t["name"]] = np.frombuffer(data, dtype=dt, count=n, offset=t["offset"]).reshape(t["shape"]).copy()
    return header, out


def write_tensors(path, tensors, **header_fields):
    header = {"format": FORMAT}
    header.update(header_fields)
    entries, blobs, offset = [], [], 0
    for name, a in tensors.items():
        a = np.asarray(a)
        dtype = "int64" if a.dtype.kind in "iu" else "float32"
        b = np.ascontiguousarray(a, dtype=_DTYPES[dtype]).tobytes()
        entries.append({"name": name, "dtype": dtype, "shape": list(a.shape), "offset": offset, "bytes": len(b)})
        blobs.append(b)
        offset += len(b)
    header["tensors"] = entries
    with open(path, "wb") as f:
        f.write(json.dumps(header).encode() + b"\n")
        for b in blobs:
            f.write(b)


def golden_inputs(golden_path, edge_type="PEDESTRIAN->PEDESTRIAN"):
    """The export's inputs for every case of a pedestrian golden file, and the expected outputs.
    Returns (inputs dict name -> ndarray, expected dict with pz [N,K], ml [N,1,PH,2], modes [N,K,PH,2])."""
    with open(golden_path) as f:
        g = json.load(f)
    nodes = {n["id"]: n for n in g["scene"]["nodes"]}
    cases = g["cases"]

    def rows(v):
        return np.array([[np.nan if x is None else x for x in r] for r in v], dtype=np.float32)

    hist = np.stack([rows(c["x_st"]) for c in cases])
    nbrs, mask = [], []
    for c in cases:
        e = c["neighbors"][edge_type]
        s = np.array(e["states_st"], dtype=np.float32).reshape(-1, *hist.shape[1:])
        nbrs.append(s.sum(axis=0) if len(s) else np.zeros(hist.shape[1:], np.float32))
        mask.append([min(1.0, float(np.sum(e["edge_scaling"])))])
    cur = []
    for c in cases:
        n = nodes[c["node_id"]]
        cur.append(n["states"][c["t"] - n["first_timestep"]][:2])
    inputs = {"node_history_st": hist, f"{edge_type}/neighbors_st": np.stack(nbrs),
              "edge_mask": np.array(mask, np.float32),
              "first_history_index": np.array([c["first_history_index"] for c in cases], np.int64),
              "current_position": np.array(cur, np.float32)}
    expected = {"pz": np.array([c["pz"] for c in cases], np.float32),
                "ml": np.array([c["ml"] for c in cases], np.float32)[:, None],
                "modes": np.array([c["modes"] for c in cases], np.float32)}
    return inputs, expected


def model_files(shared_dir, model):
    """(checkpoint, config.json, golden files) of a released model under shared_dir."""
    d = os.path.join(shared_dir, "trajectron", "models", model)
    ckpts = sorted(glob.glob(os.path.join(d, "model_registrar-*.pt")))
    goldens = sorted(glob.glob(os.path.join(shared_dir, "trajectron", "goldens", model, "*.json")))
    return (ckpts[-1] if ckpts else None), os.path.join(d, "config.json"), goldens
