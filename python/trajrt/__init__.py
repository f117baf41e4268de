"""trajrt: run converted Trajectron++ models (.trajrt files) from Python.

    import trajrt
    model = trajrt.Model.load("build/models/eth_vel.trajrt")
    predictor = trajrt.Predictor(model, max_agents=64)
    scene = trajrt.Scene.read_eth_ucy("../shared/trajectron/raw/eth/test/biwi_eth.txt")
    out = predictor.predict(scene, 10, all_modes=True)
    out.ml.shape, out.modes.shape, out.pz.shape   # [A, 12, 2], [A, M, 12, 2], [A, M]

Every failure raises trajrt.Error: .code is the StatusCode name ("invalid_argument",
"not_found", "io_error", "corrupt_model", "unsupported", "capacity_exceeded",
"internal"), .message the Status message. See docs/python.md.
"""
import json
import os
import subprocess
import sys
import warnings

from . import _core
from ._core import Error, Model, Scene

__all__ = ["Error", "MismatchWarning", "Model", "Scene", "Predictor", "OnlinePredictor", "Prediction", "as_scene", "convert"]

_REQUEST_DOC = """
        most_likely (bool, default True): the most likely path, `ml` [A, PH, 2]: argmax z
            with the GMM mode fed back at every step.
        all_modes (bool, default False): one path per latent value, `modes` [A, M, PH, 2],
            with p(z|x) `pz` [A, M] (and `pz_unpruned`, `latent_pz` [A, N, K], `mode_kept`, `num_kept_modes`,
            `dropped_mass`, `covered_mass`, the per-step decoder Gaussians `mode_controls` [A, M, PH, 5]:
            mu_x, mu_y, log_sigma_x, log_sigma_y, corr). M is the model's mode count
            (K^N for N latent variables), read from the Prediction.
        most_likely_distribution (bool, default False): position-space Gaussians of the
            most-likely path, `ml_mus` [A, PH, 2], `ml_covs` [A, PH, 2, 2], and the decoder's
            Gaussians before the dynamics `ml_controls` [A, PH, 5].
        full_distribution (bool, default False): the per-step mixture over all z,
            `full_log_weights` [A, PH, M], `full_mus` [A, PH, M, 2], `full_covs`
            [A, PH, M, 2, 2], `full_in_position_space` [A].
        num_samples (int, default 0): `samples` [A, S, PH, 2]: z ~ p(z|x), a GMM sample fed
            back at every step; at most the predictor's max_samples.
        seed (int, default 0): the sampling seed (same seed, same samples, any thread count).
        keep_condition (bool, default False): `condition`, a list of each agent's encoder
            condition vector x.
        prune_mass (float, default 0 = off): decode only the smallest set of latent values
            holding 1 - prune_mass of p(z|x) (pruned modes are NaN, weights -inf).
        prune_topk (int, default 0 = off): decode at most this many latent values.
        prune_sampling (bool, default False): samples draw z from the pruned p(z|x) too.
        only_agents (list of int, default None = every eligible agent): scene indices of
            the agents to predict.
        deadline_us (int, default 0 = none): a time budget in microseconds from the start
            of the call. The most likely path is always computed; the modes are decoded in
            order of p(z|x) until it is spent (the others look pruned) and `covered_mass` [A]
            is the p(z|x) mass of the modes held (trajrt::PredictRequest::deadline_us)."""


