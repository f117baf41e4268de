"""Builds the per-agent-type inference graphs a Trajectron++ config implies.

The graphs mirror MultimodalGenerativeCVAE in PREDICT mode (no dropout):
  encoder:          history LSTM, one edge LSTM per edge type (input: combined neighbours
                    concatenated with the node history, output scaled by the dynamic-edge
                    mask), edge-influence combine, robot-future bi-LSTM, map CNN, then
                    x = [edge influence, history, robot future, map] and p(z|x) logits.
  decoder_initial:  h0 = Linear([z, x]), a0 = Linear(x_st[last]).
  decoder_step:     GRUCell([z, x, a_prev(, robot row)], h) and the GMM heads.
  dynamics:         SingleIntegrator, Unicycle (with its learned heading initializer) or Linear
                    (the decoder output is the prediction itself).
"""
from .params import ConversionError

# The combine methods the original code runs at inference (with edge encoding). The others
# fail there (GOLDEN_FORMAT_CONFIG.md), so there is no reference for trajrt to match.
EDGE_STATE_COMBINE = {"sum": "Sum", "mean": "Mean"}
EDGE_INFLUENCE_COMBINE = {"attention": "Attention", "bi-rnn": "BiRnn"}
DYNAMICS = {"SingleIntegrator": "SingleIntegrator", "Unicycle": "Unicycle", "Linear": "Linear"}


def _no_reference(option, why):
    return ConversionError(f"{option}: the original Trajectron++ code cannot run it at inference ({why}), "
                           f"so there is no reference to match; trajrt refuses it")


def refuse_unrunnable(c):
    """The option values on which the original fails at inference (GOLDEN_FORMAT_CONFIG.md)."""
    if int(c["GMM_components"]) != 1:
        raise _no_reference(f"GMM_components = {c['GMM_components']}",
                            "GMM2D.mode() unpacks 5 dims from a 3-dim mus in the decoder loop")
    if not c["edge_encoding"]:
        return  # the edge options below are read only by the edge encoder
    influence, state = c["edge_influence_combine_method"], c["edge_state_combine_method"]
    if influence not in EDGE_INFLUENCE_COMBINE:
        raise _no_reference(f"edge_influence_combine_method '{influence}'",
                            "eie_output_dims is set only for bi-rnn and attention")
    if state == "max":
        raise _no_reference("edge_state_combine_method 'max'", "torch.stack of torch.max's (values, indices)")
    if state in ("pointnet", "attention"):
        raise _no_reference(f"edge_state_combine_method '{state}'", "encode_edge has no branch for it")
    if state not in EDGE_STATE_COMBINE:
        raise ConversionError(f"unknown edge_state_combine_method '{state}'")
    if c["dynamic_edges"] == "no":
        raise _no_reference("dynamic_edges 'no'", "neighbors_edge_value stays empty and is indexed by edge type")
    if influence == "attention" and int(c["enc_rnn_dim_edge"]) != int(c["enc_rnn_dim_edge_influence"]):
        raise _no_reference(f"edge_influence_combine_method 'attention' with enc_rnn_dim_edge = "
                            f"{c['enc_rnn_dim_edge']} != enc_rnn_dim_edge_influence = "
                            f"{c['enc_rnn_dim_edge_influence']}",
                            "AdditiveAttention is built for enc_rnn_dim_edge_influence inputs")


def state_layout(config_state):
    """config {'position': ['x','y'], ...} -> [('position','x'), ...] in config order."""
    return [(q, a) for q, axes in config_state.items() for a in axes]


