"""Warnings as one plain line, ``notice: <message>``, for the command-line entry points."""
from __future__ import annotations

import sys
import warnings


def _notice(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"notice: {message}", file=sys.stderr if file is None else file)


def one_line_warnings() -> None:
    """Show every later warning of this process as one line ``notice: <message>`` on stderr, without
    the source location and line (which for a config check is a generated ``__init__``)."""
    warnings.showwarning = _notice
