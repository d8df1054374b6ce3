"""Atomic file output: write to a temporary file beside the target, then rename over it."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

CHECKPOINT = "checkpoint.pt"  #: the file a run saves itself in, in its folder


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call `write(tmp_path)`, then rename tmp_path to `path`: readers never see a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_json(path: str | Path, data) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(json.dumps(data, indent=2) + "\n"))


def write_csv(path: str | Path, header: list[str], rows: list[list]) -> Path:
    """A CSV file with a header row, written atomically; None cells are left empty."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    writer.writerows([["" if c is None else c for c in row] for row in rows])
    return atomic_write(path, lambda tmp: tmp.write_text(buffer.getvalue()))


def table_command(doc: str, text: Callable[[], str], argv: list[str] | None = None) -> str:
    """The main of a script that prints a table: `text()` is printed, and with `--out FILE` also
    written there atomically. `doc` is the script's docstring (its first line the --help)."""
    import argparse

    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", help="also write the table to this file")
    args = parser.parse_args(argv)
    body = text()
    print(body, end="")
    if args.out:
        atomic_write(args.out, lambda tmp: tmp.write_text(body))
    return body
