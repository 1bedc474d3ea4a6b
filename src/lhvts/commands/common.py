"""Checks shared by the commands, run before any compilation or flight so that bad options are
exit code 2 with one message, at once (not a traceback after minutes of flights)."""

from __future__ import annotations

from pathlib import Path

from lhvts.errors import InputError


def usable_out_dir(folder: Path | str, option: str = "--out") -> Path:
    """The output folder, created if needed; InputError when it is a file, lies under a file,
    or cannot be created."""
    folder = Path(folder)
    label = f"{option} {str(folder)!r}"
    if folder.exists() and not folder.is_dir():
        raise InputError("is an existing file, not a folder (give a folder for the output files)",
                         key=label)
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"cannot create the output folder: {str(parent)!r} is a file, "
                                 "not a folder", key=label)
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder: {exc.strerror or exc}", key=label) from None
    probe = folder / ".lhvts-write-test"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"cannot write into the output folder: {exc.strerror or exc}", key=label) from None
    return folder


def table_format(fmt: str | None) -> str:
    """The format of a study's per-flight table: ``fmt`` as given (``parquet`` needs the
    ``parquet`` extra: InputError if it is missing), else Parquet when pyarrow is installed and
    CSV when it is not."""
    from lhvts.extras import available, require
    if fmt is None:
        return "parquet" if available("parquet") else "csv"
    if fmt == "parquet":
        require("parquet", key="--format parquet")
    return fmt