class Graph:
    """A graph under construction: values, ops in execution order, inputs, outputs."""

    def __init__(self, name):
        self.name = name
        self.values = []  # dicts: name, shape, role, edge_type
        self.ops = []     # dicts: kind, name, inputs, outputs, params, attrs (type, dict)
        self.inputs = []
        self.outputs = []

    def _value(self, name, shape, role="Intermediate", edge_type=-1):
        self.values.append({"name": name, "shape": [int(s) for s in shape], "role": role,
                            "edge_type": edge_type})
        return len(self.values) - 1

    def input(self, name, shape, role, edge_type=-1):
        v = self._value(name, shape, role, edge_type)
        self.inputs.append(v)
        return v

    def op(self, kind, name, inputs, out_name, out_shape, params=(), attrs=None, role="Intermediate"):
        out = self._value(out_name, out_shape, role)
        self.ops.append({"kind": kind, "name": name, "inputs": list(inputs), "outputs": [out],
                         "params": list(params), "attrs": attrs})
        return out

    def shape(self, v):
        return self.values[v]["shape"]

    def mark_output(self, v, role=None):
        if role is not None:
            self.values[v]["role"] = role
        self.outputs.append(v)


class AgentBuilder:
    """Builds the AgentGraph of one node type from config, environment and parameters."""

    def __init__(self, config, env, node_type, store):
        self.c = config
        self.env = env
        self.t = node_type
        self.store = store
        self.state = state_layout(config["state"][node_type])
        self.pred_state = state_layout(config["pred_state"][node_type])
        self.D = len(self.state)
        self.P = len(self.pred_state)
        self.T = int(config["maximum_history_length"]) + 1
        self.K = int(config["N"]) * int(config["K"])
        self.M = int(config["GMM_components"])
        self.H = int(config["dec_rnn_dim"])
        self.robot = bool(config.get("incl_robot_node", False))
        self.uses_map = bool(config.get("use_map_encoding", False)) and node_type in config.get("map_encoder", {})

    # ---- parameter helpers ----------------------------------------------------------------
    def linear(self, g, module, x, out_name, out_features, bias=True, role="Intermediate", prefix=""):
        in_features = g.shape(x)[-1]
        params = [self.store.take(module, f"{prefix}weight", (out_features, in_features),
                                  f"Linear {in_features}->{out_features}")]
        if bias:
            params.append(self.store.take(module, f"{prefix}bias", (out_features,)))
        return g.op("Linear", module, [x], out_name, [out_features], params,
                    ("LinearAttrs", {"in_features": in_features, "out_features": out_features, "bias": bias}),
                    role)

    def lstm(self, g, module, inputs, out_name, hidden, bidirectional=False, start="FirstHistoryIndex",
             output="LastHidden", initial_state=False, prefix=""):
        in_size = g.shape(inputs[0])[-1]
        params = []
        for suffix in ([""] + (["_reverse"] if bidirectional else [])):
            params.append(self.store.take(module, f"{prefix}weight_ih_l0{suffix}", (4 * hidden, in_size),
                                          f"LSTM input {in_size}, hidden {hidden}"))
            params.append(self.store.take(module, f"{prefix}weight_hh_l0{suffix}", (4 * hidden, hidden)))
            params.append(self.store.take(module, f"{prefix}bias_ih_l0{suffix}", (4 * hidden,)))
            params.append(self.store.take(module, f"{prefix}bias_hh_l0{suffix}", (4 * hidden,)))
        dirs = 2 if bidirectional else 1
        out_dim = hidden * dirs * (2 if output == "FinalStates" else 1)
        return g.op("LSTM", module, inputs, out_name, [out_dim], params,
                    ("LstmAttrs", {"input_size": in_size, "hidden_size": hidden, "bidirectional": bidirectional,
                                   "start": start, "output": output, "initial_state": initial_state}))

    # ---- encoder ---------------------------------------------------------------------------
    def edge_types(self):
        """This type's outgoing edge types in environment order (Environment.get_edge_types)."""
        out = []
        for dst in self.env["node_types"]:
            name = f"{self.t}->{dst}"
            if dst not in self.c["state"]:
                continue
            radius = self.env["attention_radius"].get(name)
            if radius is None:
                raise ConversionError(f"environment {self.env['name']}: no attention radius for edge type {name}")
            out.append({"name": name, "src": self.t, "dst": dst, "attention_radius": float(radius),
                        "neighbor_state_dim": len(state_layout(self.c["state"][dst]))})
        return out

    def build_encoder(self, edge_types):
        c = self.c
        g = Graph(f"{self.t}/encoder")
        hist = g.input("node_history_st", [self.T, self.D], "NodeHistory")
        mask = None
        edge_inputs = []
        if c["edge_encoding"]:
            for i, e in enumerate(edge_types):
                edge_inputs.append(g.input(f"{e['name']}/neighbors_st", [self.T, e["neighbor_state_dim"]],
                                           "EdgeNeighbors", i))
            if c["dynamic_edges"] == "yes":
                mask = g.input("edge_mask", [1], "EdgeMask")
        robot_present = robot_future = None
        if self.robot:
            robot_dim = len(state_layout(c["state"][self.env["robot_type"]]))
            robot_present = g.input("robot_present_st", [robot_dim], "RobotPresent")
            robot_future = g.input("robot_future_st", [int(c["prediction_horizon"]), robot_dim], "RobotFuture")
        patch = None
        if self.uses_map:
            spec = c["map_encoder"][self.t]
            patch = g.input("map_patch", [spec["map_channels"], *self.patch_hw(spec)], "MapPatch")

        h_hist = self.lstm(g, f"{self.t}/node_history_encoder", [hist], "history_encoding",
                           int(c["enc_rnn_dim_history"]))

        parts = []
        if c["edge_encoding"]:
            encodings = []
            for i, e in enumerate(edge_types):
                joint = g.op("Concat", "", [edge_inputs[i], hist], f"{e['name']}/joint_history",
                             [self.T, e["neighbor_state_dim"] + self.D])
                enc = self.lstm(g, f"{e['name']}/edge_encoder", [joint], f"{e['name']}/encoding",
                                int(c["enc_rnn_dim_edge"]))
                if mask is not None:
                    enc = g.op("Scale", "", [enc, mask], f"{e['name']}/masked_encoding", g.shape(enc))
                encodings.append(enc)
            parts.append(self.edge_influence(g, encodings, h_hist))
        parts.append(h_hist)
        if self.robot:
            parts.append(self.robot_future_encoder(g, robot_present, robot_future))
        if self.uses_map:
            parts.append(self.map_encoder(g, patch))
        x_dim = sum(g.shape(p)[-1] for p in parts)
        x = g.op("Concat", "", parts, "x", [x_dim], role="Condition") if len(parts) > 1 else parts[0]
        g.values[x]["role"] = "Condition"
        g.mark_output(x)

        h = x
        if c.get("p_z_x_MLP_dims") is not None:
            h = self.linear(g, f"{self.t}/p_z_x", x, "p_z_x_hidden", int(c["p_z_x_MLP_dims"]))
            h = g.op("Relu", "", [h], "p_z_x_relu", g.shape(h))
        logits = self.linear(g, f"{self.t}/hx_to_z", h, "z_logits", self.K, role="LatentLogits")
        g.mark_output(logits)
        return g, x_dim

    def edge_influence(self, g, encodings, query):
        """encode_total_edge_influence over the (masked) per-edge-type encodings."""
        method = self.c["edge_influence_combine_method"]
        dim = g.shape(encodings[0])[-1]
        module = f"{self.t}/edge_influence_encoder"
        hidden = int(self.c["enc_rnn_dim_edge_influence"])
        if method == "bi-rnn":
            # nn.LSTM(batch_first) over the encodings stacked along time, in edge-type order, from a
            # zero state; the output is unpack_RNN_state((h_n, c_n)) = [h_fwd, h_bwd, c_fwd, c_bwd].
            seq = g.op("Stack", "", encodings, "edge_encodings", [len(encodings), dim])
            return self.lstm(g, module, [seq], "edge_influence", hidden, bidirectional=True, start="Zero",
                             output="FinalStates")
        # AdditiveAttention(encoder_hidden_state_dim=enc_rnn_dim_edge_influence, decoder_hidden_state_dim=
        # enc_rnn_dim_history): its internal size is int((influence + history) / 2).
        q = g.shape(query)[-1]
        internal = (hidden + q) // 2
        params = [self.store.take(module, "w1.weight", (internal, dim), "attention W1 over edge encodings"),
                  self.store.take(module, "w2.weight", (internal, q), "attention W2 over the history encoding"),
                  self.store.take(module, "v.weight", (1, internal))]
        return g.op("AdditiveAttention", module, [query] + encodings, "edge_influence", [dim], params,
                    ("AttentionAttrs", {"key_size": dim, "query_size": q, "hidden_size": internal}))

    def robot_future_encoder(self, g, present, future):
        hidden = int(self.c["enc_rnn_dim_future"])
        h0 = self.linear(g, "robot_future_encoder/initial_h", present, "robot_h0", hidden)
        c0 = self.linear(g, "robot_future_encoder/initial_c", present, "robot_c0", hidden)
        return self.lstm(g, "robot_future_encoder", [future, h0, c0], "robot_future_encoding", hidden,
                         bidirectional=True, start="Zero", output="FinalStates", initial_state=True)

    @staticmethod
    def patch_hw(spec):
        """CNN input [H, W] of the cropped map: GeometricMap keeps ps[1] + ps[3] rows (along the
        heading) and ps[0] + ps[2] columns (sideways) of the rotated crop."""
        ps = [int(p) for p in spec["patch_size"]]
        return [ps[1] + ps[3], ps[0] + ps[2]]

    def map_encoder(self, g, patch):
        spec = self.c["map_encoder"][self.t]
        module = f"{self.t}/map_encoder"
        cin, (hgt, wid) = int(spec["map_channels"]), self.patch_hw(spec)
        x = patch
        for i, (cout, k, s) in enumerate(zip(spec["hidden_channels"], spec["masks"], spec["strides"])):
            w = self.store.take(module, f"convs.{i}.weight", (cout, cin, k, k), f"Conv2d {cin}->{cout} k{k}")
            b = self.store.take(module, f"convs.{i}.bias", (cout,))
            hgt, wid = (hgt - k) // s + 1, (wid - k) // s + 1
            if hgt <= 0 or wid <= 0:
                raise ConversionError(f"map encoder conv {i}: output would be empty ({hgt}x{wid})")
            x = g.op("Conv2d", f"{module}/convs.{i}", [x], f"map_conv{i}", [cout, hgt, wid], [w, b],
                     ("Conv2dAttrs", {"in_channels": cin, "out_channels": cout, "kernel": [k, k],
                                      "stride": [s, s], "padding": [0, 0]}))
            x = g.op("LeakyRelu", "", [x], f"map_act{i}", [cout, hgt, wid],
                     attrs=("LeakyReluAttrs", {"negative_slope": 0.2}))
            cin = cout
        flat = g.op("Flatten", "", [x], "map_flat", [cin * hgt * wid])
        return self.linear(g, module, flat, "map_encoding", int(spec["output_size"]), prefix="fc.")

    # ---- decoder ---------------------------------------------------------------------------
    def build_decoder(self, x_dim):
        robot_dim = len(state_layout(self.c["state"][self.env["robot_type"]])) if self.robot else 0

        init = Graph(f"{self.t}/decoder_initial")
        z = init.input("z", [self.K], "LatentSample")
        x = init.input("x", [x_dim], "Condition")
        cur = init.input("node_state_st", [self.D], "NodeCurrentState")
        zx = init.op("Concat", "", [z, x], "zx", [self.K + x_dim])
        h0 = self.linear(init, f"{self.t}/decoder/initial_h", zx, "h0", self.H, role="DecoderHidden")
        # state_action is an nn.Sequential(Linear): its parameters are "0.weight" and "0.bias".
        a0 = self.linear(init, f"{self.t}/decoder/state_action", cur, "a0", self.P, role="DecoderAction",
                         prefix="0.")
        init.mark_output(h0)
        init.mark_output(a0)

        step = Graph(f"{self.t}/decoder_step")
        z = step.input("z", [self.K], "LatentSample")
        x = step.input("x", [x_dim], "Condition")
        a = step.input("a_prev", [self.P], "DecoderAction")
        h = step.input("h", [self.H], "DecoderHidden")
        parts = [z, x, a]
        if self.robot:
            parts.append(step.input("robot_step_st", [robot_dim], "RobotStep"))
        in_dim = sum(step.shape(p)[-1] for p in parts)
        inp = step.op("Concat", "", parts, "gru_input", [in_dim])
        module = f"{self.t}/decoder/rnn_cell"
        params = [self.store.take(module, "weight_ih", (3 * self.H, in_dim), f"GRUCell input {in_dim}"),
                  self.store.take(module, "weight_hh", (3 * self.H, self.H)),
                  self.store.take(module, "bias_ih", (3 * self.H,)),
                  self.store.take(module, "bias_hh", (3 * self.H,))]
        h_next = step.op("GRUCell", module, [inp, h], "h_next", [self.H], params,
                         ("GruCellAttrs", {"input_size": in_dim, "hidden_size": self.H}), role="DecoderHidden")
        d = f"{self.t}/decoder"
        log_pis = self.linear(step, f"{d}/proj_to_GMM_log_pis", h_next, "log_pis", self.M, role="GmmLogPis")
        mus = self.linear(step, f"{d}/proj_to_GMM_mus", h_next, "mus", self.M * self.P, role="GmmMus")
        log_sigmas = self.linear(step, f"{d}/proj_to_GMM_log_sigmas", h_next, "log_sigmas", self.M * self.P,
                                 role="GmmLogSigmas")
        corr_pre = self.linear(step, f"{d}/proj_to_GMM_corrs", h_next, "corrs_pre", self.M)
        corrs = step.op("Tanh", "", [corr_pre], "corrs", [self.M], role="GmmCorrs")
        for v in (h_next, log_pis, mus, log_sigmas, corrs):
            step.mark_output(v)
        return init, step

    # ---- dynamics --------------------------------------------------------------------------
    def build_dynamics(self, x_dim):
        cfg = self.c["dynamic"][self.t]
        name = cfg["name"]
        if name not in DYNAMICS:
            raise ConversionError(f"dynamics '{name}' for {self.t} is not supported (supported: {', '.join(DYNAMICS)})")
        if self.P != 2:
            raise ConversionError(f"{self.t}: pred_state has {self.P} dims; the dynamics need 2")
        dyn = {"kind": name, "distribution": bool(cfg.get("distribution", False)),
               "limits": [(k, float(v)) for k, v in (cfg.get("limits") or {}).items()], "initializer": None}
        if name == "Unicycle":
            g = Graph(f"{self.t}/unicycle_initializer")
            x = g.input("x", [x_dim], "Condition")
            phi = g.input("velocity_heading", [1], "VelocityHeading")
            cat = g.op("Concat", "", [x, phi], "initializer_input", [x_dim + 1])
            lin = self.linear(g, f"{self.t}/unicycle_initializer", cat, "heading_correction_pre", 1)
            out = g.op("Tanh", "", [lin], "heading_correction", [1], role="HeadingCorrection")
            g.mark_output(out)
            dyn["initializer"] = g
        return dyn

    def build(self):
        for needed in ("state", "pred_state", "dynamic"):
            if self.t not in self.c[needed]:
                raise ConversionError(f"config has no '{needed}' entry for {self.t}")
        edge_types = self.edge_types() if self.c["edge_encoding"] else []
        encoder, x_dim = self.build_encoder(edge_types)
        dec_init, dec_step = self.build_decoder(x_dim)
        dynamics = self.build_dynamics(x_dim)
        map_spec = self.c["map_encoder"][self.t] if self.uses_map else None
        return {"node_type": self.t, "state": self.state, "pred_state": self.pred_state,
                "edge_types": edge_types, "encoder": encoder, "decoder_initial": dec_init,
                "decoder_step": dec_step, "dynamics": dynamics, "map_encoder": map_spec}
