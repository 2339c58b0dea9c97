"""The layers of DESIGN.md as data, and a static import scan that checks and draws them.

Nothing here imports the modules it looks at: each file is parsed with ``ast`` and
every ``import`` / ``from ... import`` in it, at any depth (inside functions and
``TYPE_CHECKING`` blocks too), is read, and so is every lazy name: a string that is a
``package.module:attribute`` reference of ngc_ros or msg_adapters (what ``importlib`` would
load later) counts as an import of that module, so a layer cannot name a higher one even
as text. ``test/unit/repo/test_layering.py`` pins the rules
and checks that ``docs/architecture.md`` shows the current counts;
``python -m ngc_ros.layering --doc --png docs/architecture.png`` rewrites them and the
layer picture.
"""
from __future__ import annotations

import argparse
import ast
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: Packages of ROS message types (interfaces): only msg_adapters and the ROS-facing
#: layers may import them.
ROS_MESSAGE_PACKAGES = ('builtin_interfaces', 'diagnostic_msgs', 'geometry_msgs',
                        'rcl_interfaces', 'rosgraph_msgs', 'std_msgs', 'trajectory_msgs',
                        'visualization_msgs')
#: The layers from the bottom up as far as the one-way rules go: each may import only
#: those before it (msg_adapters, beside them, has its own rule).
_STACK = ('model', 'data', 'core', 'pipeline', 'node', 'bags', 'training', 'evaluation',
          'bench', 'cli')


def _above(layer: str) -> tuple[str, ...]:
    """The ngc_ros layers above ``layer`` in _STACK, which it must not import."""
    return tuple(f'ngc_ros.{name}' for name in _STACK[_STACK.index(layer) + 1:])


#: (package whose modules are checked, imported modules it must not use, why).
RULES: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ('ngc_ros.model', ('rclpy', *ROS_MESSAGE_PACKAGES), 'the model is torch only'),
    ('ngc_ros.data', ('rclpy', *ROS_MESSAGE_PACKAGES), 'data is numpy only'),
    ('ngc_ros.core', ('rclpy', *ROS_MESSAGE_PACKAGES), 'the core is ROS-free'),
    ('ngc_ros.pipeline', ('rclpy', *ROS_MESSAGE_PACKAGES),
     'the pipeline is ROS-free: messages only through msg_adapters'),
    ('msg_adapters', ('torch', 'ngc_ros'), 'adapters convert messages, no model'),
    ('ngc_ros.bags', ('ngc_ros.node',), 'bags run the pipeline, not the node'),
    # Nothing imports upwards: the lower layers know none of the layers that use them.
    ('ngc_ros.model', _above('model'), 'the model is the bottom layer'),
    ('ngc_ros.data', _above('data'), 'data is below every other layer'),
    ('ngc_ros.core', _above('core'), 'the core knows only model and data'),
    ('ngc_ros.pipeline', _above('pipeline'), 'the pipeline knows no shell, bag or CLI'),
    ('ngc_ros.node', ('ngc_ros.bags', 'ngc_ros.cli', 'ngc_ros.bench', 'ngc_ros.training',
                      'ngc_ros.evaluation'), 'the node is a thin shell on the pipeline'),
    ('ngc_ros.bags', _above('bags'), 'bags know no training, evaluation, bench or CLI'),
    ('ngc_ros.training', _above('training'),
     'training builds windows and fits models; comparing them is evaluation\'s job'),
    ('ngc_ros.evaluation', _above('evaluation'), 'evaluation knows no bench or CLI'),
    ('ngc_ros.bench', _above('bench'), 'the measurements know no CLI'),
)
#: Every layer (the second part of a module name under ngc_ros, or msg_adapters)
#: and the outside libraries the picture shows.
LAYERS = ('cli', 'node', 'bags', 'bench', 'training', 'evaluation', 'pipeline',
          'msg_adapters', 'core', 'data', 'model')
EXTERNAL = ('rclpy', 'torch')


