"""One bench at a time per results directory: an ``flock`` its bench holds for as long as it lives.

A second bench on a directory that another is writing would drop the rows the first appended since
its newest checkpoint (``ResultsDir.prune_unfinished``) and then train the same runs again beside it,
into the same checkpoint folders. So each bench takes, before it reads anything, an exclusive
``flock`` on ``.bench.lock`` in its results directory and, where checkpoints live elsewhere
(``--checkpoint-dir``), in its checkpoint folder too: two results directories of the same name under
one checkpoint root share that folder.

Invariants
----------
- The lock is the open file's, so it goes with the process however that ends (SIGKILL included):
  there is never a stale lock to clear by hand. The holder's pid and host are written into the file
  after it is locked, only to name the holder in the refusal.
- Taking it never waits: a bench that finds it held is refused at once (:class:`DirectoryInUse`).
- Readers take no lock (``bench --status``, ``sb3-fer report``); only a bench does. The runs a bench
  starts (spawned processes, Ray tasks) run under its lock and take none themselves.
"""

from __future__ import annotations

import contextlib
import os
import socket
from collections.abc import Iterator, Sequence
from pathlib import Path

LOCK_NAME = ".bench.lock"


class DirectoryInUse(ValueError):
    """Another live bench holds the lock of a results directory or of its checkpoint folder."""


@contextlib.contextmanager
def held_exclusively(folders: Sequence[tuple[str, Path]]) -> Iterator[None]:
    """Hold ``FOLDER/.bench.lock`` of every ``(what, FOLDER)`` (``what`` names it in the refusal) until the
    block ends; refuse with :class:`DirectoryInUse` if another process holds any of them."""
    import fcntl  # POSIX only, as the CSV lock: only a bench needs it

    with contextlib.ExitStack() as stack:
        for what, folder in folders:
            folder.mkdir(parents=True, exist_ok=True)
            stream = stack.enter_context(open(folder / LOCK_NAME, "a+"))
            try:
                fcntl.flock(stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                stream.seek(0)
                holder = stream.read().strip() or "a process that has not written its pid yet"
                raise DirectoryInUse(
                    f"{what} {folder} is in use by another sb3-fer bench ({holder}): let it finish or stop it "
                    "(it checkpoints on SIGTERM), or give another directory"
                ) from None
            stream.truncate(0)
            stream.write(f"pid {os.getpid()} on {socket.gethostname()}")
            stream.flush()
        yield
