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
    "Scenario",
    "ScenarioError",
    "Simulation",
    "builtins",
    "cli",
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


def _frames(texts):
    import pandas as pd

    return tuple(pd.read_csv(_io.StringIO(t)) for t in texts)


def run_many(scenario, seeds, threads=None, allocator=None):
    """Runs `scenario` once per seed, in parallel (the GIL is released).

    Each seed is the simulation seed, as `forage run --seed S` uses it.
    Returns two pandas DataFrames, `(runs, robots)`, with the columns of a
    sweep's runs.csv and robots.csv: one row per run (keys `NAME;seed=S`,
    `rep` and `seed` both S), one row per robot per run. Results do not
    depend on `threads` (None = one per core).

    With `allocation.strategy = "python"`, `allocator` is a factory (a
    class, or any callable without arguments) making a fresh allocator
    object for each run; those runs go one after the other in seed order.
    """
    return _frames(_forage.run_many_csv(scenario, [int(s) for s in seeds], threads, allocator))


def sweep(path, threads=None):
    """Runs a sweep file (docs/experiments.md) in full, in parallel.

    Returns `(runs, robots)` DataFrames with the rows `forage sweep PATH`
    writes to runs.csv and robots.csv, in the plan's order. Nothing is
    written to disk; use the forage command for resumable, sharded sweeps.
    """
    return _frames(_forage.sweep_csv(str(path), threads))