class Prediction:
    """The outputs of one predict(): numpy arrays (copies, yours to keep).

    Always: agent_ids (list of str), agent_types (list of str), scene_index [A] (index
    into the scene's agents), most_likely_z [A], initial_heading [A] (unicycle agents),
    num_modes (M), horizon (PH). Then what the request asked for (see Predictor.predict):
    ml, modes, pz, pz_unpruned, mode_kept, num_kept_modes, dropped_mass, covered_mass, mode_controls,
    samples, ml_mus, ml_covs, ml_controls, full_log_weights, full_mus, full_covs,
    full_in_position_space, condition. An output not requested is None.
    """

    _FIELDS = ("ml", "modes", "pz", "pz_unpruned", "mode_kept", "num_kept_modes", "dropped_mass", "covered_mass",
               "mode_controls", "samples", "ml_mus", "ml_covs", "ml_controls", "full_log_weights",
               "full_mus", "full_covs", "full_in_position_space", "condition", "latent_pz")

    def __init__(self, outputs):
        for name in self._FIELDS:
            setattr(self, name, None)
        for name, value in outputs.items():
            setattr(self, name, value)

    def __len__(self):
        return len(self.agent_ids)

    def __repr__(self):
        shown = [f"{n}={getattr(self, n).shape}" for n in self._FIELDS
                 if getattr(self, n) is not None and hasattr(getattr(self, n), "shape")]
        return f"<trajrt.Prediction {len(self)} agents, {', '.join(shown)}>"


class MismatchWarning(UserWarning):
    """A scene the model predicts although it most likely should not (not an error):
    its dt differs from the model's, or its data set standardizes an agent type with
    other statistics than the model's training data set (Scene.mismatches(model) lists
    them; the CLI prints the same lines as "warning:"). Silence or raise them with the
    warnings module, e.g. warnings.simplefilter("error", trajrt.MismatchWarning)."""


def _warn_mismatches(scene, model):
    for message in scene.mismatches(model):
        warnings.warn(message, MismatchWarning, stacklevel=3)


def _error(code, message):
    """A trajrt.Error as the binding raises them (code, message, "code: message")."""
    err = Error(f"{code}: {message}")
    err.code, err.message = code, message
    return err


def as_scene(scene, dt=None, base_dir="."):
    """A trajrt.Scene from what the caller has.

    scene: a trajrt.Scene (returned as is); a dict in the JSON scene layout of
    docs/scene_format.md ({"dt", "agents": [{"id", "type", "first_timestep", "states",
    "is_robot"}], "map"}), read by the C++ JSON scene reader (a map's data_file is
    relative to base_dir); or a list of agents, each a dict with id, type,
    first_timestep, states (numpy [steps, D]) and optionally is_robot, or a tuple in
    that order (then dt is required).
    """
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene.from_json(json.dumps(scene, default=_json_default), base_dir, "<dict>")
    if dt is None:
        raise _error("invalid_argument", "a scene given as a list of agents needs dt")
    return Scene.from_agents(list(scene), float(dt))


def _json_default(value):
    # numpy arrays and scalars in a scene dict
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


