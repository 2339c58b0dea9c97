"""The layers of DESIGN.md, pinned by a static import check of every module.

Each module is parsed (ast, nothing imported or run; ``ngc_ros.layering``), and every
``import`` and ``from ... import`` in it, at any depth, is checked against the rules:
model, data, core and pipeline import no rclpy; the pipeline reaches ROS messages only
through msg_adapters; msg_adapters imports no torch (nor ngc_ros); bags imports no node;
and no layer imports one above it in the stack (model < data < core < pipeline < node <
bags < training < evaluation < bench < cli), so the layers form no cycle. A lazy name (a
``module:function`` string for importlib) counts as an import.
"""

from graphlib import TopologicalSorter

import pytest

from ngc_ros.layering import (
    ARCHITECTURE_DOC,
    DOC_MARKERS,
    REPO,
    RULES,
    counts_table,
    doc_table,
    layer_graph,
    layer_of,
    modules_of,
    violations,
    with_doc_table,
)


@pytest.mark.parametrize(('package', 'forbidden', 'why'), RULES,
                         ids=[rule[0] for rule in RULES])
def test_layer_imports(package, forbidden, why):
    found = {str(path.relative_to(REPO)): bad for path in modules_of(package)
             if (bad := violations(path.read_text(), forbidden))}
    assert found == {}, f'{why}: {found}'


@pytest.mark.parametrize(('source', 'forbidden', 'expected'), [
    ('import rclpy\n', ('rclpy',), ['rclpy']),
    ('from rclpy.node import Node\n', ('rclpy',), ['rclpy.node', 'rclpy.node.Node']),
    ('def f():\n    from geometry_msgs.msg import PoseArray\n', ('geometry_msgs',),
     ['geometry_msgs.msg', 'geometry_msgs.msg.PoseArray']),
    ('from ngc_ros import node\n', ('ngc_ros.node',), ['ngc_ros.node']),
    ('import ngc_ros.node.worker as w\n', ('ngc_ros.node',), ['ngc_ros.node.worker']),
    ('import rclpy_helpers\nfrom ngc_ros.nodes import x\n', ('rclpy', 'ngc_ros.node'), []),
    ('from msg_adapters.topics import PoseArray\n', ('geometry_msgs', 'rclpy'), []),
    # A lazy name (a ``module:function`` string for importlib) is an import too; a
    # mention in prose, or a metadata key that looks like a module, is not.
    ("BUILDER = 'ngc_ros.training.data_sources:h36m_data'\n", ('ngc_ros.training',),
     ['ngc_ros.training.data_sources', 'ngc_ros.training.data_sources.h36m_data']),
    ('def f():\n    return load("ngc_ros.evaluation.motion:evaluate_h36m")\n',
     ('ngc_ros.evaluation',),
     ['ngc_ros.evaluation.motion', 'ngc_ros.evaluation.motion.evaluate_h36m']),
    ('"""Built by ngc_ros.training.data_sources:h36m_data, see there."""\n'
     "KEY = 'ngc_ros.training'\n", ('ngc_ros.training',), []),
])
def test_the_checker_finds_violations(source, forbidden, expected):
    """The checker itself: it must be able to fail, and not on look-alike names."""
    assert violations(source, forbidden) == expected


def test_a_violating_module_fails_its_layer(tmp_path):
    """A synthetic pipeline module that imports rclpy is caught by the pipeline's rule."""
    module = tmp_path / 'bad_pipeline_module.py'
    module.write_text('"""Violates the pipeline layer."""\nfrom rclpy.qos import QoSProfile\n')
    forbidden = next(rule[1] for rule in RULES if rule[0] == 'ngc_ros.pipeline')
    assert violations(module.read_text(), forbidden) == ['rclpy.qos', 'rclpy.qos.QoSProfile']


