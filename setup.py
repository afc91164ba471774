# The Python package of ppos (src/ppos: checkpoints and policies in NumPy, the sweep tool
# ppos.sweep), for catkin_python_setup() in
# CMakeLists.txt: catkin relays it into devel space beside the generated ppos.msg and ppos.srv,
# and installs it into install space's dist-packages. Not for pip.
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["ppos", "ppos.sweep"], package_dir={"": "src"}))
