"""ament_python build of ngc_ros (also installable with pip into a plain venv)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'ngc_ros'

# (executable name, module:function). Each is installed to lib/ngc_ros/ by
# colcon (setup.cfg) and to the venv's bin/ by `pip install -e .`.
EXECUTABLES = [
    ('predictor', 'ngc_ros.cli.predictor_entry:main'),
    ('managed_predictor', 'ngc_ros.cli.predictor_entry:managed_main'),
    ('replay', 'ngc_ros.cli.replay:main'),
    ('record', 'ngc_ros.cli.record:main'),
    ('convert', 'ngc_ros.cli.convert:main'),
    ('train', 'ngc_ros.cli.train:main'),
    ('evaluate', 'ngc_ros.cli.evaluate:main'),
    ('bench', 'ngc_ros.cli.bench:main'),
    ('demo', 'ngc_ros.cli.demo:main'),
]

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={PACKAGE: ['resources/*.pt', 'resources/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/params', glob('params/*.yaml')),
        (f'share/{PACKAGE}/models', glob(f'{PACKAGE}/resources/*.pt')),
        (f'share/{PACKAGE}/bags', ['bags/README.md']),
        *[(f'share/{PACKAGE}/{bag.rstrip("/")}', glob(f'{bag}*'))
          for bag in sorted(glob('bags/*/'))],
    ],
    # torch, onnxruntime and onnx are pinned in requirements.txt (package.xml names their
    # pip keys), not here: onnxruntime and onnxruntime-gpu are one module, and a
    # requirement on the CPU wheel would pull it in over a GPU install.
    install_requires=['setuptools', 'numpy', 'pyyaml', 'tqdm', 'threadpoolctl'],
    # ONNX Runtime on CUDA (device: cuda), in place of the CPU wheel: requirements-gpu.txt.
    extras_require={'test': ['pytest'], 'gpu': ['onnxruntime-gpu==1.30.0']},
    zip_safe=True,
    maintainer='ngc_ros developers',
    maintainer_email='ngc-ros@example.org',
    description='NGC network for joint human motion prediction and action '
                'recognition as a ROS 2 node, with offline MCAP replay.',
    license='BSD-3-Clause',
    entry_points={'console_scripts': [f'{n} = {t}' for n, t in EXECUTABLES]},
)
