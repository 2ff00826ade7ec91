"""forage from Python: multi-robot multi-foraging simulations.

    import forage
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"robots.count": 8})
    sim = forage.Simulation(sc, seed=1)
    sim.step(100)
    sim.robots()["x"]          # numpy columns, one entry per robot
    sim.run()["mission"]       # the report, as `forage run --json` prints it

Many runs come back as pandas DataFrames with the columns of the forage
command's runs.csv / robots.csv: `run_many(scenario, seeds)` and
`sweep(path)`. An allocator written in Python is any object with
`choose(robot, candidates) -> index | None` (docs/python.md);
`forage.env.ForagingEnv` is a PettingZoo-style environment. A Simulation
draws itself in a notebook; `forage.cli([...])` runs the forage command
line, which the wheel also installs as the `forage` command.
"""

import io as _io
import os as _os
import subprocess as _subprocess
import sys as _sys
import threading as _threading

from ._forage import (  # noqa: F401  (the public names)
    PUCK_STATES,
    Scenario,
    ScenarioError,
    Simulation,
    __version__,
    builtins,
    html,
)
from . import _forage

__all__ = [
    "PUCK_STATES",
    "Results",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "builtins",
    "cli",
    "compare",
    "html",
    "run_many",
    "sweep",
]


def _scenario_from_pickle(text, origin):
    return Scenario.from_toml(text, name=origin)


def _simulation_from_pickle(state):
    import warnings

    # The live changes are made again; their warnings were shown the first time.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return Simulation._restore(state)


def _own_stream(stream, fd):
    """Whether `stream` writes straight to file descriptor `fd` (a terminal or
    a file), as opposed to a notebook's or a test's replacement."""
    original = _sys.__stdout__ if fd == 1 else _sys.__stderr__
    try:
        return stream is original and stream.fileno() == fd
    except (AttributeError, OSError, ValueError):
        return False


def cli(args, *, capture=False, check=False, cwd=None):
    """Runs the forage command line, e.g. `forage.cli(["run", "e4-homogeneous",
    "--summary"])`, in a child process (`python -m forage ARGS`: the same
    program as the `forage` command), and returns a
    `subprocess.CompletedProcess` with its `returncode` (0 success, 1 a
    run-time failure, 2 bad input).

    With `capture=True` its stdout and stderr come back as text in the
    result; otherwise they go where this process's do -- into the notebook
    cell in Jupyter. `check=True` raises `subprocess.CalledProcessError` on a
    non-zero status. A child process, so Ctrl-C (or a notebook's interrupt)
    stops the command and never the interpreter.
    """
    command = [_sys.executable, "-m", "forage", *[_os.fspath(a) for a in args]]
    if capture:
        return _subprocess.run(command, capture_output=True, text=True, check=check, cwd=cwd)
    if _own_stream(_sys.stdout, 1) and _own_stream(_sys.stderr, 2):
        return _subprocess.run(command, check=check, cwd=cwd)
    # A notebook or a captured stream: relay the output as it comes.
    with _subprocess.Popen(
        command, stdout=_subprocess.PIPE, stderr=_subprocess.PIPE, text=True, cwd=cwd, bufsize=1
    ) as child:

        def relay(src, dst):
            for line in src:
                dst.write(line)
                dst.flush()

        err = _threading.Thread(target=relay, args=(child.stderr, _sys.stderr), daemon=True)
        err.start()
        try:
            relay(child.stdout, _sys.stdout)
            err.join()
            status = child.wait()
        except BaseException:
            child.kill()
            raise
    if check and status != 0:
        raise _subprocess.CalledProcessError(status, command)
    return _subprocess.CompletedProcess(command, status)


class Results:
    """The tables of many runs, as tidy pandas DataFrames with the columns of
    the forage command's CSV files (docs/data.md):

    - `runs`: one row per run (runs.csv); `finished` is False and
      `completion_time_s` NaN for a run that did not deliver every puck;
    - `robots`: one row per robot per run (robots.csv);
    - `robot_states`: seconds per robot per FSA state (robot_states.csv),
      `state` a categorical;
    - `series`: the time series of every run (series.csv), empty unless the
      scenario sets `output.every`.

    `runs, robots = result` still unpacks, as the older tuple did.
    """

    def __init__(self, runs, robots, robot_states, series, ranking=None, tests=None):
        self.runs = runs
        self.robots = robots
        self.robot_states = robot_states
        self.series = series
        #: `compare` only: each block's arms best first, and the paired tests.
        self.ranking = ranking
        self.tests = tests

    def __iter__(self):
        return iter((self.runs, self.robots))

    def __repr__(self):
        return (
            f"<forage.Results: {len(self.runs)} runs, {len(self.robots)} robot rows, "
            f"{len(self.robot_states)} robot-state rows, {len(self.series)} series rows>"
        )


def _results(texts):
    from . import _frames as frames

    return Results(*frames.lab_frames(*texts))


