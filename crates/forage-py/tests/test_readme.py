"""The README's Python example runs exactly as written."""

import contextlib
import io
import re


def test_the_readme_example_runs(root):
    text = (root / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 2, "README.md has the Getting started block and the From Python block"
    example = blocks[1]
    assert len(example.strip().splitlines()) == 5
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example, "README.md", "exec"), {})
    lines = out.getvalue().strip().splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("100.0")  # 1000 steps of 0.1 s
    assert float(lines[1]) > 0


def test_the_readme_first_plot_runs(root):
    import pandas as pd

    text = (root / "README.md").read_text()
    example = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    assert "forage.sweep(" in example
    env = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example, "README.md", "exec"), env)
    runs = env["res"].runs
    assert len(runs) == 3 * 5 and sorted(set(runs["robots.count"])) == [2, 4, 6]
    # What it prints: per team size, the share finished and the mean of the
    # finished runs' completion times.
    printed = out.getvalue()
    for n, rows in runs.groupby("robots.count"):
        done = rows[rows.finished]
        assert f"{rows.finished.mean():.1f}" in printed or str(rows.finished.mean()) in printed
        if len(done):
            assert done.completion_time_s.notna().all()
    assert pd.isna(runs.loc[~runs.finished, "completion_time_s"]).all()
