"""ONNX export of the pedestrian (single-integrator) models: the computation trajrt runs,
batched over N agents, as a torch module traced by torch.onnx.export.

Inputs (N is a dynamic axis):
  node_history_st      [N, T, D] float32, front-padded (rows < first_history_index are NaN or anything)
  <edge>/neighbors_st  [N, T, D_nbr] per edge type, the neighbours already combined (SceneInputs)
  edge_mask            [N, 1] (models with dynamic edges)
  first_history_index  [N] int64
  current_position     [N, 2] world metres
  z_uniform            [N, S]        (samples) uniform [0, 1) for the categorical draw of z
  eps_action           [N, S, PH, 2] (samples) standard normal, the action fed back each step
  eps_output           [N, S, PH, 2] (samples) standard normal, the returned draw (second, independent)
Outputs: pz [N, K], positions [N, R, PH, 2], mus [N, R, PH, 2], log_sigmas [N, R, PH, 2], corrs [N, R, PH]
with R = K (modes), 1 (ml) or S (samples).

Variants:
  plain    the graph as the original writes it: per row (agent x z) h0 = Linear([z, x]),
           GRUCell over [z, x, a] each step, four GMM heads.
  hoisted  W_ih [z; x] and W_h0 [z; x] once per row outside the step loop (one-hot z as a gather of
           W_z columns, W_x x once per agent shared by its rows), one matmul for the GMM heads, only
           W_ih_a a and W_hh h per step.
  gathered hoisted the way trajrt hoists: z enters as a Gather of rows of a [K, .] table that
           already holds the z columns of W_h0 / W_ih plus every bias that is a plain sum (b_h0;
           b_ih and the r, u parts of b_hh), W_x x once per agent without bias, per step only W_ih_a a
           and W_hh h (+ the n-gate part of b_hh, which r multiplies), r and u as one sigmoid over
           2H, and all GMM head linears as one MatMul.
All use native ONNX LSTM ops (with sequence_lens) for the encoder LSTMs: the front-padded histories
are shifted to start at row 0 first, which is what run_lstm_on_variable_length_seqs does.
"""
import json

import numpy as np

from .checkpoint import CheckpointError, load_registrar
from .environments import EnvironmentError_, load_environment
from .graph_builder import refuse_unrunnable, state_layout
from .params import ConversionError

VARIANTS = ("plain", "hoisted", "gathered")
OUTPUTS = ("modes", "ml", "samples")
OPSET = 14


def _torch():
    import torch
    return torch


class ModelSpec:
    """What the export needs from config + environment + checkpoint, checked."""

    def __init__(self, ckpt_path, config_path, env_spec):
        try:
            with open(config_path) as f:
                self.config = c = json.load(f)
        except (OSError, ValueError) as e:
            raise ConversionError(f"cannot read config {config_path}: {e}")
        try:
            self.env = env = load_environment(env_spec)
        except EnvironmentError_ as e:
            raise ConversionError(str(e))
        try:
            self.params, _ = load_registrar(ckpt_path)
        except CheckpointError as e:
            raise ConversionError(str(e))
        types = [t for t in env["node_types"] if t in c["pred_state"]]
        if len(types) != 1:
            raise ConversionError(f"ONNX export handles models predicting one agent type, this one predicts {types}")
        self.t = t = types[0]
        if c["dynamic"][t]["name"] != "SingleIntegrator":
            raise ConversionError(f"ONNX export handles SingleIntegrator models only ({t}: {c['dynamic'][t]['name']})")
        if c.get("incl_robot_node") or (c.get("use_map_encoding") and t in c.get("map_encoder", {})):
            raise ConversionError("ONNX export handles models without robot future or map encoding only")
        if int(c["N"]) != 1 or int(c["GMM_components"]) != 1:
            raise ConversionError("ONNX export needs N = 1 and GMM_components = 1")
        refuse_unrunnable(c)
        if c["edge_encoding"] and c["edge_influence_combine_method"] != "attention":
            raise ConversionError(f"ONNX export handles the attention edge influence only, not "
                                  f"'{c['edge_influence_combine_method']}'")
        self.dt = float(env["dt"])
        self.T = int(c["maximum_history_length"]) + 1
        self.PH = int(c["prediction_horizon"])
        self.K = int(c["K"])
        self.D = len(state_layout(c["state"][t]))
        self.P = len(state_layout(c["pred_state"][t]))
        if self.P != 2:
            raise ConversionError("ONNX export needs a 2-d pred_state")
        self.edge_types = []
        if c["edge_encoding"]:
            for dst in env["node_types"]:
                if dst in c["state"]:
                    self.edge_types.append((f"{t}->{dst}", len(state_layout(c["state"][dst]))))
        self.dynamic_edges = bool(c["edge_encoding"]) and c["dynamic_edges"] == "yes"

    def p(self, module, name):
        try:
            return self.params[module][name]
        except KeyError:
            raise ConversionError(f"checkpoint lacks {module}.{name}")