class Predictor:
    """Runs a loaded model on scenes (trajrt::Predictor).

    Predictor(model, *, max_agents=256, max_neighbors=64, max_samples=2000, threads=1,
              decoder_tile_rows=64, kernel_path=None, precision="fp32")

        model (trajrt.Model): from trajrt.Model.load(path); shared by any number of predictors.
        max_agents (int): agents in a scene (all types, neighbours included).
        max_neighbors (int): neighbours of one agent across its edge types.
        max_samples (int): the largest num_samples a predict() may ask for.
        threads (int): decoder worker threads.
        decoder_tile_rows (int): rows (agent x mode/sample) one decoder pass holds.
        kernel_path (str or None): None picks the fastest this CPU runs; "avx512", "avx2"
            or "scalar" forces one (refused when the CPU lacks it).
        precision (str): "fp32" (the goldens' contract) or "bf16": the decoder's recurrent
            product in bf16 (docs/results/bf16.md); where the kernel path has no bf16
            product it runs fp32 and warns once (the precision property says which runs).

    Creating it plans and allocates all working memory; predict() allocates none in C++.
    One predict() at a time per Predictor (use one per thread); the GIL is released
    while it runs, so other Python threads go on.
    """

    def __init__(self, model, *, max_agents=256, max_neighbors=64, max_samples=2000, threads=1,
                 decoder_tile_rows=64, kernel_path=None, precision="fp32"):
        self.model = model
        self._impl = _core.Predictor(model, max_agents, max_neighbors, max_samples, threads,
                                     decoder_tile_rows, kernel_path, precision)
        if self._impl.precision_note:
            warnings.warn(self._impl.precision_note, stacklevel=2)

    @property
    def kernel_path(self):
        """The kernel path in use ("avx512", "avx2" or "scalar")."""
        return self._impl.kernel_path

    @property
    def precision(self):
        """The decoder precision that runs ("fp32" or "bf16")."""
        return self._impl.precision

    @property
    def arena_bytes(self):
        """Bytes of the working arena planned at creation."""
        return self._impl.arena_bytes

    def predict(self, scene, t, *, most_likely=True, all_modes=False, most_likely_distribution=False,
                full_distribution=False, num_samples=0, seed=0, keep_condition=False, prune_mass=0.0,
                prune_topk=0, prune_sampling=False, only_agents=None, deadline_us=0, dt=None):
        scene = as_scene(scene, dt)
        _warn_mismatches(scene, self.model)
        return Prediction(self._impl.predict(
            scene, int(t), most_likely=most_likely, all_modes=all_modes,
            most_likely_distribution=most_likely_distribution, full_distribution=full_distribution,
            num_samples=num_samples, seed=seed, keep_condition=keep_condition, prune_mass=prune_mass,
            prune_topk=prune_topk, prune_sampling=prune_sampling,
            only_agents=None if only_agents is None else [int(i) for i in only_agents],
            deadline_us=int(deadline_us)))

    predict.__doc__ = """Predicts every agent of a predicted type present at scene timestep t.

        scene: a trajrt.Scene, a dict in the JSON scene layout, or a list of agents (see
            trajrt.as_scene; dt is then needed).
        t (int): the scene timestep to predict from.
""" + _REQUEST_DOC + """
        dt (float): seconds per step, for a scene given as a list of agents.

        Returns a trajrt.Prediction; raises trajrt.Error for a scene it cannot run, and
        warns (trajrt.MismatchWarning) for one it runs but most likely should not.
        """


class OnlinePredictor:
    """Streaming prediction (trajrt::OnlinePredictor): step() each frame, predict() now.

    OnlinePredictor(model, *, encoder="window", max_agents=256, max_neighbors=64,
                    max_samples=100, decoder_tile_rows=64, threads=1, max_id_length=64,
                    kernel_path=None, precision="fp32")

        encoder (str): "window" (predictions equal the offline Predictor's on the full
            scene) or "incremental" (Trajectron++'s online mode, step for step).
        max_agents (int): agents tracked at once, including those kept after leaving.
        max_neighbors (int): neighbours of one agent across its edge types.
        max_samples (int): the largest num_samples a predict() may ask for.
        decoder_tile_rows, threads, kernel_path, precision: as for trajrt.Predictor (a bf16
            request that falls back to fp32 warns once; the precision property says which runs).
        max_id_length (int): bytes of an agent id.

    The GIL is released while step() and predict() run.
    """

    def __init__(self, model, *, encoder="window", max_agents=256, max_neighbors=64, max_samples=100,
                 decoder_tile_rows=64, threads=1, max_id_length=64, kernel_path=None, precision="fp32"):
        self.model = model
        self._impl = _core.OnlinePredictor(model, encoder, max_agents, max_neighbors, max_samples,
                                           decoder_tile_rows, threads, max_id_length, kernel_path, precision)
        if self._impl.precision_note:
            warnings.warn(self._impl.precision_note, stacklevel=2)

    @property
    def precision(self):
        """The decoder precision that runs ("fp32" or "bf16")."""
        return self._impl.precision

    def step(self, frame, t=None):
        """Pushes the agents tracked at one timestep.

        frame: a list of agents, each a dict with "id", "type" and either "state" (the
            full state row of the type's layout, e.g. numpy [6] for PEDESTRIAN) or "x",
            "y" (and "heading" for types with one; velocities are then derived causally),
            and optionally "is_robot". An agent absent from a frame has left.
        t (int or None): the timestep; None means the previous step's t + 1 (0 first).
            It must be consecutive.

        A bad frame raises trajrt.Error and changes nothing.
        """
        if t is None:
            t = self._impl.last_t + 1 if self._impl.last_t >= 0 else 0
        self._impl.step(int(t), list(frame))

    def predict(self, *, most_likely=True, all_modes=False, most_likely_distribution=False,
                full_distribution=False, num_samples=0, seed=0, keep_condition=False, prune_mass=0.0,
                prune_topk=0, prune_sampling=False, only_agents=None, deadline_us=0):
        return Prediction(self._impl.predict(
            most_likely=most_likely, all_modes=all_modes,
            most_likely_distribution=most_likely_distribution, full_distribution=full_distribution,
            num_samples=num_samples, seed=seed, keep_condition=keep_condition, prune_mass=prune_mass,
            prune_topk=prune_topk, prune_sampling=prune_sampling,
            only_agents=None if only_agents is None else [int(i) for i in only_agents],
            deadline_us=int(deadline_us)))

    predict.__doc__ = """Predicts at the last step (window: every agent the offline Predictor
        would predict; incremental: every present agent of a predicted type but the robot).
""" + _REQUEST_DOC + """

        Returns a trajrt.Prediction whose agent_ids are the frame ids.
        """

    def reset(self):
        """Forgets every agent (a new stream)."""
        self._impl.reset()

    @property
    def num_tracked(self):
        """Agents tracked now (including those kept after leaving)."""
        return self._impl.num_tracked

    @property
    def last_t(self):
        """The last step's t (-1: none yet)."""
        return self._impl.last_t


