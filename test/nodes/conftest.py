"""Fixtures shared by the node tests."""
import pytest


@pytest.fixture
def h(graph):
    """Yield the module's harness cleared for one test; its nodes must survive the test."""
    nodes, harness = graph
    harness.clear()
    yield harness
    assert nodes.alive(), nodes.output()