#: A lazy name: ``module:attribute`` of ngc_ros or msg_adapters, as a string.
_LAZY_NAME = re.compile(r'((?:ngc_ros|msg_adapters)(?:\.\w+)*):(\w+)')


def imported_modules(source: str) -> set[str]:
    """Every module name an import statement in ``source`` names (absolute imports), and
    every module a lazy name (a ``module:attribute`` string) names."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if (isinstance(node, ast.Constant) and isinstance(node.value, str)
                and (lazy := _LAZY_NAME.fullmatch(node.value))):
            names.update((lazy[1], f'{lazy[1]}.{lazy[2]}'))
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f'{node.module}.{alias.name}' for alias in node.names)
    return names


def violations(source: str, forbidden: tuple[str, ...]) -> list[str]:
    """The imports in ``source`` of a forbidden module or of anything inside one."""
    return sorted(name for name in imported_modules(source)
                  if any(name == f or name.startswith(f'{f}.') for f in forbidden))


def modules_of(package: str, root: Path = REPO) -> list[Path]:
    """Every .py file of ``package`` (dotted name) under ``root``, sub-packages included."""
    folder = root.joinpath(*package.split('.'))
    if not folder.is_dir():
        raise FileNotFoundError(f'no package folder {folder}')
    return sorted(folder.rglob('*.py'))


def layer_of(module: str) -> str | None:
    """The layer (or outside library of EXTERNAL) a dotted module name belongs to."""
    parts = module.split('.')
    if parts[0] == 'ngc_ros' and len(parts) > 1 and parts[1] in LAYERS:
        return parts[1]
    if parts[0] in ('msg_adapters', *EXTERNAL):
        return parts[0]
    return None


@dataclass(frozen=True)
class LayerGraph:
    """Modules and lines per layer, and how many modules of one layer import another."""

    modules: Counter
    lines: Counter
    edges: Counter          # (importing layer, imported layer) -> importing modules


def layer_graph(root: Path = REPO) -> LayerGraph:
    """Scan ``root``'s ngc_ros and msg_adapters packages into a LayerGraph."""
    modules, lines, edges = Counter(), Counter(), Counter()
    for path in modules_of('ngc_ros', root) + modules_of('msg_adapters', root):
        dotted = '.'.join(path.relative_to(root).with_suffix('').parts)
        layer = layer_of(dotted)
        if layer is None:           # ngc_ros/__init__.py and this module
            continue
        source = path.read_text()
        modules[layer] += 1
        lines[layer] += len(source.splitlines())
        targets = {layer_of(name) for name in imported_modules(source)} - {None, layer}
        edges.update((layer, target) for target in targets)
    return LayerGraph(modules, lines, edges)


def counts_table(graph: LayerGraph) -> str:
    """Markdown table: modules and lines per layer, and the layers each one imports."""
    rows = ['| layer | modules | lines | imports (modules that do) |', '|---|---:|---:|---|']
    for layer in LAYERS:
        imports = ', '.join(f'{b} ({n})' for (a, b), n in sorted(graph.edges.items())
                            if a == layer)
        rows.append(f'| {layer} | {graph.modules[layer]} | {graph.lines[layer]} | '
                    f'{imports or "-"} |')
    rows.append(f'| **all** | {sum(graph.modules.values())} | '
                f'{sum(graph.lines.values())} | |')
    return '\n'.join(rows)


#: Where each box sits in the picture (x, y): callers on top, the model at the bottom.
_PLACES = {'cli': (3.0, 5.0), 'node': (0.5, 4.0), 'bags': (2.0, 4.0), 'bench': (3.5, 4.0),
           'training': (5.0, 4.0), 'evaluation': (6.3, 4.0), 'pipeline': (1.2, 3.0),
           'msg_adapters': (-0.4, 2.3), 'core': (2.4, 2.0), 'data': (5.6, 2.0),
           'model': (3.8, 1.0), 'rclpy': (-0.4, 4.9), 'torch': (3.8, 0.1)}
