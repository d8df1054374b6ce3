"""What every key=value command shares: parsing its arguments and running it, a bad input being one
line on stderr and exit status 1."""

from __future__ import annotations

import difflib
import json
import os
import signal
import sys
import threading

from omegaconf import OmegaConf

from ..common.errors import UsageError


def parse_key_values(argv: list[str], keys: set[str], usage: str) -> dict:
    """Command-line key=value arguments as a plain dict; an UsageError naming the first one that
    is not key=value or not one of `keys`."""
    malformed = [a for a in argv if "=" not in a]
    if malformed:
        raise UsageError(f"{malformed[0]!r} is not key=value ({usage.splitlines()[0]})")
    args = OmegaConf.to_container(OmegaConf.from_dotlist(argv))
    unknown = sorted(set(args) - keys)
    if unknown:
        key = unknown[0]
        typed = next((a.split("=", 1)[1] for a in argv if a.split("=", 1)[0] == key), None)
        value = typed if typed is not None else repr(args[key])  # as typed, not as parsed
        close = difflib.get_close_matches(key, sorted(keys), n=1)
        hint = f"did you mean {close[0]}? " if close else ""
        raise UsageError(f"{key}={value} is not a key ({hint}keys: {sorted(keys)})")
    return args


def run_command(argv: list[str] | None, usage: str, body) -> None:
    """A key=value command: --help prints `usage`; `body(argv)`'s result is printed as JSON; an
    UsageError is one line on stderr and exit status 1 (its traceback with HYDRA_FULL_ERROR=1)."""
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help", "help") for a in argv):
        print(usage)
        return
    main_thread = threading.current_thread() is threading.main_thread()
    # SIGTERM as Ctrl-C: the command stops the same way, its unfinished outputs removed
    previous = signal.signal(signal.SIGTERM, _raise_interrupt) if main_thread else None
    try:
        result = body(argv)
    except KeyboardInterrupt:
        name = _INTERRUPTED.pop() if _INTERRUPTED else "SIGINT"
        print(f"stopped by {name}: nothing half-written is left; run it again to redo it", file=sys.stderr)
        raise SystemExit(128 + signal.Signals[name].value) from None
    except UsageError as error:
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(f"error: {error}", file=sys.stderr)
        raise SystemExit(1) from None
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    print(json.dumps(result))


_INTERRUPTED: list[str] = []


def _raise_interrupt(signum, frame):
    _INTERRUPTED.append(signal.Signals(signum).name)
    raise KeyboardInterrupt