# ---- encoder LSTM: native ONNX LSTM with sequence_lens --------------------------------------

def _lstm_function():
    torch = _torch()

    class OnnxLSTM(torch.autograd.Function):
        """Last valid hidden state of an LSTM over left-aligned sequences of the given lengths.
        Weights in ONNX gate order (i, o, f, c): W [1, 4H, I], R [1, 4H, H], B [1, 8H]."""

        @staticmethod
        def forward(ctx, xs, lengths, W, R, B, hidden):
            H = hidden
            n, steps = xs.shape[0], xs.shape[1]
            h = xs.new_zeros(n, H)
            c = xs.new_zeros(n, H)
            for s in range(steps):
                g = xs[:, s] @ W[0].t() + h @ R[0].t() + B[0, :4 * H] + B[0, 4 * H:]
                i, o, f, cc = g.split(H, dim=1)
                c_new = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(cc)
                h_new = torch.sigmoid(o) * torch.tanh(c_new)
                valid = (lengths > s).unsqueeze(1)
                h = torch.where(valid, h_new, h)
                c = torch.where(valid, c_new, c)
            return h

        @staticmethod
        def symbolic(g, xs, lengths, W, R, B, hidden):
            x_tnd = g.op("Transpose", xs, perm_i=[1, 0, 2])
            seq = g.op("Cast", lengths, to_i=6)  # int32
            _, y_h, _ = g.op("LSTM", x_tnd, W, R, B, seq, hidden_size_i=hidden, outputs=3)
            return g.op("Squeeze", y_h, g.op("Constant", value_t=torch.tensor([0], dtype=torch.int64)))

    return OnnxLSTM


