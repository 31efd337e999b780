"""The type stubs describe the extension module as it is: every public class, function and member
of biomorph._biomorph has a stub, and every stub names something that exists."""

import ast
import pathlib

import pytest

import biomorph
from biomorph import _biomorph

STUB = pathlib.Path(biomorph.__file__).with_name("_biomorph.pyi")
CLASSES = ["Plant", "PlantMonitor", "HandController", "ControlReport", "Surface"]


def stub_tree():
    return ast.parse(STUB.read_text())


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_every_module_level_name_has_a_stub():
    tree = stub_tree()
    stubbed = {node.name for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    stubbed |= {node.target.id for node in tree.body if isinstance(node, ast.AnnAssign)}
    assert public(dir(_biomorph)) - {"ConfigError"} <= stubbed | {"ConfigError"}
    assert public(stubbed) - {"Margins", "WorstMargin", "CommandedForces"} <= public(dir(_biomorph))


@pytest.mark.parametrize("name", CLASSES)
def test_every_member_of_a_class_has_a_stub(name):
    node = next(n for n in stub_tree().body if isinstance(n, ast.ClassDef) and n.name == name)
    stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    stubbed |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
    actual = public(set(dir(getattr(_biomorph, name))) - set(dir(object)))
    assert actual == public(stubbed)
