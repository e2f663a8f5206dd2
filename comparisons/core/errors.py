"""The error types the ``xval`` command line maps to exit codes (``docs/comparisons.md``)."""

from __future__ import annotations

import signal


class InputError(ValueError):
    """Bad input to the comparisons (a file, an option, an output folder); the message names it. Exit 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C's KeyboardInterrupt so that every writer cleans up;
    ``xval`` exits 143 (128 + SIGTERM) for it, 130 for SIGINT."""

    signum = signal.SIGTERM


def interrupt_exit_code(exc: BaseException) -> int:
    """128 + the signal number: 130 for Ctrl-C (SIGINT), 143 for SIGTERM."""
    return 128 + int(getattr(exc, "signum", signal.SIGINT))


def raise_terminated(signum: int, frame: object) -> None:
    """A signal handler for SIGTERM (install it with ``signal.signal(signal.SIGTERM, raise_terminated)``)."""
    raise Terminated(f"terminated by signal {signum}")