def _make_modules():
    torch = _torch()
    nn = torch.nn
    OnnxLSTM = _lstm_function()

    def const(a):
        return torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))

    class VarLenLSTM(nn.Module):
        """run_lstm_on_variable_length_seqs + the output at the last row: eager runs nn.LSTM on a
        packed sequence, the export emits an ONNX LSTM with sequence_lens."""

        def __init__(self, w_ih, w_hh, b_ih, b_hh):
            super().__init__()
            H = w_hh.shape[1]
            self.H = H
            self.lstm = nn.LSTM(w_ih.shape[1], H, batch_first=True)
            with torch.no_grad():
                for name, a in (("weight_ih_l0", w_ih), ("weight_hh_l0", w_hh), ("bias_ih_l0", b_ih),
                                ("bias_hh_l0", b_hh)):
                    getattr(self.lstm, name).copy_(const(a))
            order = np.concatenate([np.arange(0, H), np.arange(3 * H, 4 * H), np.arange(H, 2 * H),
                                    np.arange(2 * H, 3 * H)])  # torch i f g o -> onnx i o f c
            self.register_buffer("W", const(w_ih[order][None]))
            self.register_buffer("R", const(w_hh[order][None]))
            self.register_buffer("B", const(np.concatenate([b_ih[order], b_hh[order]])[None]))

        def forward(self, seq, fhi):
            T = seq.shape[1]
            # Shift row fhi to row 0 (the rows past the length repeat the last row and are ignored).
            idx = torch.clamp(fhi.unsqueeze(1) + torch.arange(T, dtype=torch.int64).unsqueeze(0), max=T - 1)
            xs = torch.gather(seq, 1, idx.unsqueeze(2).expand(-1, -1, seq.shape[2]))
            lengths = T - fhi
            if torch.onnx.is_in_onnx_export():
                return OnnxLSTM.apply(xs, lengths, self.W, self.R, self.B, self.H)
            packed = nn.utils.rnn.pack_padded_sequence(xs, lengths, batch_first=True, enforce_sorted=False)
            _, (h_n, _) = self.lstm(packed)
            return h_n[0]

    class Linear(nn.Module):
        def __init__(self, w, b=None):
            super().__init__()
            self.register_buffer("w", const(w.T))  # [in, out]
            self.register_buffer("b", const(b) if b is not None else None)

        def forward(self, x):
            y = x @ self.w
            return y + self.b if self.b is not None else y

    class TrajectronExport(nn.Module):
        def __init__(self, spec, variant, output, samples):
            super().__init__()
            if variant not in VARIANTS:
                raise ConversionError(f"--onnx-variant {variant}: not one of {', '.join(VARIANTS)}")
            if output not in OUTPUTS:
                raise ConversionError(f"--onnx-output {output}: not modes, ml or samples")
            s = spec
            t = s.t
            c = s.config
            self.variant, self.output, self.S = variant, output, int(samples)
            self.K, self.PH, self.dt, self.T = s.K, s.PH, s.dt, s.T
            self.n_edges = len(s.edge_types)
            self.dynamic_edges = s.dynamic_edges

            def lstm(module):
                return VarLenLSTM(*(s.p(module, n) for n in ("weight_ih_l0", "weight_hh_l0", "bias_ih_l0",
                                                             "bias_hh_l0")))

            def linear(module, prefix="", bias=True):
                return Linear(s.p(module, prefix + "weight"), s.p(module, prefix + "bias") if bias else None)

            self.history = lstm(f"{t}/node_history_encoder")
            self.edges = nn.ModuleList([lstm(f"{name}/edge_encoder") for name, _ in s.edge_types])
            if self.n_edges:
                m = f"{t}/edge_influence_encoder"
                self.att_w1 = linear(m, "w1.", bias=False)
                self.att_w2 = linear(m, "w2.", bias=False)
                self.att_v = linear(m, "v.", bias=False)
            self.p_z_x = linear(f"{t}/p_z_x") if c.get("p_z_x_MLP_dims") is not None else None
            self.hx_to_z = linear(f"{t}/hx_to_z")
            d = f"{t}/decoder"
            self.state_action = linear(f"{d}/state_action", "0.")
            w0, b0 = s.p(f"{d}/initial_h", "weight"), s.p(f"{d}/initial_h", "bias")
            cell = f"{d}/rnn_cell"
            w_ih, w_hh = s.p(cell, "weight_ih"), s.p(cell, "weight_hh")
            b_ih, b_hh = s.p(cell, "bias_ih"), s.p(cell, "bias_hh")
            self.H = w_hh.shape[1]
            K, X = s.K, w0.shape[1] - s.K
            if w_ih.shape[1] != K + X + 2:
                raise ConversionError(f"GRU input {w_ih.shape[1]} is not z + x + a = {K + X + 2}")
            heads = [(s.p(f"{d}/proj_to_GMM_{n}", "weight"), s.p(f"{d}/proj_to_GMM_{n}", "bias"))
                     for n in ("mus", "log_sigmas", "corrs")]
            self.w_hh = Linear(w_hh, b_hh)
            if variant == "plain":
                self.initial_h = Linear(w0, b0)
                self.w_ih = Linear(w_ih, b_ih)
                self.heads = nn.ModuleList([Linear(w, b) for w, b in heads])
            elif variant == "gathered":
                self._init_gathered(w0, b0, w_ih, b_ih, w_hh, b_hh, heads, K, X)
            else:
                self.h0_x = Linear(w0[:, K:], b0)               # once per agent
                self.register_buffer("h0_table", const(w0[:, :K].T))  # [K, H]: gather a row per z
                self.gi_x = Linear(w_ih[:, K:K + X], b_ih)       # once per agent
                self.register_buffer("gi_table", const(w_ih[:, :K].T))  # [K, 3H]
                self.gi_a = Linear(w_ih[:, K + X:])              # per step
                self.heads = Linear(np.concatenate([w for w, _ in heads]), np.concatenate([b for _, b in heads]))

        def _init_gathered(self, w0, b0, w_ih, b_ih, w_hh, b_hh, heads, K, X):
            """Tables for the gathered variant: the z one-hot times W is a row of W_z^T, so each
            table row is that row plus the biases, and no per-row bias add remains."""
            H = self.H
            b_rz = np.concatenate([b_hh[:2 * H], np.zeros(H, np.float32)])
            self.h0_x = Linear(w0[:, K:])                                   # once per agent
            self.register_buffer("h0_table", const(w0[:, :K].T + b0))       # [K, H]
            self.gi_x = Linear(w_ih[:, K:K + X])                            # once per agent
            self.register_buffer("gi_table", const(w_ih[:, :K].T + b_ih + b_rz))  # [K, 3H]
            self.gi_a = Linear(w_ih[:, K + X:])                             # per step
            self.w_hh = Linear(w_hh, np.concatenate([np.zeros(2 * H, np.float32), b_hh[2 * H:]]))
            self.heads = Linear(np.concatenate([w for w, _ in heads]), np.concatenate([b for _, b in heads]))

        def gru_step(self, gi, h):
            """One GRUCell step from the input term gi [rows, 3H] (torch gate order r, u, n)."""
            torch = _torch()
            H = self.H
            gh = self.w_hh(h)
            if self.variant == "gathered":
                ru = torch.sigmoid(gi[:, :2 * H] + gh[:, :2 * H])
                r, u = ru[:, :H], ru[:, H:]
            else:
                r = torch.sigmoid(gi[:, :H] + gh[:, :H])
                u = torch.sigmoid(gi[:, H:2 * H] + gh[:, H:2 * H])
            cand = torch.tanh(gi[:, 2 * H:] + r * gh[:, 2 * H:])
            return (1 - u) * cand + u * h

        # -- encoder: x and p(z|x) --
        def encode(self, hist, neighbors, edge_mask, fhi):
            torch = _torch()
            h_hist = self.history(hist, fhi)
            parts = []
            if self.n_edges:
                encs = []
                for e, nb in enumerate(neighbors):
                    enc = self.edges[e](torch.cat([nb, hist], dim=2), fhi)
                    if self.dynamic_edges:
                        enc = enc * edge_mask
                    encs.append(enc)
                keys = torch.stack(encs, dim=1)  # [N, E, De]
                score = self.att_v(torch.tanh(self.att_w1(keys) + self.att_w2(h_hist).unsqueeze(1)))  # [N,E,1]
                w = torch.softmax(score, dim=1)
                parts.append((w * keys).sum(dim=1))
            parts.append(h_hist)
            x = torch.cat(parts, dim=1) if len(parts) > 1 else parts[0]
            h = x
            if self.p_z_x is not None:
                h = torch.relu(self.p_z_x(h))
            logits = self.hx_to_z(h)
            pz = torch.softmax(logits - logits.mean(dim=1, keepdim=True), dim=1)
            return x, pz

        def latent_rows(self, pz, z_uniform):
            """z index per row [N, R]."""
            torch = _torch()
            n = pz.shape[0]
            if self.output == "modes":
                return torch.arange(self.K, dtype=torch.int64).unsqueeze(0).expand(n, self.K)
            if self.output == "ml":
                return torch.argmax(pz, dim=1, keepdim=True)
            cdf = torch.cumsum(pz, dim=1)  # categorical: the first k with u < cdf[k]
            idx = (cdf.unsqueeze(1) <= z_uniform.unsqueeze(2)).to(torch.int64).sum(dim=2)
            return torch.clamp(idx, max=self.K - 1)

        def forward(self, node_history_st, *rest):
            torch = _torch()
            ne = self.n_edges
            neighbors = rest[:ne]
            i = ne
            edge_mask = None
            if self.dynamic_edges:
                edge_mask = rest[i]
                i += 1
            fhi, cur = rest[i], rest[i + 1]
            eps_a = eps_o = z_uniform = None
            if self.output == "samples":
                z_uniform, eps_a, eps_o = rest[i + 2], rest[i + 3], rest[i + 4]

            x, pz = self.encode(node_history_st, neighbors, edge_mask, fhi)
            zi = self.latent_rows(pz, z_uniform)           # [N, R]
            R = self.K if self.output == "modes" else (1 if self.output == "ml" else self.S)
            n = x.shape[0]
            a = self.state_action(node_history_st[:, -1])  # [N, 2]
            a = a.unsqueeze(1).expand(-1, R, -1).reshape(-1, 2)
            if self.variant == "plain":
                z = (zi.unsqueeze(2) == torch.arange(self.K, dtype=torch.int64)).to(x.dtype)  # one-hot [N, R, K]
                z = z.reshape(-1, self.K)
                xr = x.unsqueeze(1).expand(-1, R, -1).reshape(-1, x.shape[1])
                zx = torch.cat([z, xr], dim=1)
                h = self.initial_h(zx)
            else:  # hoisted and gathered differ in where the biases sit (see __init__)
                h = (self.h0_x(x).unsqueeze(1) + self.h0_table[zi]).reshape(-1, self.H)
                gi_const = (self.gi_x(x).unsqueeze(1) + self.gi_table[zi]).reshape(-1, 3 * self.H)
            if eps_a is not None:
                eps_a = eps_a.reshape(-1, self.PH, 2)
            mus, log_sigmas, corrs = [], [], []
            for step in range(self.PH):
                if self.variant == "plain":
                    gi = self.w_ih(torch.cat([z, xr, a], dim=1))
                else:
                    gi = gi_const + self.gi_a(a)
                h = self.gru_step(gi, h)
                if self.variant == "plain":
                    mu, ls, cr = (head(h) for head in self.heads)
                else:
                    o = self.heads(h)
                    mu, ls, cr = o[:, 0:2], o[:, 2:4], o[:, 4:5]
                cr = torch.tanh(cr)
                mus.append(mu)
                log_sigmas.append(ls)
                corrs.append(cr)
                a = mu if eps_a is None else self.sample(mu, ls, cr, eps_a[:, step])
            mus = torch.stack(mus, dim=1)            # [N*R, PH, 2]
            log_sigmas = torch.stack(log_sigmas, dim=1)
            corrs = torch.stack(corrs, dim=1)        # [N*R, PH, 1]
            v = mus if eps_o is None else self.sample(mus, log_sigmas, corrs, eps_o.reshape(-1, self.PH, 2))
            positions = cur.unsqueeze(1).unsqueeze(1) + self.dt * torch.cumsum(v.reshape(n, R, self.PH, 2), dim=2)
            return (pz, positions, mus.reshape(n, R, self.PH, 2), log_sigmas.reshape(n, R, self.PH, 2),
                    corrs.reshape(n, R, self.PH))

        @staticmethod
        def sample(mu, log_sigma, corr, eps):
            """mu + L eps, L the Cholesky factor of the step covariance (GMM2D.rsample)."""
            torch = _torch()
            sigma = torch.exp(log_sigma)
            e0, e1 = eps[..., 0:1], eps[..., 1:2]
            rest = torch.sqrt(torch.clamp(1 - corr * corr, min=0.0))
            return torch.cat([mu[..., 0:1] + sigma[..., 0:1] * e0,
                              mu[..., 1:2] + sigma[..., 1:2] * (corr * e0 + rest * e1)], dim=-1)

    return TrajectronExport


