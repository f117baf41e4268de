#!/usr/bin/env python3
"""make_seeds.py OUT_DIR SHARED_DIR MODELS_DIR: the fuzz seed corpora, built at run time
(nothing large is committed):

  OUT/model_load/   the converted eth_vel, int_ee_me and robot models (pedestrian, map,
                    robot future) and the first 4 KiB of eth_vel (a truncated file)
  OUT/model_mutate/ edit programs for fuzz_model_mutate.cpp: each model unedited, and
                    one record per edit kind on each model (deterministic bytes)
  OUT/eth_ucy/      the first 60 lines of each raw ETH/UCY test file + fuzz/seeds/eth_ucy
  OUT/json_scene/   tests/data/eth_t137_scene.json + fuzz/seeds/json
  OUT/online_step/  frame streams in fuzz_online_step.cpp's encoding: the first 30 steps
                    of the ETH test scene (window and incremental, positions only and
                    full rows) and a synthetic vehicle + pedestrian stream for int_ee
  OUT/json_maps/    small map data files for the JSON seeds' data_file
  OUT/trajectron_pickle/  Trajectron++'s processed environments (../shared/trajectron/
                    processed/*_test.pkl) cut to their first 4 nodes of at most 10 rows
                    per scene and pickled again with the same globals (read with
                    stand-in classes: no dill or Trajectron++ needed), and the first
                    4 KiB of eth_test.pkl as it is
"""
import glob
import os
import shutil
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
out, shared, models = sys.argv[1], sys.argv[2], sys.argv[3]


def mk(name):
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    return d


d = mk("model_load")
for m in ("eth_vel", "int_ee_me", "robot"):
    shutil.copyfile(os.path.join(models, m + ".trajrt"), os.path.join(d, m + ".trajrt"))
with open(os.path.join(models, "eth_vel.trajrt"), "rb") as f:
    head = f.read(4096)
with open(os.path.join(d, "eth_vel_head4k"), "wb") as f:
    f.write(head)

d = mk("model_mutate")
for model in range(4):  # fuzz_model_mutate's models: eth_vel, int_ee_me, robot, ped_n2k5
    with open(os.path.join(d, "model%d_unedited" % model), "wb") as f:
        f.write(bytes([model]))
    for kind in range(7):  # its edit kinds
        record = bytes([kind, 0, 3 + kind, kind, 1, 200 + kind])
        with open(os.path.join(d, "model%d_kind%d" % (model, kind)), "wb") as f:
            f.write(bytes([model]) + record)

d = mk("eth_ucy")
for path in sorted(glob.glob(os.path.join(shared, "trajectron/raw/*/test/*.txt"))):
    with open(path) as f:
        lines = f.readlines()[:60]
    with open(os.path.join(d, os.path.basename(path)), "w") as f:
        f.writelines(lines)
for path in glob.glob(os.path.join(here, "seeds/eth_ucy/*")):
    shutil.copy(path, d)

d = mk("json_scene")
shutil.copy(os.path.join(here, "../tests/data/eth_t137_scene.json"), d)
for path in glob.glob(os.path.join(here, "seeds/json/*.json")):
    shutil.copy(path, d)
d = mk("json_maps")
with open(os.path.join(d, "map3x64x64.bin"), "wb") as f:
    f.write(bytes((i * 37) & 0xFF for i in range(3 * 64 * 64)))


def i16(v):
    return struct.pack("<h", max(-32768, min(32767, int(round(v)))))


def stream(config, frames, full=False, state_dim=6):
    """frames: list of [(id, type_bits, x, y, heading)], one list per step."""
    b = bytearray([config])
    for k, agents in enumerate(frames):
        b += bytes([(8 if k % 7 == 6 else 0) | (16 if k % 14 == 13 else 0), len(agents)])
        for aid, tbits, x, y, h in agents:
            b += bytes([aid % 24, tbits | (4 if full else 0)])
            b += i16(x * 100) + i16(y * 100) + i16(h * 1000)
            if full:
                b += b"".join(i16(0) for _ in range(state_dim))
    return bytes(b)


