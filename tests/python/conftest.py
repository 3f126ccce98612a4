"""Shared fixtures of the Python tests: the build's tools, generated surfaces, running tools."""
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

BIN_DIR = os.environ.get("HFDRACO_BIN_DIR", "")
MODELS_DIR = os.environ.get("HFDRACO_MODELS_DIR", "")


def tool(name):
    path = os.path.join(BIN_DIR, name)
    if not os.access(path, os.X_OK):
        pytest.fail("tool %s not found (HFDRACO_BIN_DIR=%r)" % (name, BIN_DIR))
    return path


def run(args):
    """Runs a command; fails the test with its output if it exits non-zero."""
    result = subprocess.run([str(a) for a in args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        pytest.fail("%s failed (%d):\n%s\n%s" % (" ".join(map(str, args)), result.returncode,
                                                 result.stdout, result.stderr))
    return result.stdout


def bumpy_sphere(n, seed=1):
    """n points on a bumpy unit sphere (Fibonacci lattice, jittered), with unit normals of the
    sphere and colours from the position. Deterministic."""
    rng = np.random.default_rng(seed)
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5 ** 0.5) * i + rng.uniform(-0.2, 0.2, n)
    unit = np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)],
                    axis=1)
    radius = 1 + 0.05 * np.sin(4 * theta) * np.sin(3 * phi)
    points = (unit * radius[:, None]).astype(np.float32)
    colors = np.clip((unit * 0.5 + 0.5) * 255, 0, 255).astype(np.uint8)
    return points, unit.astype(np.float32), colors


@pytest.fixture(scope="session")
def surface():
    return bumpy_sphere(3000)


def model_path(name):
    path = os.path.join(MODELS_DIR, name)
    if not os.path.exists(path):
        pytest.skip("model %s not found in %r (../shared/models absent)" % (name, MODELS_DIR))
    return path
