"""Atomic file output: write to a temporary file beside the target, then rename over it."""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import uuid
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

CHECKPOINT = "checkpoint.pt"  #: the file a run saves itself in, in its folder


@contextmanager
def scratch_beside(path: Path, infix: str = "", folder: bool = False):
    """A new file (or folder) beside `path`, `.NAME.INFIX<random>`, yielded, and removed on leaving
    with whatever is left in it. It is made inside the `try` under a fresh random name, so that an
    interrupt at any moment (just after its creation included) leaves nothing behind; a name that is
    taken is refused (FileExistsError) and left as it is. A file gets the permissions an ordinary new
    file gets (0o666 less the umask)."""
    suffix = "" if folder else path.suffix
    scratch = path.with_name(f".{path.name}.{infix}{uuid.uuid4().hex[:16]}{suffix}")
    try:
        try:
            if folder:
                scratch.mkdir()
            else:
                os.close(os.open(scratch, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            scratch = None  # not ours
            raise
        yield scratch
    finally:
        if scratch is not None and folder:
            shutil.rmtree(scratch, ignore_errors=True)
        elif scratch is not None:
            scratch.unlink(missing_ok=True)


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call `write(tmp_path)`, then rename tmp_path to `path`: readers never see a partial file, and
    an interrupted or failed write leaves nothing (`scratch_beside`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with scratch_beside(path) as tmp:
        write(tmp)
        os.replace(tmp, path)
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
