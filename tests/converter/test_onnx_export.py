"""The ONNX export (trajrt_convert.onnx_export): the exported module, evaluated eagerly in PyTorch,
matches the original's goldens, and torch.onnx.export writes the file. No onnxruntime needed
(tests/converter/onnx_runtime_check.py runs the files with onnxruntime-node when it is installed)."""
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from trajrt_convert.bench_io import golden_inputs, model_files
from trajrt_convert.onnx_export import VARIANTS, build_module, input_names

SHARED = os.environ.get("TRAJRT_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
MODELS = ("eth_vel", "zara1_attention_radius_3")
PZ_TOL, POS_TOL = 1e-5, 2e-5  # goldens are float32 runs of the original; expect ~1e-6


def zero_noise_selecting(pz, z, samples, horizon):
    """Noise inputs for which every sample takes latent z and the GMM means (the ml path when
    z = argmax): z_uniform between cdf[z-1] and cdf[z], eps = 0."""
    cdf = np.cumsum(pz.astype(np.float64), axis=1)
    lo = np.where(z > 0, cdf[np.arange(len(z)), np.maximum(z - 1, 0)], 0.0)
    hi = cdf[np.arange(len(z)), z]
    u = ((lo + hi) / 2)[:, None].repeat(samples, axis=1).astype(np.float32)
    eps = np.zeros((len(z), samples, horizon, 2), np.float32)
    return {"z_uniform": u, "eps_action": eps, "eps_output": eps.copy()}


def run_eager(module, spec, output, inputs):
    import torch

    args = [torch.from_numpy(np.ascontiguousarray(inputs[n])) for n in input_names(spec, output)]
    with torch.no_grad():
        return [t.numpy() for t in module(*args)]


class OnnxExportGoldenTest(unittest.TestCase):
    def check_model(self, model):
        ckpt, config, goldens = model_files(SHARED, model)
        if ckpt is None or not goldens:
            self.skipTest(f"no checkpoint or goldens for {model} under {SHARED}")
        inputs, expected = golden_inputs(goldens[0])
        for variant in VARIANTS:
            for output in ("modes", "ml"):
                module, spec = build_module(ckpt, config, "eth_ucy", variant, output)
                pz, pos, mus, log_sigmas, corrs = run_eager(module, spec, output, inputs)
                with self.subTest(model=model, variant=variant, output=output):
                    n, R = len(inputs["first_history_index"]), (spec.K if output == "modes" else 1)
                    self.assertEqual(pos.shape, (n, R, spec.PH, 2))
                    self.assertEqual(mus.shape, (n, R, spec.PH, 2))
                    self.assertEqual(log_sigmas.shape, (n, R, spec.PH, 2))
                    self.assertEqual(corrs.shape, (n, R, spec.PH))
                    self.assertLess(np.abs(pz - expected["pz"]).max(), PZ_TOL)
                    self.assertLess(np.abs(pos - expected[output]).max(), POS_TOL)
                    # The mode means integrate to the positions (single integrator).
                    rebuilt = inputs["current_position"][:, None, None] + spec.dt * np.cumsum(mus, axis=2)
                    self.assertLess(np.abs(rebuilt - pos).max(), 1e-4)
            # Samples with zero noise and z_uniform picking argmax p(z|x) give the ml path.
            S = 3
            module, spec = build_module(ckpt, config, "eth_ucy", variant, "samples", samples=S)
            z = expected["pz"].argmax(axis=1)
            feeds = dict(inputs, **zero_noise_selecting(expected["pz"], z, S, spec.PH))
            _, pos, _, _, _ = run_eager(module, spec, "samples", feeds)
            with self.subTest(model=model, variant=variant, output="samples"):
                self.assertEqual(pos.shape, (len(z), S, spec.PH, 2))
                self.assertLess(np.abs(pos - expected["ml"]).max(), POS_TOL)

    def test_eth_vel(self):
        self.check_model(MODELS[0])

    def test_second_pedestrian_model(self):
        self.check_model(MODELS[1])

    def test_export_writes_onnx(self):
        ckpt, config, _ = model_files(SHARED, "eth_vel")
        if ckpt is None:
            self.skipTest(f"no eth_vel checkpoint under {SHARED}")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
        with tempfile.TemporaryDirectory() as d:
            for variant, output in (("hoisted", "modes"), ("plain", "samples"), ("gathered", "ml")):
                out = os.path.join(d, f"{variant}_{output}.onnx")
                r = subprocess.run([sys.executable, "-m", "trajrt_convert", ckpt, config, "--env", "eth_ucy",
                                    "--export-onnx", out, "--onnx-variant", variant, "--onnx-output", output,
                                    "--samples", "5"], capture_output=True, text=True, env=env)
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(out, "rb") as f:
                    blob = f.read()
                self.assertGreater(len(blob), 100000)  # the weights are in the file
                self.assertIn(b"LSTM", blob)
                self.assertIn(b"first_history_index", blob)
            # Neither -o nor --export-onnx is a usage error.
            r = subprocess.run([sys.executable, "-m", "trajrt_convert", ckpt, config, "--env", "eth_ucy"],
                               capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 2)
            self.assertIn("--output", r.stderr)

    def test_refuses_vehicle_models(self):
        ckpt, config, _ = model_files(SHARED, "int_ee")
        if ckpt is None:
            self.skipTest(f"no int_ee checkpoint under {SHARED}")
        from trajrt_convert.params import ConversionError
        with self.assertRaises(ConversionError):
            build_module(ckpt, config, "nuscenes", "plain", "modes")


if __name__ == "__main__":
    unittest.main()
