"""Point the ROS 2 wheels' CMake export files at this interpreter's include directories.

The PyPI wheels were built on a host whose Python lives in /opt/python/cp311-cp311; their
``share/*/cmake/*.cmake`` files name that host's include paths, and CMake's generate step fails
on paths that do not exist. Usage: ``python scripts/fix_wheel_cmake.py PREFIX``.
"""
import os
import pathlib
import re
import sys
import sysconfig

import numpy

# Any absolute path to a Python 3.11 include directory or to numpy's C headers.
PYTHON_INCLUDE = re.compile(r'[^";]*/include/python3\.11(?=[";])')
NUMPY_INCLUDE = re.compile(r'[^";]*/numpy/_core/include(?=[";])')


def main(prefix: str) -> int:
    """Rewrite the include paths under ``PREFIX/share``; print how many files changed.

    The numpy path is resolved through symlinks: CMake rejects exported include directories
    that lie inside the source tree, which the ``.venv`` link does.
    """
    python_include = sysconfig.get_paths()["include"]
    numpy_include = os.path.realpath(numpy.get_include())
    changed = 0
    for path in pathlib.Path(prefix, "share").glob("*/cmake/*.cmake"):
        text = path.read_text()
        fixed = NUMPY_INCLUDE.sub(numpy_include, PYTHON_INCLUDE.sub(python_include, text))
        if fixed != text:
            path.write_text(fixed)
            changed += 1
    if changed:
        print(f"[setup] fixed build-host include paths in {changed} CMake files")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
