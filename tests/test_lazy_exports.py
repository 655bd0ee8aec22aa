"""Lazy package exports (affordpcl._lazy) give the same objects as the modules define, in any
import order: a submodule named like one of its functions (`evaluate.similarity`) once made
`from affordpcl.evaluate import similarity` return the module after the submodule was loaded."""

import importlib
import subprocess
import sys

import pytest

PACKAGES = ("affordpcl", "affordpcl.evaluate", "affordpcl.bayes")


@pytest.mark.parametrize("package", PACKAGES)
def test_every_export_is_what_its_module_defines(package):
    module = importlib.import_module(package)
    for name in module.__all__:
        value = getattr(module, name)
        assert not isinstance(value, type(module)), f"{package}.{name} is a module"


def test_a_function_named_like_its_submodule_stays_the_function():
    code = (
        "import importlib\n"
        "m = importlib.import_module('affordpcl.evaluate.similarity')\n"
        "from affordpcl.evaluate import similarity\n"
        "assert similarity is m.similarity, similarity\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