def test_the_layer_graph_counts_a_tree_whose_imports_are_known(tmp_path):
    """Modules, lines and layer edges of a small synthetic checkout, counted by hand."""
    files = {
        'ngc_ros/__init__.py': '',
        'ngc_ros/model/net.py': 'import torch\nimport numpy\n',
        'ngc_ros/core/step.py': 'from ngc_ros.model.net import x\n\n\n',
        'ngc_ros/bags/replay.py': 'def f():\n    from ngc_ros.core import step\n'
                                  'from ngc_ros.bags import other\n',
        'ngc_ros/bags/other.py': 'import rclpy\n',
        'msg_adapters/cdr.py': '"""no imports"""\n',
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    graph = layer_graph(tmp_path)
    assert dict(graph.modules) == {'model': 1, 'core': 1, 'bags': 2, 'msg_adapters': 1}
    assert dict(graph.lines) == {'model': 2, 'core': 3, 'bags': 4, 'msg_adapters': 1}
    assert dict(graph.edges) == {('model', 'torch'): 1, ('core', 'model'): 1,
                                 ('bags', 'core'): 1, ('bags', 'rclpy'): 1}
    table = counts_table(graph)
    assert '| bags | 2 | 4 | core (1), rclpy (1) |' in table
    assert '| **all** | 5 | 10 | |' in table
    assert layer_of('ngc_ros.pipeline.tick') == 'pipeline' and layer_of('numpy') is None


@pytest.mark.parametrize(('package', 'source', 'expected'), [
    ('ngc_ros.core', 'from ngc_ros.pipeline.tick import PredictionPipeline\n',
     ['ngc_ros.pipeline.tick', 'ngc_ros.pipeline.tick.PredictionPipeline']),
    ('ngc_ros.model', 'import ngc_ros.data.windows\n', ['ngc_ros.data.windows']),
    ('ngc_ros.pipeline', 'def f():\n    from ngc_ros.node import worker\n',
     ['ngc_ros.node', 'ngc_ros.node.worker']),
    ('ngc_ros.core', 'from ngc_ros.model.runner import ModelRunner\n', []),
    ('ngc_ros.bags', 'from ngc_ros.training import trainer\n',
     ['ngc_ros.training', 'ngc_ros.training.trainer']),
    ('ngc_ros.training', 'from ngc_ros.evaluation.predictors import BASELINES\n',
     ['ngc_ros.evaluation.predictors', 'ngc_ros.evaluation.predictors.BASELINES']),
    ('ngc_ros.evaluation', 'import ngc_ros.bench.report\n', ['ngc_ros.bench.report']),
    ('ngc_ros.bench', 'def f():\n    import ngc_ros.cli.bench\n', ['ngc_ros.cli.bench']),
    ('ngc_ros.evaluation', 'from ngc_ros.training.recipe import TrainingConfig\n', []),
    ('ngc_ros.data', "PROTOCOL = 'ngc_ros.evaluation.motion:evaluate_h36m'\n",
     ['ngc_ros.evaluation.motion', 'ngc_ros.evaluation.motion.evaluate_h36m']),
])
def test_no_layer_imports_a_layer_above_it(package, source, expected):
    found = sorted({name for rule in RULES if rule[0] == package
                    for name in violations(source, rule[1])})
    assert found == expected


def test_the_layers_import_each_other_without_a_cycle():
    """The measured graph (every layer, msg_adapters and the outside libraries included)
    orders topologically: no layer reaches itself through others."""
    graph = layer_graph()
    dependencies: dict[str, set[str]] = {}
    for importer, imported in graph.edges:
        dependencies.setdefault(importer, set()).add(imported)
    order = list(TopologicalSorter(dependencies).static_order())   # CycleError on a cycle
    assert set(order) >= {'cli', 'node', 'core', 'model'}


def test_the_architecture_doc_shows_the_counts_of_this_checkout():
    """docs/architecture.md's "Now" table is what the scan counts (rewrite it with
    ``python -m ngc_ros.layering --doc`` after a change)."""
    assert doc_table(ARCHITECTURE_DOC.read_text()) == counts_table(layer_graph()), (
        'stale: run .venv/bin/python -m ngc_ros.layering --doc --png docs/architecture.png')


def test_the_doc_table_is_found_and_replaced_between_its_markers():
    start, end = DOC_MARKERS
    text = f'# t\n\n| old | table |\n\n{start}\n| old | table |\n{end}\nafter\n'
    assert doc_table(text) == '| old | table |'
    new = with_doc_table(text, '| new |')
    assert new == f'# t\n\n| old | table |\n\n{start}\n| new |\n{end}\nafter\n'
    with pytest.raises(ValueError, match='no <!-- layering'):
        doc_table('no markers here')
