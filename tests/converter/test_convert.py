"""Converter tests: all released checkpoints convert bit-exactly; bad inputs are refused by name."""
import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest
import warnings

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "converter"))

from trajrt_convert import FILE_IDENTIFIER, SCHEMA_VERSION  # noqa: E402
from trajrt_convert.checkpoint import load_registrar  # noqa: E402
from trajrt_convert.convert import convert, ConversionError  # noqa: E402
from trajrt_convert.fb_codegen import module  # noqa: E402

SHARED = os.environ.get("TRAJRT_SHARED_DIR", os.path.join(REPO, "..", "shared"))
MODELS = os.path.join(SHARED, "trajectron", "models")
NUSCENES_MODELS = ("vel_ee", "int_ee", "int_ee_me", "robot")


def released_models():
    return sorted(d for d in os.listdir(MODELS) if os.path.isdir(os.path.join(MODELS, d)))


def model_paths(name):
    d = os.path.join(MODELS, name)
    ckpt = [f for f in os.listdir(d) if f.startswith("model_registrar-") and f.endswith(".pt")][0]
    return os.path.join(d, ckpt), os.path.join(d, "config.json"), ("nuscenes" if name in NUSCENES_MODELS else "eth_ucy")


CONFIG_VARIANTS = os.path.join(SHARED, "trajectron", "goldens_config")


def model_paths_config(variant):
    d = os.path.join(CONFIG_VARIANTS, variant)
    return os.path.join(d, "model_registrar-0.pt"), os.path.join(d, "config.json"), "eth_ucy"


def read_model(path):
    with open(path, "rb") as f:
        buf = bytearray(f.read())
    Model = module("Model").Model
    assert Model.ModelBufferHasIdentifier(buf, 0)
    return buf, Model.GetRootAs(buf, 0)


def convert_bit_exactly(test, ckpt, config, env, out):
    """Converts, then checks the file's identity and that every checkpoint tensor is in it unchanged."""
    convert(ckpt, config, env, out)
    buf, m = read_model(out)
    test.assertEqual(m.SchemaVersion(), SCHEMA_VERSION)
    test.assertEqual(bytes(buf[4:8]), FILE_IDENTIFIER)
    params, _ = load_registrar(ckpt)
    expected = {f"{k}.{n}": a for k, p in params.items() for n, a in p.items()}
    test.assertEqual(m.TensorsLength(), len(expected))
    for i in range(m.TensorsLength()):
        t = m.Tensors(i)
        tname = t.Name().decode()
        test.assertIn(tname, expected)
        ref = expected.pop(tname)
        test.assertEqual(list(t.ShapeAsNumpy()), list(ref.shape), tname)
        b = m.Buffers(t.Buffer())
        data = b.DataAsNumpy()
        # 64-byte alignment of every weight relative to the file start.
        start = b._tab.Vector(b._tab.Offset(4))
        test.assertEqual(start % 64, 0, f"{tname} data at offset {start}")
        test.assertEqual(data.tobytes(), ref.astype("<f4").tobytes(), f"{tname} not bit-identical")
    test.assertEqual(expected, {})
    return m