#: The two data paths, as the layers a message passes through in order.
DATA_PATHS = (
    ('live: PoseArray -> trajectory', '#d62728',
     ('rclpy', 'node', 'msg_adapters', 'pipeline', 'core', 'model', 'pipeline',
      'msg_adapters', 'node', 'rclpy')),
    ('offline replay: bag -> output bag', '#1f77b4',
     ('bags', 'msg_adapters', 'pipeline', 'core', 'model', 'pipeline', 'bags')),
)


def plot_layers(graph: LayerGraph, path: Path) -> None:
    """PNG: a box per layer (modules / lines), grey arrows for imports, the data paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 7))
    for (a, b), n in graph.edges.items():
        ax.annotate('', xy=_PLACES[b], xytext=_PLACES[a], zorder=1,
                    arrowprops={'arrowstyle': '-|>', 'color': '0.75',
                                'lw': 0.6 + 0.25 * min(n, 8), 'shrinkA': 22, 'shrinkB': 22})
    for index, (label, colour, layers) in enumerate(DATA_PATHS):
        offset = 0.09 * (index * 2 - 1)
        xs = [_PLACES[layer][0] + offset for layer in layers]
        ys = [_PLACES[layer][1] + offset for layer in layers]
        ax.plot(xs, ys, color=colour, lw=2.2, alpha=0.8, zorder=2, label=label)
    for layer, (x, y) in _PLACES.items():
        text = (layer if layer in EXTERNAL
                else f'{layer}\n{graph.modules[layer]} modules, {graph.lines[layer]} lines')
        ax.text(x, y, text, ha='center', va='center', fontsize=9, zorder=3,
                bbox={'boxstyle': 'round', 'fc': '#f2f2f2' if layer in EXTERNAL else 'white',
                      'ec': '0.3'})
    ax.legend(loc='lower right', fontsize=9, title='data paths (in order)')
    ax.set_title('ngc_ros layers: who imports whom (grey; width ~ importing modules)')
    ax.set_xlim(-1.3, 7.2)
    ax.set_ylim(-0.4, 5.5)
    ax.axis('off')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


#: The lines around the current counts table in docs/architecture.md.
DOC_MARKERS = ('<!-- layering: current counts (python -m ngc_ros.layering --doc) -->',
               '<!-- /layering -->')
ARCHITECTURE_DOC = REPO / 'docs' / 'architecture.md'


def doc_table(text: str) -> str:
    """The counts table between :data:`DOC_MARKERS` in ``text``; ValueError if absent."""
    start, end = DOC_MARKERS
    if start not in text or end not in text:
        raise ValueError(f'no {start} ... {end} section')
    return text.split(start, 1)[1].split(end, 1)[0].strip()


def with_doc_table(text: str, table: str) -> str:
    """``text`` with the table between :data:`DOC_MARKERS` replaced by ``table``."""
    old = doc_table(text)
    start = text.index(DOC_MARKERS[0])
    head, tail = text[:start], text[start:]
    return head + tail.replace(old, table, 1)


def main(argv: list[str] | None = None) -> int:
    """Print the counts table; optionally write the layer picture and the doc's table."""
    parser = argparse.ArgumentParser(prog='python -m ngc_ros.layering', description=__doc__)
    parser.add_argument('--root', type=Path, default=REPO,
                        help='checkout to scan (default: this one)')
    parser.add_argument('--png', type=Path, help='also draw the layers here')
    parser.add_argument('--doc', action='store_true',
                        help=f'also rewrite the current counts in {ARCHITECTURE_DOC.name} '
                             '(the table a unit test compares with this scan)')
    args = parser.parse_args(argv)
    graph = layer_graph(args.root)
    table = counts_table(graph)
    print(table)
    if args.png is not None:
        plot_layers(graph, args.png)
    if args.doc:
        doc = args.root / 'docs' / 'architecture.md'
        doc.write_text(with_doc_table(doc.read_text(), table))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
