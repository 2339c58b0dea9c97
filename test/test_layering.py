"""The layers of DESIGN.md, pinned by a static import check of every module.

Each module is parsed (ast, nothing imported or run), and every ``import`` and
``from ... import`` in it, at any depth (also inside functions and ``TYPE_CHECKING``
blocks), is checked against the rules: model, data, core and pipeline import no rclpy;
the pipeline reaches ROS messages only through msg_adapters; msg_adapters imports no
torch (nor ngc_ros); bags imports no node.
"""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: Packages of ROS message types (interfaces): only msg_adapters and the ROS-facing
#: layers may import them.
ROS_MESSAGE_PACKAGES = ('builtin_interfaces', 'diagnostic_msgs', 'geometry_msgs',
                        'rcl_interfaces', 'rosgraph_msgs', 'std_msgs', 'trajectory_msgs',
                        'visualization_msgs')
#: (package whose modules are checked, imported modules it must not use, why).
RULES = [
    ('ngc_ros.model', ('rclpy', *ROS_MESSAGE_PACKAGES), 'the model is torch only'),
    ('ngc_ros.data', ('rclpy', *ROS_MESSAGE_PACKAGES), 'data is numpy only'),
    ('ngc_ros.core', ('rclpy', *ROS_MESSAGE_PACKAGES), 'the core is ROS-free'),
    ('ngc_ros.pipeline', ('rclpy', *ROS_MESSAGE_PACKAGES),
     'the pipeline is ROS-free: messages only through msg_adapters'),
    ('msg_adapters', ('torch', 'ngc_ros'), 'adapters convert messages, no model'),
    ('ngc_ros.bags', ('ngc_ros.node',), 'bags run the pipeline, not the node'),
]


def imported_modules(source: str) -> set[str]:
    """Every module name an import statement in ``source`` names (absolute imports)."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f'{node.module}.{alias.name}' for alias in node.names)
    return names


def violations(source: str, forbidden: tuple[str, ...]) -> list[str]:
    """The imports in ``source`` of a forbidden module or of anything inside one."""
    return sorted(name for name in imported_modules(source)
                  if any(name == f or name.startswith(f'{f}.') for f in forbidden))


def modules_of(package: str) -> list[Path]:
    """Every .py file of ``package`` (dotted name), sub-packages included."""
    folder = REPO.joinpath(*package.split('.'))
    assert folder.is_dir(), folder
    return sorted(folder.rglob('*.py'))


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
])
def test_the_checker_finds_violations(source, forbidden, expected):
    """The checker itself: it must be able to fail, and not on look-alike names."""
    assert violations(source, forbidden) == expected


def test_a_violating_module_fails_its_layer(tmp_path):
    """A synthetic pipeline module that imports rclpy is caught by the pipeline's rule."""
    module = tmp_path / 'bad_pipeline_module.py'
    module.write_text('"""Violates the pipeline layer."""\nfrom rclpy.qos import QoSProfile\n')
    [(_, forbidden, _)] = [rule for rule in RULES if rule[0] == 'ngc_ros.pipeline']
    assert violations(module.read_text(), forbidden) == ['rclpy.qos', 'rclpy.qos.QoSProfile']