rows = {}
with open(os.path.join(shared, "trajectron/raw/eth/test/biwi_eth.txt")) as f:
    for line in f:
        p = line.split()
        if len(p) == 4:
            rows.setdefault(int(float(p[0])) // 10, []).append((int(float(p[1])), float(p[2]), float(p[3])))
steps = sorted(rows)[:30]
ids = {}
frames = []
for s in steps:
    fr = []
    for tid, x, y in rows[s][:11]:
        ids.setdefault(tid, len(ids))
        fr.append((ids[tid], 0, x - 5.0, y - 5.0, 0.0))
    frames.append(fr)
d = mk("online_step")
with open(os.path.join(d, "eth_window"), "wb") as f:
    f.write(stream(0, frames))
with open(os.path.join(d, "eth_incremental"), "wb") as f:
    f.write(stream(2, frames))
with open(os.path.join(d, "eth_window_full_rows"), "wb") as f:
    f.write(stream(0, frames, full=True))
veh = [[(0, 2, 2.0 * k, 0.0, 0.0), (1, 2, 10.0 - 1.5 * k, 3.0, 3.14), (2, 1, 1.0, 0.2 * k, 1.57)]
       for k in range(14)]
with open(os.path.join(d, "int_ee_window"), "wb") as f:
    f.write(stream(1, veh))
with open(os.path.join(d, "int_ee_incremental"), "wb") as f:
    f.write(stream(3, veh))


def trajectron_pickle_seeds(d):
    """Reads each environment with stand-ins registered under Trajectron++'s module
    names, cuts it down, and pickles it again: the stand-ins pickle as those globals."""
    import collections
    import pickle
    import types
    import numpy as np

    package = sys.modules.setdefault("environment", types.ModuleType("environment"))
    package.__path__ = []  # a package, so "environment.node" imports
    classes = {}
    for module, name, base in [("environment.environment", "Environment", object),
                               ("environment.scene", "Scene", object), ("environment.node", "Node", object),
                               ("environment.node_type", "NodeType", object),
                               ("environment.node_type", "NodeTypeEnum", list),
                               ("environment.data_structures", "DoubleHeaderNumpyArray", object)]:
        mod = sys.modules.setdefault(module, types.ModuleType(module))
        cls = type(name, (base,), {"__module__": module, "__qualname__": name})
        setattr(mod, name, cls)
        classes[(module, name)] = cls

    def create_array(f, args, state, npdict=None):
        a = f(*args)
        a.__setstate__(state)
        return a

    allowed = dict(classes)
    allowed.update({("collections", "OrderedDict"): collections.OrderedDict,
                    ("dill._dill", "_create_array"): create_array,
                    ("numpy.core.multiarray", "_reconstruct"): np.core.multiarray._reconstruct,
                    ("numpy", "ndarray"): np.ndarray, ("numpy", "dtype"): np.dtype,
                    ("numpy.core.multiarray", "scalar"): np.core.multiarray.scalar})

    class Restricted(pickle.Unpickler):
        def find_class(self, module, name):
            return allowed[(module, name)]

    for path in sorted(glob.glob(os.path.join(shared, "trajectron/processed/*.pkl"))):
        with open(path, "rb") as f:
            env = Restricted(f).load()
        for scene in env.scenes:
            scene.nodes = scene.nodes[:4]
            for node in scene.nodes:
                node.data.data = np.asfortranarray(node.data.data[:10])
        with open(os.path.join(d, os.path.basename(path)), "wb") as f:
            pickle.dump(env, f, protocol=4)
    with open(os.path.join(shared, "trajectron/processed/eth_test.pkl"), "rb") as f:
        head = f.read(4096)
    with open(os.path.join(d, "eth_test_head4k.pkl"), "wb") as f:
        f.write(head)


trajectron_pickle_seeds(mk("trajectron_pickle"))
print("make_seeds: corpora in", out)
