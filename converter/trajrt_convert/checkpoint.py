"""Reads a Trajectron++ model registrar saved with torch.save (legacy or zip format).

The files pickle whole modules, including Trajectron++'s own classes
(model.components.additive_attention.AdditiveAttention, CNNMapEncoder, ...).
A meta-path finder answers every import under the `model` package with stand-in
nn.Module classes, so no Trajectron++ code is needed: only the parameters are read.
"""
import importlib.machinery
import sys
import types
import warnings
from collections import OrderedDict

import numpy as np

_STUB_PACKAGES = ("model", "environment")  # Trajectron++'s top-level packages


class _StubModule(types.ModuleType):
    """A module whose every attribute is a fresh nn.Module subclass."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        import torch

        cls = type(name, (torch.nn.Module,), {"__module__": self.__name__})
        setattr(self, name, cls)
        return cls


class _StubFinder:
    def find_spec(self, fullname, path, target=None):
        root = fullname.split(".")[0]
        if root in _STUB_PACKAGES:
            return importlib.machinery.ModuleSpec(fullname, self, is_package=True)
        return None

    def create_module(self, spec):
        return _StubModule(spec.name)

    def exec_module(self, module):
        module.__path__ = []


class CheckpointError(Exception):
    pass


def load_registrar(path):
    """Returns an OrderedDict module_key -> OrderedDict param_name -> float32 ndarray,
    plus module_key -> {"class": name, "attrs": {...}} for structural checks."""
    import torch

    finder = _StubFinder()
    sys.meta_path.insert(0, finder)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                registrar = torch.load(path, map_location="cpu")
            except TypeError:  # torch >= 2.6 defaults to weights_only=True
                registrar = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as e:  # unreadable pickle, truncated file, ...
        raise CheckpointError(f"cannot read checkpoint {path}: {e}") from e
    finally:
        sys.meta_path.remove(finder)
        for name in list(sys.modules):
            if name.split(".")[0] in _STUB_PACKAGES and isinstance(sys.modules[name], _StubModule):
                del sys.modules[name]

    if not isinstance(registrar, torch.nn.Module) or not hasattr(registrar, "items"):
        raise CheckpointError(f"{path}: expected a torch.nn.ModuleDict, found {type(registrar).__name__}")

    params = OrderedDict()
    modules = OrderedDict()
    for key, module in registrar.items():
        p = OrderedDict()
        for name, tensor in module.named_parameters():
            if tensor.dtype != torch.float32:
                raise CheckpointError(f"{key}.{name}: dtype {tensor.dtype}, only float32 is supported")
            p[name] = tensor.detach().cpu().contiguous().numpy().astype("<f4", copy=False)
        params[key] = p
        info = {"class": type(module).__name__, "attrs": {}}
        for sub_name, sub in module.named_modules():
            for attr in ("bidirectional", "num_layers", "batch_first", "stride", "padding",
                         "kernel_size", "dilation", "bias", "proj_size", "groups", "padding_mode"):
                if attr in sub.__dict__ and not isinstance(sub.__dict__[attr], torch.Tensor):
                    info["attrs"][(sub_name, attr)] = sub.__dict__[attr]
        modules[key] = info
    return params, modules


def random_registrar(expected, seed):
    """Seeded random weights with the shapes `expected` gives (PyTorch-style uniform init)."""
    rng = np.random.RandomState(seed)
    params = OrderedDict()
    for key, plist in expected.items():
        p = OrderedDict()
        for name, shape in plist.items():
            fan_in = shape[1] if len(shape) >= 2 else shape[0]
            for d in shape[2:]:
                fan_in *= d
            bound = 1.0 / np.sqrt(max(fan_in, 1))
            p[name] = rng.uniform(-bound, bound, size=shape).astype("<f4")
        params[key] = p
    return params
