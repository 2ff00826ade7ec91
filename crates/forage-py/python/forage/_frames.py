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
