"""Trajectron++'s own data files: the processed environments `process_data.py` writes.

    import trajrt, trajrt.trajectron
    env = trajrt.trajectron.load_environment("../shared/trajectron/processed/eth_test.pkl")
    model = trajrt.Model.load("build/models/eth_vel.trajrt")
    predictor = trajrt.Predictor(model)
    out = predictor.predict(env.scenes[0], 10)

The file is read by trajrt's restricted pickle reader (C++, tools/data/pickle_vm.h): it
maps exactly the classes such a file names (environment.Environment, Scene, Node,
DoubleHeaderNumpyArray, the numpy and dill helpers) to stand-ins and refuses every other
global by name, so a pickle cannot run code. Neither Trajectron++ nor dill is imported.
The states are the ones stored in the file (no derivative is recomputed), so no
`derivative` argument is needed. See docs/scene_format.md for what is taken.
"""
import os

from ._core import Scene

__all__ = ["Environment", "load_environment"]


class Environment:
    """The scenes of one processed environment, in the file's order.

        scenes (list of trajrt.Scene): each takes Predictor.predict(scene, t) as it is;
            scene.name is the Trajectron++ Scene's name, scene.dt its dt.
        path (str): the file read.

    len(env) is the number of scenes; iterating yields them.
    """

    def __init__(self, scenes, path):
        self.scenes = list(scenes)
        self.path = path

    def __len__(self):
        return len(self.scenes)

    def __iter__(self):
        return iter(self.scenes)

    def __getitem__(self, index):
        return self.scenes[index]

    def __repr__(self):
        return f"<trajrt.trajectron.Environment {os.path.basename(self.path)}: {len(self)} scene(s)>"


def load_environment(path):
    """Reads a Trajectron++ processed environment (`<set>_<split>.pkl`) into an Environment.

    Raises trajrt.Error with the reader's Status for a file it cannot read ("io_error") or
    decode ("invalid_argument"), including a pickle naming any global outside
    the environment's classes: the message names that global.
    """
    path = os.fspath(path)
    return Environment(Scene.read_trajectron_pickle(path), path)
