"""Build hook for the one C extension: the native saturation kernel (symsup/symbolic/_saturation.c).

Everything else is declared in pyproject.toml.  The kernel calls CUDD through dd.cudd's shared object (looked
up at run time), so it needs only a C compiler and the Python headers; ``optional=True``: where it cannot be
built, the install still succeeds and the engine uses the pure-Python saturation (the reference).
"""
from setuptools import Extension, setup

setup(ext_modules=[Extension("symsup.symbolic._saturation", ["symsup/symbolic/_saturation.c"],
                             extra_compile_args=["-O2"], libraries=["dl"], optional=True)])
