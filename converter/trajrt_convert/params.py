"""The parameters a conversion consumes, checked against the shapes the config implies."""
from collections import OrderedDict

import numpy as np

# Checkpoint modules that only training uses: q(z|x,y) and the future encoder.
TRAINING_ONLY_SUFFIXES = ("/node_future_encoder", "/node_future_encoder/initial_h",
                          "/node_future_encoder/initial_c", "/hxy_to_z", "/q_z_xy")


class ConversionError(Exception):
    pass


def is_training_only(module_key):
    return any(module_key.endswith(s) for s in TRAINING_ONLY_SUFFIXES)


class ParamStore:
    """Hands out checkpoint parameters by (module, name) with an expected shape.

    With `checkpoint=None` it makes seeded random parameters of the requested shapes
    instead (PyTorch-style uniform init), for benchmarking without trained weights.
    """

    def __init__(self, checkpoint=None, seed=None):
        self.checkpoint = checkpoint
        self.rng = np.random.RandomState(seed) if checkpoint is None else None
        self.tensors = OrderedDict()  # full name -> ndarray
        self.used = set()

    def has_module(self, key):
        if self.checkpoint is None:
            return True
        return key in self.checkpoint

    def take(self, module, name, shape, why=""):
        full = f"{module}.{name}"
        shape = tuple(int(s) for s in shape)
        if self.checkpoint is None:
            if full not in self.tensors:
                fan_in = shape[1] if len(shape) >= 2 else shape[0]
                for d in shape[2:]:
                    fan_in *= d
                bound = 1.0 / np.sqrt(max(fan_in, 1))
                self.tensors[full] = self.rng.uniform(-bound, bound, size=shape).astype("<f4")
        else:
            if module not in self.checkpoint:
                raise ConversionError(f"checkpoint has no module '{module}'{' (' + why + ')' if why else ''}")
            params = self.checkpoint[module]
            if name not in params:
                raise ConversionError(
                    f"module '{module}' has no parameter '{name}' (found: {', '.join(params) or 'none'})")
            found = tuple(params[name].shape)
            if found != shape:
                raise ConversionError(
                    f"module '{module}' parameter '{name}': expected shape {list(shape)}"
                    f"{' (' + why + ')' if why else ''}, found {list(found)}")
            self.tensors[full] = params[name]
        self.used.add(full)
        return full

    def all_tensors(self):
        """Every tensor for the file: the used ones and, from a checkpoint, the training-only ones.
        Refuses checkpoint parameters that are neither (an unknown module would be silently dropped)."""
        out = OrderedDict()
        if self.checkpoint is None:
            for full, arr in self.tensors.items():
                out[full] = (arr, False)
            return out
        for module, params in self.checkpoint.items():
            for name, arr in params.items():
                full = f"{module}.{name}"
                if full in self.used:
                    out[full] = (arr, False)
                elif is_training_only(module):
                    out[full] = (arr, True)
                else:
                    raise ConversionError(
                        f"checkpoint parameter '{full}' is not used by the inference graph this config "
                        f"implies (unsupported module or option?)")
        return out
