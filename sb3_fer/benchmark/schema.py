"""What the files of a benchmark directory hold, defined once for the side that writes and the side that reads them.

The directory itself, its paths, locks and runs, is :class:`sb3_fer.benchmark.results_dir.ResultsDir`. Its files:

    results.csv      RESULT_COLUMNS: one row per evaluation (the mean return of its episodes, wall seconds)
    diagnostics.csv  DIAGNOSTIC_COLUMNS: one row per evaluation and logger scalar, the scalar's mean
                     over the steps since the previous evaluation
    runs/<run>.json  SUMMARY_FIELDS, written when the run finishes

``<run>`` is the run id, ``<env>__<algo>__<buffer>__seed<k>``: :func:`run_id` makes it and :func:`parse_run_id`
reads it back; nothing else spells it. The writers (``ResultsDir``, :mod:`~sb3_fer.benchmark.execute`) and the
readers (:mod:`~sb3_fer.benchmark.results`, the report) import the columns from here, and the readers load the
CSV files with :func:`load_results` and :func:`load_diagnostics`. pandas is imported by those two only, so
that the writer's side stays free of it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    import pandas as pd

RESULTS_CSV = "results.csv"
DIAGNOSTICS_CSV = "diagnostics.csv"
RUN_KEY = ("env", "algo", "buffer", "seed")
ROW_KEY = (*RUN_KEY, "step")
RESULT_COLUMNS = (*ROW_KEY, "return", "wall")
DIAGNOSTIC_COLUMNS = (*ROW_KEY, "name", "value")
CSV_COLUMNS = {RESULTS_CSV: RESULT_COLUMNS, DIAGNOSTICS_CSV: DIAGNOSTIC_COLUMNS}

SUMMARY_FIELDS = (
    # The run's RunSpec (sb3_fer.benchmark.spec), field by field.
    *("env", "algo", "buffer", "seed", "n_timesteps", "eval_freq", "eval_episodes", "conf", "params", "critic_probe"),
    "run_id",
    "wall",  # seconds from start to end, resumes included
    "env_steps_per_second",  # over the seconds spent in learn()
    "last_evaluation_return",  # the mean return of the evaluation at the last step (not the report's final return)
    "learning_starts",  # the model's: steps of random actions before the first gradient step
    "params_sha256",  # of the final weights (sb3_fer.benchmark.execute.params_digest)
    "resumed_at",  # steps the run resumed at
    "settings",  # what defines its results, compared before a run is reused (sb3_fer.benchmark.provenance)
    "versions",  # python, CPU model and packages of the process that finished it (provenance.package_versions); noted
)
"""The keys of ``runs/<run>.json`` as written now. Runs of older versions lack some of them (``critic_probe``,
``learning_starts``, ``params_sha256``, ``resumed_at``, ``settings``, ``versions``): readers take each with
``.get``. Older runs also name ``last_evaluation_return`` ``final_return``, which is the report's name for the
mean of the last evaluations: :func:`summary_last_evaluation` reads either."""

_SEPARATOR = "__"
_SEED_PREFIX = "seed"


class ResultsError(ValueError):
    """Input that cannot be analysed (missing directory or file, malformed columns or rows)."""


class RunLabels(NamedTuple):
    """What a run id names, in :data:`RUN_KEY` order."""

    env: str
    algo: str
    buffer: str
    seed: int


def run_id(env: str, algo: str, buffer: str, seed: int | str) -> str:
    """The id of a run: the name of its summary and checkpoint folder and the label of its progress lines.

    Raises
    ------
    ValueError
        ``algo`` or ``buffer`` contains the separator ``__``, so that the id could not be parsed back.
    """
    for name, value in (("algo", algo), ("buffer", buffer)):
        if _SEPARATOR in str(value):
            raise ValueError(f"{name} {value!r} contains {_SEPARATOR!r}, which separates the parts of a run id")
    return _SEPARATOR.join((str(env), str(algo), str(buffer), f"{_SEED_PREFIX}{seed}"))


def parse_run_id(text: str) -> RunLabels:
    """The labels of a run id (:func:`run_id`'s inverse; an env id may itself contain ``__``).

    Raises
    ------
    ValueError
        ``text`` is not a run id.
    """
    parts = text.rsplit(_SEPARATOR, 3)
    seed = parts[-1].removeprefix(_SEED_PREFIX)
    if len(parts) != 4 or not all(parts) or not parts[-1].startswith(_SEED_PREFIX) or not seed.isdigit():
        raise ValueError(f"{text!r} is not a run id (<env>__<algo>__<buffer>__seed<k>)")
    return RunLabels(parts[0], parts[1], parts[2], int(seed))


def row_run_id(row: Mapping[str, object]) -> str:
    """The id of the run a CSV row (or a summary) belongs to."""
    return run_id(*(str(row[key]) for key in RUN_KEY))


def summary_last_evaluation(summary: Mapping[str, object]) -> float | None:
    """The mean return of the run's last evaluation: ``last_evaluation_return``, or ``final_return`` in the
    summaries written before it had its name; None when the summary has neither."""
    value = summary.get("last_evaluation_return", summary.get("final_return"))
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def summary_learning_starts(summary: Mapping[str, object]) -> int | None:
    """The run's ``learning_starts``: recorded in newer summaries, else its resolved hyperparameters' when they name it,
    else None (unknown: SB3's default applied, or the run predates recorded settings)."""
    value = summary.get("learning_starts")
    if value is None:
        settings = summary.get("settings")
        hyperparameters = settings.get("hyperparameters") if isinstance(settings, dict) else None
        value = hyperparameters.get("learning_starts") if isinstance(hyperparameters, dict) else None
    return int(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def _check_header(path: Path, columns: Sequence[str], expected: Sequence[str]) -> None:
    missing, unexpected = [c for c in expected if c not in columns], [c for c in columns if c not in expected]
    if missing or unexpected or len(columns) != len(expected):
        problems = [f"missing {', '.join(missing)}"] if missing else []
        problems += [f"unexpected {', '.join(unexpected)}"] if unexpected else []
        problems += [] if problems else ["repeated column names"]
        raise ResultsError(
            f"{path}: columns must be exactly {','.join(expected)} ({'; '.join(problems)}); got {','.join(columns)}"
        )


def read_results_csv(path: Path) -> tuple[pd.DataFrame, list[str]]:
    """Read and validate one ``results.csv``; a malformed last row (a write in progress) is dropped with a note.

    Parameters
    ----------
    path : Path
        The CSV file.

    Returns
    -------
    tuple of (pd.DataFrame, list of str)
        Typed rows (columns :data:`RESULT_COLUMNS`) and notes for the report.

    Raises
    ------
    ResultsError
        An empty or unparsable file, a header other than :data:`RESULT_COLUMNS` (naming the missing and the
        unexpected columns), or a malformed row before the last.
    """
    import numpy as np
    import pandas as pd

    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise ResultsError(f"{path} is empty (expected the header {','.join(RESULT_COLUMNS)})") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as error:
        raise ResultsError(f"{path}: {str(error).strip().splitlines()[0]}") from None
    columns = [str(column).strip() for column in raw.columns]
    _check_header(path, columns, RESULT_COLUMNS)
    raw.columns = columns
    text = raw[list(RESULT_COLUMNS)].apply(lambda column: column.str.strip())
    notes = []
    repeated_header = text.eq(list(RESULT_COLUMNS)).all(axis=1)
    if repeated_header.any():
        notes.append(f"{path}: skipped {int(repeated_header.sum())} repeated header line(s)")
        text = text[~repeated_header]
    numeric = ("seed", "step", "return", "wall")
    numbers = {column: pd.to_numeric(text[column], errors="coerce") for column in numeric}
    valid = (text[["env", "algo", "buffer"]] != "").all(axis=1)
    for values in numbers.values():
        valid &= np.isfinite(values.to_numpy(dtype=float))
    for column in ("seed", "step"):
        valid &= numbers[column].fillna(0.5) % 1 == 0
    valid &= numbers["step"].fillna(-1) >= 0
    invalid = np.flatnonzero(~valid.to_numpy())
    if invalid.size == 1 and invalid[0] == len(text) - 1:
        notes.append(f"{path}: dropped a malformed last row (still being written?): {','.join(text.iloc[-1])}")
    elif invalid.size:
        first = invalid[0]
        raise ResultsError(f"{path}: malformed data row {first + 1}: {','.join(text.iloc[first])}")
    keep = valid.to_numpy()
    frame = pd.DataFrame({column: text.loc[keep, column] for column in ("env", "algo", "buffer")})
    frame["seed"] = numbers["seed"][keep].astype(np.int64)
    frame["step"] = numbers["step"][keep].astype(np.int64)
    frame["return"] = numbers["return"][keep].astype(float)
    frame["wall"] = numbers["wall"][keep].astype(float)
    return frame.reset_index(drop=True), notes


def check_result_dirs(directories: Sequence[str | Path]) -> None:
    """Refuse an empty list, or a path that is not a directory with a ``results.csv``, naming it.

    Raises
    ------
    ResultsError
    """
    if not directories:
        raise ResultsError("give at least one result directory")
    for directory in map(Path, directories):
        if not directory.is_dir():
            raise ResultsError(f"{directory}: {'not a directory' if directory.exists() else 'no such directory'}")
        if not (directory / RESULTS_CSV).is_file():
            raise ResultsError(f"{directory} has no {RESULTS_CSV}")


def load_results(directories: Sequence[str | Path], finished_only: bool = False) -> tuple[pd.DataFrame, list[str]]:
    """Concatenate the ``results.csv`` of every directory and drop repeated ``(env, algo, buffer, seed, step)``.

    Parameters
    ----------
    directories : sequence of path-like
        Result directories (shards of one benchmark or separate benchmarks).
    finished_only : bool
        Keep only the rows of runs whose ``runs/<run>.json`` exists (drop runs still in progress).

    Returns
    -------
    tuple of (pd.DataFrame, list of str)
        Rows sorted by run and step, and notes (rows read per file, duplicates dropped).
    """
    import pandas as pd

    from sb3_fer.benchmark.results_dir import ResultsDir  # which imports the columns from here

    check_result_dirs(directories)
    frames, notes = [], []
    for order, directory in enumerate(map(Path, directories)):
        path = directory / RESULTS_CSV
        frame, file_notes = read_results_csv(path)
        if finished_only:
            finished = set()
            for stem in ResultsDir(directory).finished():
                try:
                    finished.add(tuple(parse_run_id(stem)))
                except ValueError:  # another file in runs/: not a run's summary
                    continue
            unfinished = ~pd.MultiIndex.from_frame(frame[list(RUN_KEY)]).isin(list(finished))
            if unfinished.any():
                file_notes.append(f"{path}: left out {int(unfinished.sum())} rows of unfinished runs")
            frame = frame[~unfinished]
        notes += [f"read {len(frame)} rows from {path}", *file_notes]
        frames.append(frame.assign(source=order))
    results = pd.concat(frames, ignore_index=True)
    if results.empty:
        raise ResultsError(f"no evaluation rows in {', '.join(map(str, directories))}")
    row_key = list(ROW_KEY)
    duplicated = results.duplicated(row_key, keep="first")
    if duplicated.any():
        conflicts = int((results.groupby(row_key)["return"].nunique() > 1).sum())
        note = f"dropped {int(duplicated.sum())} repeated (env, algo, buffer, seed, step) rows"
        if conflicts:
            note += f"; {conflicts} of those keys had different returns, the first (earliest DIR, file order) is kept"
        notes.append(note)
    results = results[~duplicated].drop(columns="source").sort_values(row_key, kind="stable")
    return results.reset_index(drop=True), notes


def load_diagnostics(directories: Sequence[str | Path]) -> pd.DataFrame:
    """Concatenate the ``diagnostics.csv`` of the directories that have one (an empty frame if none); repeated
    ``(env, algo, buffer, seed, step, name)`` rows keep the first.

    Raises
    ------
    ResultsError
        A header other than :data:`DIAGNOSTIC_COLUMNS`, naming the missing and the unexpected columns.
    """
    import pandas as pd

    frames = []
    for directory in map(Path, directories):
        path = directory / DIAGNOSTICS_CSV
        if not path.is_file():
            continue
        frame = pd.read_csv(path, skipinitialspace=True)
        _check_header(path, [str(column) for column in frame.columns], DIAGNOSTIC_COLUMNS)
        frames.append(frame[list(DIAGNOSTIC_COLUMNS)].dropna())
    if not frames:
        return pd.DataFrame(columns=list(DIAGNOSTIC_COLUMNS))
    merged = pd.concat(frames, ignore_index=True).drop_duplicates([*ROW_KEY, "name"], keep="first")
    return merged.astype({"seed": int, "step": int, "value": float})