class _Progress:
    """A tqdm bar on stderr for many runs, when tqdm is installed and stderr
    is a terminal; else nothing (`progress=False` turns it off, True forces
    it when tqdm is there)."""

    def __init__(self, wanted):
        self.bar = None
        self.tqdm = None
        if wanted is False:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return
        if wanted is None and not (hasattr(_sys.stderr, "isatty") and _sys.stderr.isatty()):
            return
        self.tqdm = tqdm

    def __call__(self, done, total):
        if self.tqdm is None:
            return
        if self.bar is None:
            self.bar = self.tqdm(total=total, unit="run", desc="forage")
        self.bar.update(done - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _with_progress(progress, call):
    bar = _Progress(progress)
    try:
        return call(bar if bar.tqdm is not None else None)
    finally:
        bar.close()


def run_many(scenario, seeds, threads=None, allocator=None, progress=None):
    """Runs `scenario` (a Scenario, a file's path or a built-in's name) once
    per seed, in parallel (the GIL is released).

    Each seed is the simulation seed, as `forage run --seed S` uses it (an
    int in 0..=2**64-1). Returns a `Results` with the `runs`, `robots`,
    `robot_states` and `series` DataFrames of a sweep's CSV files: one row
    per run (keys `NAME;seed=S`, `rep` and `seed` both S). Results do not
    depend on `threads` (None = one per core). A progress bar shows when
    tqdm is installed and stderr is a terminal (`progress=False`: never).

    With `allocation.strategy = "python"`, `allocator` is a factory (a
    class, or any callable without arguments) making a fresh allocator
    object for each run; those runs go one after the other in seed order.
    """
    return _results(
        _with_progress(progress, lambda p: _forage.run_many_csv(scenario, list(seeds), threads, allocator, p))
    )


def sweep(base, vary=None, seeds=None, threads=None, set=None, zip=None, name=None, progress=None):
    """Runs a parameter sweep in full, in parallel, and returns a `Results`.

    Mesa-style: `forage.sweep("e4-homogeneous", vary={"robots.count": [2, 4,
    8]}, seeds=range(20))` is the sweep file with those keys
    (docs/experiments.md): `base` a scenario (a Scenario, a file's path or a
    built-in's name, or a list of them), `vary` every combination of the
    listed values (dotted scenario fields), `zip` lists taken in pairs,
    `set` fixed overrides, `seeds` a count (replicates 1..=N) or the
    replicate numbers (each run's seed is derived from its key, as in a
    sweep file). Or `forage.sweep("my-sweep.toml")`: a sweep file itself,
    when no other key is given.

    The rows are exactly what `forage sweep` writes, in the plan's order.
    Nothing is written to disk; use the forage command for resumable,
    sharded sweeps. Progress as for `run_many`.
    """
    if vary is None and seeds is None and set is None and zip is None and name is None:
        return _results(_with_progress(progress, lambda p: _forage.sweep_csv(_os.fspath(base), threads, p)))
    import tempfile

    with tempfile.TemporaryDirectory(prefix="forage-sweep-") as tmp:
        bases = base if isinstance(base, (list, tuple)) else [base]
        written = []
        for i, b in enumerate(bases):
            if isinstance(b, Scenario):
                # A Scenario object is written where the sweep can read it.
                path = _os.path.join(tmp, f"{i}-{b.name}.toml")
                with open(path, "w", encoding="utf-8") as f:
                    f.write(b.to_toml())
                written.append(path)
            else:
                written.append(_os.fspath(b))
        fields = {"base": written if isinstance(base, (list, tuple)) else written[0]}
        if name is not None:
            fields["name"] = str(name)
        if seeds is not None:
            fields["seeds"] = seeds if isinstance(seeds, int) else [int(s) for s in seeds]
        for key, value in (("set", set), ("vary", vary), ("zip", zip)):
            if value is not None:
                fields[key] = {k: (list(v) if key != "set" and not isinstance(v, (str, bytes)) else v) for k, v in dict(value).items()}
        return _results(
            _with_progress(
                progress,
                lambda p: _forage.sweep_fields_csv(fields, "sweep(...)", _os.getcwd(), threads, p),
            )
        )


def _scenario_path(scenario, tmp):
    """A path or name the lab can read for `scenario`: a Scenario object is
    written into `tmp` first."""
    if isinstance(scenario, Scenario):
        path = _os.path.join(tmp, f"{scenario.name}.toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(scenario.to_toml())
        return path
    return _os.fspath(scenario)


def compare(scenario, strategies=None, reps=20, claims=None, teams=None, threads=None, progress=None):
    """`forage compare` from Python: allocation strategies side by side on
    `scenario` (a Scenario, a file's path or a built-in's name), each run
    `reps` times on common seeds (paired by replicate), crossed with
    `claims` values and team sizes `teams` when given.

    Returns a `Results` whose `ranking` DataFrame lists each block's arms
    best first (`mean`, `sd`, `ci_lo`, `ci_hi` of the measure, `finished`
    runs out of `runs`) and whose `tests` DataFrame holds every pair's two
    tests by the paired policy: finishing (`only_a_finished`,
    `only_b_finished`, McNemar's `finishing_p`) and time on the pairs where
    both finished (`diff` = a - b with `ci_lo`/`ci_hi`, `a_better`,
    `b_better`, `ties`, Wilcoxon's `time_p`), each p also Holm-adjusted
    over every test of the comparison (`*_p_holm`): the numbers of `forage
    compare`'s report; `runs`, `robots`,
    `robot_states` and `series` as for `sweep`. Runs that did not finish
    are censored, never averaged as finished (docs/experiments.md).
    """
    import tempfile

    import pandas as pd

    with tempfile.TemporaryDirectory(prefix="forage-compare-") as tmp:
        texts = _with_progress(
            progress,
            lambda p: _forage.compare_csv(
                _scenario_path(scenario, tmp),
                list(strategies or []),
                list(claims or []),
                [int(n) for n in (teams or [])],
                int(reps),
                threads,
                p,
            ),
        )
    res = _results(texts[:4])
    res.ranking = pd.read_csv(_io.StringIO(texts[4]), dtype={"block": str, "arm": str})
    res.tests = pd.read_csv(_io.StringIO(texts[5]), dtype={"block": str, "a": str, "b": str})
    return res