def _converter_pythonpath():
    from . import _paths
    here = os.path.dirname(os.path.abspath(__file__))
    return [os.path.normpath(os.path.join(here, p)) for p in _paths.CONVERTER_PATHS]


def convert(checkpoint, config, env, out, *, dump_tensors=None, python=None):
    """Converts a Trajectron++ checkpoint into a .trajrt model file (the trajrt-convert tool).

        checkpoint (str): the model_registrar-*.pt file.
        config (str): its config.json.
        env (str): "eth_ucy", "nuscenes" or a JSON environment file.
        out (str): the .trajrt file to write.
        dump_tensors (str or None): also write every tensor as a TRJDUMP1 file.
        python (str or None): the interpreter with torch (default: Debian's /usr/bin/python3
            when present, else this one).

    The converter (converter/trajrt_convert, installed with this package) runs in a child
    process, so torch is never imported here. Raises trajrt.Error when it fails, with the
    converter's message.
    """
    if python is None:
        python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    path = lambda p: os.path.abspath(os.fspath(p))  # the child runs in another folder
    cmd = [python, "-m", "trajrt_convert", path(checkpoint), path(config), "--env",
           path(env) if os.path.exists(os.fspath(env)) else os.fspath(env), "-o", path(out), "-q"]
    if dump_tensors is not None:
        cmd += ["--dump-tensors", path(dump_tensors)]
    converter = _converter_pythonpath()
    env_vars = dict(os.environ)
    env_vars["PYTHONPATH"] = os.pathsep.join(converter + [p for p in [os.environ.get("PYTHONPATH")] if p])
    # `python -m` puts its working folder first on sys.path, where a folder named trajrt (this
    # package's, beside the caller) would hide the converter's generated trajrt.fb: run it in
    # the folder that holds trajrt.fb.
    proc = subprocess.run(cmd, env=env_vars, cwd=converter[-1], capture_output=True, text=True)
    if proc.returncode != 0:
        message = (proc.stderr.strip() or proc.stdout.strip() or f"exit code {proc.returncode}").splitlines()[-1]
        raise _error("invalid_argument", message)
    return path(out)
