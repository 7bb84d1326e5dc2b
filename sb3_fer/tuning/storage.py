"""Where a study of ``sb3-fer tune`` lives: an Optuna RDB storage (SQLite, PostgreSQL, ...) or a journal file.

Workers that share a study share its storage; those that start together race to create its tables,
and ``open_storage`` retries the loser rather than fail it. A URL in an error is shown without its
password.

A database storage records a heartbeat of every running trial (Optuna's, every
:data:`HEARTBEAT_INTERVAL` seconds), so that the trial of a worker that was killed (a time limit, the
end of a session) is marked failed by the next worker after :data:`GRACE_PERIOD` seconds instead of
staying "running" for ever. Optuna's journal storage keeps no heartbeat: there such a trial stays
running, and counts for nothing (``--study-trials`` counts finished trials only).
"""

from __future__ import annotations

import time
import warnings
from typing import Any

HEARTBEAT_INTERVAL = 60
GRACE_PERIOD = 300  # beyond a trial's slowest evaluation, during which no heartbeat is missed anyway


def open_storage(url: str) -> Any:
    """An Optuna storage: an RDB URL (``sqlite:///file.db``, ``postgresql://...``) or a journal ``*.log`` path.

    Raises
    ------
    ValueError
        ``url`` is neither, or the database cannot be opened (the URL shown without its password).
    """
    from pathlib import Path

    import optuna
    from optuna.storages.journal import JournalFileBackend, JournalStorage
    from sqlalchemy.exc import IntegrityError, OperationalError, ProgrammingError, SQLAlchemyError

    if url.endswith(".log") and "://" not in url:
        Path(url).parent.mkdir(parents=True, exist_ok=True)
        return JournalStorage(JournalFileBackend(url))
    if "://" not in url:
        raise ValueError(f"--storage {url!r} is neither a database URL (sqlite:///..., postgresql://...) nor a .log")
    # Workers on one SQLite file queue for its lock; wait for it rather than fail after 5 s.
    engine_kwargs = {"connect_args": {"timeout": 60}} if url.startswith("sqlite") else {}
    failure: Exception
    for attempt in range(4):
        try:
            with warnings.catch_warnings():  # the heartbeat is "experimental" in Optuna, and chosen knowingly
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return optuna.storages.RDBStorage(
                    url, engine_kwargs=engine_kwargs, heartbeat_interval=HEARTBEAT_INTERVAL, grace_period=GRACE_PERIOD
                )
        except (IntegrityError, OperationalError, ProgrammingError) as error:
            # Workers starting together on a new database race to create Optuna's tables; the loser
            # fails on a duplicate, and finds the tables there when it tries again.
            failure = error
            time.sleep(0.2 * 2**attempt)
        except (SQLAlchemyError, ImportError, ValueError) as error:
            failure = error
            break
    message = str(failure).strip().splitlines()[0] if str(failure).strip() else type(failure).__name__
    raise ValueError(f"cannot open --storage {_hide_password(url)!r}: {message}")


def _hide_password(url: str) -> str:
    from sqlalchemy.engine import make_url

    try:
        return make_url(url).render_as_string(hide_password=True)
    except Exception:
        return url
