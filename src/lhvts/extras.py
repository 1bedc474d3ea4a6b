"""The optional parts of lhvts and the packages they need, installed as pip extras so that the
main install stays lean: ``lhvts[parquet]`` (pyarrow: Parquet output files) and ``lhvts[dask]``
(dask.distributed: Monte Carlo on a Dask cluster, ``--scheduler``), ``lhvts[msis]`` (pymsis:
the NRLMSISE-00 atmosphere). ``lhvts[test]`` pulls all three.

A feature whose extra is missing is an InputError (exit 2) that names the extra and the pip
command, raised before any flight."""

from __future__ import annotations

import importlib.util

from lhvts.errors import InputError

EXTRAS = {
    "parquet": ("pyarrow", "Parquet files"),
    "dask": ("distributed", "a Dask cluster"),
    "msis": ("pymsis", "the NRLMSISE-00 atmosphere"),
}


def available(extra: str) -> bool:
    """True when the package of ``extra`` can be imported (without importing it)."""
    module = EXTRAS[extra][0]
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def require(extra: str, key: str, file: str | None = None) -> None:
    """InputError naming ``key`` (the option or argument that asked for the feature), the extra
    and the command that installs it, when the extra's package is not installed."""
    if not available(extra):
        module, what = EXTRAS[extra]
        raise InputError(f"needs the optional package {module!r} ({what}), which is not "
                         f"installed: install lhvts with its {extra!r} extra, "
                         f"pip install 'lhvts[{extra}]'",
                         file=file, key=key)
