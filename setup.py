"""Build of the one compiled part of unimanip: the A* shared library of motion/search.py.

All other metadata lives in pyproject.toml; this file only declares the C extension,
which pyproject.toml cannot express portably yet.

``motion/_astar.c`` is plain C (no Python headers): it is built as a shared library
named like an extension module (``unimanip/motion/_libastar<EXT_SUFFIX>``), which puts
it next to ``search.py`` in every install mode (wheel, editable), and loaded with
ctypes. ``optional=True``: without a C compiler the install still succeeds and
``unimanip.motion.search`` falls back to its pure-Python A* with one logged warning.
"""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class BuildCtypesLibrary(build_ext):
    """build_ext for ctypes libraries: no PyInit_* symbol, and optimised C99 flags."""

    def get_export_symbols(self, ext):
        # The default adds PyInit_<name>, which this library does not define; MSVC would
        # refuse to link. ctypes needs only the functions the source exports itself.
        return ext.export_symbols

    def build_extension(self, ext):
        if self.compiler.compiler_type == "msvc":
            ext.extra_compile_args = ["/O2"]
        else:
            ext.extra_compile_args = ["-O3", "-std=c99", "-Wall", "-fvisibility=hidden"]
        super().build_extension(ext)


setup(
    ext_modules=[
        Extension(
            "unimanip.motion._libastar",
            sources=["motion/_astar.c"],
            optional=True,
        )
    ],
    cmdclass={"build_ext": BuildCtypesLibrary},
)