class ReleasedModelsConvert(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()



    def test_all_fourteen_convert_bit_exactly(self):
        names = released_models()
        self.assertEqual(len(names), 14, names)
        for name in names:
            with self.subTest(model=name):
                ckpt, config, env = model_paths(name)
                convert_bit_exactly(self, ckpt, config, env, os.path.join(self.tmp.name, name + ".trajrt"))

    def test_map_and_robot_encoders_are_in_the_graph(self):
        for name, must in (("int_ee_me", "Conv2d"), ("robot", "LSTM")):
            ckpt, config, env = model_paths(name)
            out = os.path.join(self.tmp.name, name + "_g.trajrt")
            convert(ckpt, config, env, out)
            _, m = read_model(out)
            OpKind = module("OpKind").OpKind
            kinds = set()
            names = set()
            for a in range(m.AgentsLength()):
                enc = m.Agents(a).Encoder()
                for i in range(enc.OpsLength()):
                    kinds.add(enc.Ops(i).Kind())
                    names.add((enc.Ops(i).Name() or b"").decode())
            self.assertIn(getattr(OpKind, must), kinds)
            if name == "robot":
                self.assertIn("robot_future_encoder", names)
            else:
                self.assertIn("VEHICLE/map_encoder/convs.0", names)


CONFIG_VARIANTS = os.path.join(SHARED, "trajectron", "goldens_config")


def variant_paths(name):
    d = os.path.join(CONFIG_VARIANTS, name)
    return os.path.join(d, "model_registrar-0.pt"), os.path.join(d, "config.json")


class ConfigVariantsConvert(unittest.TestCase):
    """The other configurations of goldens_config convert, and the file says what they are."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def convert_variant(self, name):
        ckpt, config = variant_paths(name)
        m = convert_bit_exactly(self, ckpt, config, "eth_ucy", os.path.join(self.tmp.name, name + ".trajrt"))
        return m, m.Hyperparameters(), m.Agents(0)

    def test_two_latents(self):
        _, h, agent = self.convert_variant("ped_n2k5")
        self.assertEqual((h.LatentN(), h.LatentK()), (2, 5))
        z = [agent.DecoderInitial().Values(agent.DecoderInitial().Inputs(i)) for i in range(agent.DecoderInitial().InputsLength())]
        self.assertIn([10], [list(v.ShapeAsNumpy()) for v in z if v.Name() == b"z"])  # N one-hot blocks of K

    def test_k12_without_p_z_x(self):
        _, h, agent = self.convert_variant("ped_k12_pzxnull")
        self.assertEqual((h.LatentN(), h.LatentK(), h.PZXMlpDims()), (1, 12, 0))
        enc = agent.Encoder()
        names = [(enc.Ops(i).Name() or b"").decode() for i in range(enc.OpsLength())]
        self.assertNotIn("PEDESTRIAN/p_z_x", names)
        self.assertIn("PEDESTRIAN/hx_to_z", names)

    def test_other_sizes_and_horizon(self):
        _, h, agent = self.convert_variant("ped_dims_h16")
        self.assertEqual((h.PredictionHorizon(), h.MaximumHistoryLength(), h.DecRnnDim()), (16, 10, 64))
        hist = agent.Encoder().Values(agent.Encoder().Inputs(0))
        self.assertEqual(list(hist.ShapeAsNumpy()), [11, 6])

    def test_position_velocity_state_with_linear_dynamics(self):
        m, _, agent = self.convert_variant("ped_pv_linear")
        DynamicsKind = module("DynamicsKind").DynamicsKind
        self.assertEqual(agent.Dynamics().Kind(), DynamicsKind.Linear)
        self.assertTrue(agent.Dynamics().Distribution())
        state = [(agent.State(i).Quantity().decode(), agent.State(i).Axis().decode()) for i in range(agent.StateLength())]
        self.assertEqual(state, [("position", "x"), ("position", "y"), ("velocity", "x"), ("velocity", "y")])
        self.assertEqual(m.Environment().NodeTypes(0).StateLength(), 4)


class SeveralLatentsEndToEnd(unittest.TestCase):
    """A synthetic N = 3, K = 4 model (random weights): 64 joint modes through `trajrt predict --json`."""

    def test_three_latents(self):
        trajrt = os.path.join(os.environ.get("TRAJRT_BUILD_DIR", os.path.join(REPO, "build")), "bin", "trajrt")
        if not os.access(trajrt, os.X_OK):
            self.skipTest(f"{trajrt} not built")
        _, config = variant_paths("ped_n2k5")
        with open(config) as f:
            cfg = dict(json.load(f), N=3, K=4)
        with tempfile.TemporaryDirectory() as tmp:
            cfg_path, out = os.path.join(tmp, "config.json"), os.path.join(tmp, "n3k4.trajrt")
            with open(cfg_path, "w") as f:
                json.dump(cfg, f)
            convert(None, cfg_path, "eth_ucy", out, seed=3)
            raw = os.path.join(SHARED, "trajectron", "raw", "eth", "test", "biwi_eth.txt")
            res = subprocess.run([trajrt, "predict", "--model", out, "--data", raw, "--t", "960", "--json"],
                                 capture_output=True, text=True, check=True)
        agents = json.loads(res.stdout)["agents"]
        self.assertGreater(len(agents), 0)
        for a in agents:
            pz = np.array(a["latent_pz"], dtype=np.float32)
            self.assertEqual(pz.shape, (3, 4))
            np.testing.assert_allclose(pz.sum(axis=1), 1, rtol=1e-6)
            self.assertEqual(len(a["modes"]), 64)
            k = pz.argmax(axis=1)
            c = 16 * k[0] + 4 * k[1] + k[2]  # the first latent varies slowest
            self.assertEqual(a["modes"][c]["traj"], a["ml"])
            for other in (c ^ 1, c ^ 16):  # another value of the last, of the first latent
                self.assertNotEqual(a["modes"][other]["traj"], a["ml"])
            for m, mode in enumerate(a["modes"]):
                joint = pz[0, m // 16] * pz[1, (m // 4) % 4] * pz[2, m % 4]
                self.assertAlmostEqual(mode["p"], float(joint), delta=1e-7 + 1e-6 * float(joint))


class RefusesBadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.ckpt, self.config, self.env = model_paths("eth_vel")
        with open(self.config) as f:
            self.cfg = json.load(f)

    def tearDown(self):
        self.tmp.cleanup()

    def write_config(self, cfg):
        path = os.path.join(self.tmp.name, "config.json")
        with open(path, "w") as f:
            json.dump(cfg, f)
        return path

    def assertRefused(self, ckpt, config, *fragments, env=None):
        with self.assertRaises(ConversionError) as ctx:
            convert(ckpt, config, env or self.env, os.path.join(self.tmp.name, "out.trajrt"))
        for frag in fragments:
            self.assertIn(frag, str(ctx.exception))

    def assertNoReference(self, option_fragment, **overrides):
        """Refused before any checkpoint is read: the message names the option and the reason."""
        cfg = dict(self.cfg, **overrides)
        self.assertRefused(self.ckpt, self.write_config(cfg), option_fragment,
                           "the original Trajectron++ code cannot run it at inference", "no reference to match")

    def test_gmm_components_above_one_has_no_reference(self):
        self.assertNoReference("GMM_components = 2", GMM_components=2)

    def test_edge_influence_sum_mean_max_have_no_reference(self):
        for method in ("sum", "mean", "max"):
            with self.subTest(method=method):
                self.assertNoReference(f"edge_influence_combine_method '{method}'",
                                       edge_influence_combine_method=method)

    def test_edge_state_max_pointnet_attention_have_no_reference(self):
        for method in ("max", "pointnet", "attention"):
            with self.subTest(method=method):
                self.assertNoReference(f"edge_state_combine_method '{method}'", edge_state_combine_method=method)

    def test_dynamic_edges_no_has_no_reference(self):
        self.assertNoReference("dynamic_edges 'no'", dynamic_edges="no")

    def test_attention_with_unequal_edge_dims_has_no_reference(self):
        self.assertNoReference("enc_rnn_dim_edge = 24 != enc_rnn_dim_edge_influence = 32", enc_rnn_dim_edge=24)

    def test_edge_options_without_edge_encoding_are_not_refused(self):
        """The original reads them only in the edge encoder: a model without it runs."""
        ckpt, config, _ = model_paths_config("ped_noedge_h8")
        with open(config) as f:
            cfg = dict(json.load(f), dynamic_edges="no", edge_influence_combine_method="max")
        convert(ckpt, self.write_config(cfg), self.env, os.path.join(self.tmp.name, "noedge.trajrt"))

    def test_malformed_override_attention_radius(self):
        for entry, frag in (("PEDESTRIAN PEDESTRIAN", "is not \"SRC DST RADIUS\""),
                            ("PEDESTRIAN VEHICLE 3.0", "has no node type VEHICLE"),
                            ("PEDESTRIAN PEDESTRIAN wide", "radius is not a number"),
                            ("PEDESTRIAN PEDESTRIAN -1", "finite and > 0")):
            with self.subTest(entry=entry):
                cfg = dict(self.cfg, override_attention_radius=[entry])
                self.assertRefused(self.ckpt, self.write_config(cfg), "override_attention_radius", frag)

    def test_shape_mismatch_names_module_and_shapes(self):
        cfg = dict(self.cfg, dec_rnn_dim=64)
        self.assertRefused(self.ckpt, self.write_config(cfg), "PEDESTRIAN/decoder/initial_h", "[64, 89]", "[128, 89]")

    def test_altered_checkpoint_in_zip_format(self):
        import torch
        from trajrt_convert import checkpoint as ck
        finder = ck._StubFinder()
        sys.meta_path.insert(0, finder)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                reg = torch.load(self.ckpt, map_location="cpu")
            # Zip-format (newer torch) file of the unchanged registrar converts.
            good = os.path.join(self.tmp.name, "good.pt")
            torch.save(reg, good, _use_new_zipfile_serialization=True)
            bad_reg = copy.deepcopy(reg)
            lstm = bad_reg["PEDESTRIAN/node_history_encoder"]
            lstm.weight_hh_l0 = torch.nn.Parameter(torch.zeros(128, 31))
            bad = os.path.join(self.tmp.name, "bad.pt")
            torch.save(bad_reg, bad, _use_new_zipfile_serialization=True)
            extra_reg = copy.deepcopy(reg)
            extra_reg["PEDESTRIAN/mystery"] = torch.nn.Linear(3, 3)
            extra = os.path.join(self.tmp.name, "extra.pt")
            torch.save(extra_reg, extra)
        finally:
            sys.meta_path.remove(finder)
        convert(good, self.config, self.env, os.path.join(self.tmp.name, "good.trajrt"))
        self.assertRefused(bad, self.config, "PEDESTRIAN/node_history_encoder", "weight_hh_l0", "[128, 32]", "[128, 31]")
        self.assertRefused(extra, self.config, "PEDESTRIAN/mystery")

    def test_missing_attention_radius_in_environment(self):
        env = {"dt": 0.4, "node_types": ["PEDESTRIAN"], "attention_radius": {},
               "standardization": {"PEDESTRIAN": {}}}
        path = os.path.join(self.tmp.name, "env.json")
        with open(path, "w") as f:
            json.dump(env, f)
        self.assertRefused(self.ckpt, self.config, "PEDESTRIAN->PEDESTRIAN", env=path)

    def test_too_many_joint_latent_modes(self):
        cfg = dict(self.cfg, N=3, K=11)  # 1331 joint modes
        self.assertRefused(None, self.write_config(cfg), "K^N", "1024")

    def test_unreadable_checkpoint(self):
        junk = os.path.join(self.tmp.name, "junk.pt")
        with open(junk, "wb") as f:
            f.write(b"not a pickle at all")
        self.assertRefused(junk, self.config, "cannot read checkpoint")


def radii(m):
    """The model's radii: the environment table and every agent's edge types, as exact floats."""
    env = m.Environment()
    table = [(env.AttentionRadii(i).Src(), env.AttentionRadii(i).Dst(), env.AttentionRadii(i).Radius())
             for i in range(env.AttentionRadiiLength())]
    edges = [(m.Agents(a).EdgeTypes(e).Name(), m.Agents(a).EdgeTypes(e).AttentionRadius())
             for a in range(m.AgentsLength()) for e in range(m.Agents(a).EdgeTypesLength())]
    return table, edges


class OverrideAttentionRadius(unittest.TestCase):
    """config["override_attention_radius"] = ["SRC DST R", ...] sets env.attention_radius[(SRC, DST)]
    (the original's train.py / evaluate.py): the same model as an --env file with those radii."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.ckpt, config, _ = model_paths("eth_vel")
        with open(config) as f:
            cfg = json.load(f)
        self.plain = os.path.join(self.tmp.name, "plain.trajrt")
        convert(self.ckpt, config, "eth_ucy", self.plain)
        cfg_path = os.path.join(self.tmp.name, "config.json")
        with open(cfg_path, "w") as f:
            json.dump(dict(cfg, override_attention_radius=["PEDESTRIAN PEDESTRIAN 2.5"]), f)
        self.overridden = os.path.join(self.tmp.name, "override.trajrt")
        convert(self.ckpt, cfg_path, "eth_ucy", self.overridden)
        from trajrt_convert.environments import ETH_UCY
        env_path = os.path.join(self.tmp.name, "env.json")
        with open(env_path, "w") as f:
            json.dump(dict(ETH_UCY, attention_radius={"PEDESTRIAN->PEDESTRIAN": 2.5}), f)
        self.env_file = os.path.join(self.tmp.name, "envfile.trajrt")
        convert(self.ckpt, config, env_path, self.env_file)

    def tearDown(self):
        self.tmp.cleanup()

    def test_radii_equal_bit_for_bit(self):
        _, over = read_model(self.overridden)
        _, env = read_model(self.env_file)
        _, plain = read_model(self.plain)
        self.assertEqual(radii(over), radii(env))
        self.assertEqual(radii(over)[0], [(b"PEDESTRIAN", b"PEDESTRIAN", 2.5)])
        self.assertNotEqual(radii(over), radii(plain))

    def test_outputs_on_a_scene_equal(self):
        build = os.environ.get("TRAJRT_BUILD_DIR")
        trajrt = os.path.join(build or "", "bin", "trajrt")
        if not build or not os.path.exists(trajrt):
            self.skipTest("TRAJRT_BUILD_DIR/bin/trajrt not built")
        import subprocess
        scene = os.path.join(SHARED, "trajectron", "raw", "eth", "test", "biwi_eth.txt")

        def predict(model):
            return subprocess.run([trajrt, "predict", "--model", model, "--data", scene, "--t", "137", "--json"],
                                  check=True, capture_output=True).stdout

        over = predict(self.overridden)
        self.assertEqual(over, predict(self.env_file))
        self.assertNotEqual(over, predict(self.plain))  # the radius matters on this scene


class RandomInit(unittest.TestCase):
    def test_seeded_random_weights_are_reproducible(self):
        _, config, env = model_paths("int_ee_me")
        with tempfile.TemporaryDirectory() as tmp:
            paths = [os.path.join(tmp, f"{i}.trajrt") for i in range(3)]
            convert(None, config, env, paths[0], seed=7)
            convert(None, config, env, paths[1], seed=7)
            convert(None, config, env, paths[2], seed=8)
            data = []
            for p in paths:
                with open(p, "rb") as f:
                    data.append(f.read())
            self.assertEqual(data[0], data[1])
            self.assertNotEqual(data[0], data[2])
            _, m = read_model(paths[0])
            self.assertEqual(m.Provenance().RandomInitSeed(), 7)
            self.assertEqual(m.AgentsLength(), 2)


if __name__ == "__main__":
    unittest.main()