def build_module(ckpt_path, config_path, env_spec, variant="hoisted", output="modes", samples=20):
    """The export module (eval mode) and its ModelSpec."""
    spec = ModelSpec(ckpt_path, config_path, env_spec)
    module = _make_modules()(spec, variant, output, samples)
    module.eval()
    return module, spec


def input_names(spec, output):
    names = ["node_history_st"] + [f"{name}/neighbors_st" for name, _ in spec.edge_types]
    if spec.dynamic_edges:
        names.append("edge_mask")
    names += ["first_history_index", "current_position"]
    if output == "samples":
        names += ["z_uniform", "eps_action", "eps_output"]
    return names


OUTPUT_NAMES = ["pz", "positions", "mus", "log_sigmas", "corrs"]


def example_inputs(spec, output, samples, n=3, seed=0):
    """Random inputs of the right shapes (a dict name -> tensor), front padding included."""
    torch = _torch()
    g = torch.Generator().manual_seed(seed)
    fhi = torch.tensor([i % spec.T for i in range(n)], dtype=torch.int64).clamp(max=spec.T - 1)
    hist = torch.randn(n, spec.T, spec.D, generator=g)
    out = {"node_history_st": hist}
    for name, d in spec.edge_types:
        out[f"{name}/neighbors_st"] = torch.randn(n, spec.T, d, generator=g)
    if spec.dynamic_edges:
        out["edge_mask"] = torch.rand(n, 1, generator=g)
    out["first_history_index"] = fhi
    out["current_position"] = torch.randn(n, 2, generator=g)
    if output == "samples":
        out["z_uniform"] = torch.rand(n, samples, generator=g)
        out["eps_action"] = torch.randn(n, samples, spec.PH, 2, generator=g)
        out["eps_output"] = torch.randn(n, samples, spec.PH, 2, generator=g)
    return out


def export_onnx(ckpt_path, config_path, env_spec, out_path, variant="hoisted", output="modes", samples=20):
    torch = _torch()
    import warnings

    module, spec = build_module(ckpt_path, config_path, env_spec, variant, output, samples)
    names = input_names(spec, output)
    ex = example_inputs(spec, output, samples)
    args = tuple(ex[k] for k in names)
    dynamic = {k: {0: "N"} for k in names + OUTPUT_NAMES}
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, args, out_path, input_names=names, output_names=OUTPUT_NAMES,
                          dynamic_axes=dynamic, opset_version=OPSET, do_constant_folding=True)
    return {"inputs": names, "outputs": OUTPUT_NAMES, "variant": variant, "output": output,
            "rows_per_agent": spec.K if output == "modes" else (1 if output == "ml" else int(samples))}
