# The package's Python client (python/maglev_bench: `from maglev_bench import Bench`), installed
# by catkin_python_setup() beside the generated message modules (maglev_bench.msg, .srv).
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["maglev_bench"], package_dir={"": "python"}))
