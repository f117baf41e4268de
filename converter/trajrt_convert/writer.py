"""Serializes a converted model into the FlatBuffers format of schema/trajrt.fbs.

Buffers are written with 64-byte alignment and the file is finished with a minimum
alignment of 64, so every weight's first byte is 64-byte aligned in the file (the
runtime uses weights in place from an mmap).
"""
import flatbuffers
import numpy as np

from . import SCHEMA_VERSION, FILE_IDENTIFIER
from .fb_codegen import module

BUFFER_ALIGNMENT = 64


def _camel(field):
    return "".join(p[:1].upper() + p[1:] for p in field.split("_"))


class _Writer:
    def __init__(self):
        self.b = flatbuffers.Builder(1 << 20)

    # -- generic helpers ---------------------------------------------------------------
    def table(self, name, fields):
        """fields: list of (field, kind, value); strings/vectors/tables must be pre-built offsets."""
        mod = module(name)
        getattr(mod, f"{name}Start")(self.b)
        for field, value in fields:
            if value is None:
                continue
            getattr(mod, f"{name}Add{_camel(field)}")(self.b, value)
        return getattr(mod, f"{name}End")(self.b)

    def string(self, s):
        return None if s is None else self.b.CreateString(s)

    def offsets(self, offs):
        self.b.StartVector(4, len(offs), 4)
        for o in reversed(offs):
            self.b.PrependUOffsetTRelative(o)
        return self.b.EndVector()

    def ints(self, values, elem="int32"):
        arr = np.asarray(values, dtype={"int32": "<i4", "uint32": "<u4", "float32": "<f4"}[elem])
        return self.b.CreateNumpyVector(arr)

    def aligned_bytes(self, data):
        n = len(data)
        self.b.StartVector(1, n, BUFFER_ALIGNMENT)
        self.b.head = self.b.head - n
        self.b.Bytes[self.b.head:self.b.head + n] = data
        return self.b.EndVector()

    def enum(self, enum_name, member):
        return getattr(getattr(module(enum_name), enum_name), member)

    # -- schema pieces ------------------------------------------------------------------
    def state_dims(self, layout):
        return self.offsets([self.table("StateDim", [("quantity", self.string(q)), ("axis", self.string(a))])
                             for q, a in layout])

    def graph(self, g, tensor_index):
        values = []
        for v in g.values:
            values.append(self.table("Value", [
                ("name", self.string(v["name"])), ("shape", self.ints(v["shape"])),
                ("role", self.enum("ValueRole", v["role"])), ("edge_type", v["edge_type"])]))
        ops = []
        for op in g.ops:
            attrs_type, attrs = None, None
            if op["attrs"] is not None:
                attrs_type, fields = op["attrs"]
                built = []
                for k, val in fields.items():
                    if isinstance(val, list):
                        val = self.ints(val)
                    elif k in ("start",):
                        val = self.enum("LstmStart", val)
                    elif k in ("output",):
                        val = self.enum("LstmOutput", val)
                    built.append((k, val))
                attrs = self.table(attrs_type, built)
            ops.append(self.table("Op", [
                ("kind", self.enum("OpKind", op["kind"])), ("name", self.string(op["name"])),
                ("inputs", self.ints(op["inputs"])), ("outputs", self.ints(op["outputs"])),
                ("params", self.ints([tensor_index[p] for p in op["params"]], "uint32")),
                ("attrs_type", self.enum("OpAttrs", attrs_type) if attrs_type else None),
                ("attrs", attrs)]))
        return self.table("Graph", [
            ("name", self.string(g.name)), ("values", self.offsets(values)), ("ops", self.offsets(ops)),
            ("inputs", self.ints(g.inputs)), ("outputs", self.ints(g.outputs))])

    def agent(self, a, tensor_index):
        edge_types = self.offsets([self.table("EdgeType", [
            ("name", self.string(e["name"])), ("src", self.string(e["src"])), ("dst", self.string(e["dst"])),
            ("attention_radius", e["attention_radius"]), ("neighbor_state_dim", e["neighbor_state_dim"])])
            for e in a["edge_types"]])
        d = a["dynamics"]
        limits = self.offsets([self.table("DynamicsLimit", [("name", self.string(k)), ("value", v)])
                               for k, v in d["limits"]])
        init = self.graph(d["initializer"], tensor_index) if d["initializer"] is not None else None
        dynamics = self.table("Dynamics", [("kind", self.enum("DynamicsKind", d["kind"])),
                                           ("distribution", d["distribution"]), ("limits", limits),
                                           ("initializer", init)])
        map_spec = None
        if a["map_encoder"] is not None:
            m = a["map_encoder"]
            map_spec = self.table("MapEncoderSpec", [
                ("map_channels", int(m["map_channels"])), ("hidden_channels", self.ints(m["hidden_channels"])),
                ("kernel_sizes", self.ints(m["masks"])), ("strides", self.ints(m["strides"])),
                ("patch_size", self.ints(m["patch_size"])), ("heading_state_index", int(m["heading_state_index"])),
                ("output_size", int(m["output_size"])), ("dropout", float(m.get("dropout", 0.0)))])
        encoder = self.graph(a["encoder"], tensor_index)
        dec_init = self.graph(a["decoder_initial"], tensor_index)
        dec_step = self.graph(a["decoder_step"], tensor_index)
        return self.table("AgentGraph", [
            ("node_type", self.string(a["node_type"])), ("state", self.state_dims(a["state"])),
            ("pred_state", self.state_dims(a["pred_state"])), ("edge_types", edge_types),
            ("encoder", encoder), ("decoder_initial", dec_init), ("decoder_step", dec_step),
            ("dynamics", dynamics), ("map_encoder", map_spec)])

    def environment(self, env, node_types):
        nts = []
        for nt in node_types:
            nts.append(self.table("NodeType", [
                ("name", self.string(nt["name"])), ("state", self.state_dims(nt["state"])),
                ("standardization_mean", self.ints(nt["mean"], "float32")),
                ("standardization_std", self.ints(nt["std"], "float32"))]))
        radii = [self.table("AttentionRadius", [("src", self.string(k.split("->")[0])),
                                                ("dst", self.string(k.split("->")[1])), ("radius", float(v))])
                 for k, v in env["attention_radius"].items()]
        return self.table("Environment", [
            ("name", self.string(env["name"])), ("dt", float(env["dt"])), ("node_types", self.offsets(nts)),
            ("attention_radii", self.offsets(radii)), ("robot_type", self.string(env.get("robot_type")))])

    def hyperparameters(self, h):
        fields = []
        for k, v in h.items():
            if k in ("edge_addition_filter", "edge_removal_filter"):
                v = self.ints(v, "float32")
            elif k == "edge_state_combine":
                v = self.enum("EdgeStateCombine", v)
            elif k == "edge_influence_combine":
                v = self.enum("EdgeInfluenceCombine", v)
            fields.append((k, v))
        return self.table("Hyperparameters", fields)


