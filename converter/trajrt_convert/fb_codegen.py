"""Finds the Python code flatc generates from schema/trajrt.fbs.

The build generates it into <build>/python (the trajrt-convert wrapper puts that on
PYTHONPATH). Run from the source tree without a build, the converter generates it
itself with flatc into a cache folder keyed by the schema's hash.
"""
import hashlib
import importlib
import os
import shutil
import subprocess
import sys
import tempfile

SCHEMA = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "schema", "trajrt.fbs")


def _try_import():
    try:
        return importlib.import_module("trajrt.fb.Model") and importlib.import_module("trajrt.fb")
    except ImportError:
        return None


def load_fb():
    """Returns the generated package `trajrt.fb` (importing its submodules on demand)."""
    if _try_import() is None:
        if not os.path.exists(SCHEMA):
            raise ImportError("generated FlatBuffers code not found on PYTHONPATH and no schema/trajrt.fbs beside "
                              "the converter to generate it from")
        flatc = shutil.which("flatc")
        if flatc is None:
            raise ImportError("flatc not found: install flatbuffers-compiler or build the project")
        with open(SCHEMA, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()[:16]
        cache = os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.join(os.path.expanduser("~"), ".cache")),
                             "trajrt", f"fb-python-{digest}")
        if not os.path.exists(os.path.join(cache, "trajrt", "fb", "Model.py")):
            os.makedirs(os.path.dirname(cache), exist_ok=True)
            tmp = tempfile.mkdtemp(dir=os.path.dirname(cache))
            subprocess.run([flatc, "--python", "-o", tmp, SCHEMA], check=True)
            try:
                os.rename(tmp, cache)
            except OSError:  # another process won the race
                shutil.rmtree(tmp, ignore_errors=True)
        sys.path.insert(0, cache)
        if _try_import() is None:
            raise ImportError(f"generated FlatBuffers code in {cache} does not import")
    return importlib.import_module("trajrt.fb")


def module(name):
    load_fb()
    return importlib.import_module(f"trajrt.fb.{name}")
