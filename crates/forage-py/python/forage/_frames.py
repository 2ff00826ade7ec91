"""Tables for pandas: a simulation's numpy columns and the lab's CSV text as
DataFrames with the types a pandas user expects -- names as categoricals,
"none" as missing (NA), counts as integers, flags as bools."""

import io

import numpy as np


def _codes(codes, names):
    """Integer codes (-1 for none) as a pandas categorical of `names`."""
    import pandas as pd

    return pd.Categorical.from_codes(np.asarray(codes, dtype=np.int64), categories=list(names))


def _nullable(ids):
    """Ids with -1 for none as a nullable Int64 column (missing for none)."""
    import pandas as pd

    ids = np.asarray(ids, dtype=np.int64)
    return pd.arrays.IntegerArray(ids, ids < 0)


def robots_frame(columns, states, kinds):
    import pandas as pd

    df = pd.DataFrame(columns)
    df["state"] = _codes(columns["state"], states)
    df["speciality"] = _codes(columns["speciality"], kinds)
    for c in ("carrying", "target"):
        df[c] = _nullable(columns[c])
    return df


def pucks_frame(columns, states, kinds):
    import pandas as pd

    df = pd.DataFrame(columns)
    df["kind"] = _codes(columns["kind"], kinds)
    df["state"] = _codes(columns["state"], states)
    for c in ("robot", "home"):
        df[c] = _nullable(columns[c])
    return df


def _read(text, **kw):
    import pandas as pd

    if not text:
        return pd.DataFrame()
    return pd.read_csv(io.StringIO(text), **kw)


def lab_frames(runs, robots, robot_states, series):
    """The lab's CSV text (runs.csv, robots.csv, robot_states.csv,
    series.csv) as DataFrames with those columns: `finished` a bool, an
    empty cell (a run's missing completion time) NaN, the FSA `state` of
    robot_states a categorical in the machine's order."""
    import pandas as pd

    r = _read(runs, dtype={"key": str, "scenario": str})
    if "finished" in r:
        r["finished"] = r["finished"].astype(bool)
    if "completion_time_s" in r:
        r["completion_time_s"] = r["completion_time_s"].astype(float)
    states = _read(robot_states, dtype={"key": str, "state": str})
    if "state" in states:
        # The categories in the order the runs list them (the FSA's order).
        order = list(dict.fromkeys(states["state"]))
        states["state"] = pd.Categorical(states["state"], categories=order)
    return r, _read(robots, dtype={"key": str}), states, _read(series, dtype={"key": str})
