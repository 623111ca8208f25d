"""What the command-line entry points print besides their results: warnings as one plain line,
``notice: <message>``; an error in the user's input (a config, a path, a resume) as one line,
``<prog>: error: <message>``, with no traceback (``HYDRA_FULL_ERROR=1`` shows it); and no
third-party INFO lines (TorchRL's) through the progress bar."""
from __future__ import annotations

import contextlib
import logging
import os
import sys
import warnings

# what a config, schema, resume or input error raises: the message names the field or the file
USER_ERRORS = (ValueError, OSError)


def _notice(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"notice: {message}", file=sys.stderr if file is None else file)


def one_line_warnings() -> None:
    """Show every later warning of this process as one line ``notice: <message>`` on stderr, without
    the source location and line (which for a config check is a generated ``__init__``), and keep
    TorchRL's INFO lines (``Initialized LazyTensorStorage ...``) out of the output."""
    warnings.showwarning = _notice
    logging.getLogger("torchrl").setLevel(logging.WARNING)


def full_errors() -> bool:
    """Whether the user asked for tracebacks (``HYDRA_FULL_ERROR=1``, as Hydra reads it)."""
    return os.environ.get("HYDRA_FULL_ERROR") == "1"


@contextlib.contextmanager
def one_line_errors(prog: str, on_error=None):
    """Within the block, a :data:`USER_ERRORS` exception becomes ``<prog>: error: <message>`` on
    stderr and exit status 2, after ``on_error()`` (e.g. removing a run folder left empty);
    with :func:`full_errors` it propagates with its traceback."""
    try:
        yield
    except USER_ERRORS as err:
        if on_error is not None:
            on_error()
        if full_errors():
            raise
        print(f"{prog}: error: {err}", file=sys.stderr)
        raise SystemExit(2) from None
