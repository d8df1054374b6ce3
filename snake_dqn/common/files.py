"""Atomic file output: write to a temporary file beside the target, then rename over it."""

from __future__ import annotations

import csv
import io
import json
import os
import uuid
from collections.abc import Callable
from pathlib import Path

CHECKPOINT = "checkpoint.pt"  #: the file a run saves itself in, in its folder


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call `write(tmp_path)`, then rename tmp_path to `path`: readers never see a partial file.
    The temporary file is made inside the `try`, under a fresh random name, so that an interrupt at
    any point (Ctrl-C between its creation and the cleanup's start included) leaves nothing behind;
    it gets the permissions an ordinary new file gets (0o666 less the umask)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:16]}{path.suffix}")
    try:
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            tmp = None  # not ours: left as it is
            raise
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if tmp is not None:
            tmp.unlink(missing_ok=True)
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