def write_model(path, *, provenance, env, node_types, hyperparameters, robot_state, agents, tensors):
    """tensors: OrderedDict name -> (float32 ndarray, training_only)."""
    w = _Writer()
    names = list(tensors)
    tensor_index = {n: i for i, n in enumerate(names)}
    # Buffer 0 is the empty sentinel, as in TFLite: tensor i uses buffer i + 1.
    buffers = [w.table("Buffer", [])]
    for n in names:
        arr = np.ascontiguousarray(tensors[n][0], dtype="<f4")
        buffers.append(w.table("Buffer", [("data", w.aligned_bytes(arr.tobytes()))]))
    tensor_offs = [w.table("Tensor", [
        ("name", w.string(n)), ("shape", w.ints(list(tensors[n][0].shape))),
        ("buffer", i + 1), ("training_only", bool(tensors[n][1]))]) for i, n in enumerate(names)]
    agent_offs = [w.agent(a, tensor_index) for a in agents]
    prov = w.table("Provenance", [(k, w.string(v) if isinstance(v, str) else v) for k, v in provenance.items()])
    env_off = w.environment(env, node_types)
    hyper = w.hyperparameters(hyperparameters)
    robot = w.state_dims(robot_state) if robot_state else None
    root = w.table("Model", [
        ("schema_version", SCHEMA_VERSION), ("provenance", prov), ("environment", env_off),
        ("hyperparameters", hyper), ("robot_state", robot), ("agents", w.offsets(agent_offs)),
        ("tensors", w.offsets(tensor_offs)), ("buffers", w.offsets(buffers))])
    w.b.minalign = max(w.b.minalign, BUFFER_ALIGNMENT)
    w.b.Finish(root, file_identifier=FILE_IDENTIFIER)
    data = bytes(w.b.Output())
    with open(path, "wb") as f:
        f.write(data)
    return len(data)
