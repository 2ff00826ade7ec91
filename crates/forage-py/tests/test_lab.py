"""run_many and sweep: pandas DataFrames with the forage command's rows."""

import pandas as pd
import pandas.testing as pdt
import pytest

import forage


def test_sweep_gives_the_rows_of_forage_sweeps_csvs(cli, root, tmp_path):
    sweep = tmp_path / "small.toml"
    sweep.write_text(
        'name = "small"\nbase = ["e4-homogeneous", "e4-heterogeneous"]\nseeds = 2\n'
        '[vary]\nrobots.count = [3, 4]\nallocation.claims = ["global", "none"]\n'
    )
    runs, robots = forage.sweep(sweep, threads=2)
    code, _, err = cli("sweep", str(sweep), "--out", str(tmp_path / "out"))
    assert code == 0, err
    pdt.assert_frame_equal(runs, pd.read_csv(tmp_path / "out" / "runs.csv"))
    pdt.assert_frame_equal(robots, pd.read_csv(tmp_path / "out" / "robots.csv"))
    assert len(runs) == 2 * 2 * 2 * 2
    assert len(robots) == runs["robots"].sum()
    assert list(runs.columns[:6]) == ["key", "scenario", "robots.count", "allocation.claims", "rep", "seed"]


def test_run_many_rows_are_forage_runs_with_those_seeds(cli_json):
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"robots.count": 4})
    runs, robots = forage.run_many(sc, [3, 1, 2], threads=2)
    assert list(runs["seed"]) == [3, 1, 2] and list(runs["rep"]) == [3, 1, 2]
    assert list(runs["key"]) == ["e4-homogeneous;seed=3", "e4-homogeneous;seed=1", "e4-homogeneous;seed=2"]
    for row in runs.itertuples():
        m = cli_json("e4-homogeneous", "--set", "robots.count=4", "--seed", str(row.seed))["mission"]
        assert row.completion_time_s == m["completion_time_s"]
        assert row.delivered == m["delivered"] and row.end_reason == m["end_reason"]
        assert row.distance_m == m["distance_m"]
    assert len(robots) == 3 * 4
    assert list(robots.columns) == [
        "key", "robot", "speciality", "foraging_time_s", "delivered", "distance_m", "interference_s",
        "proximity_s", "conflicts", "claims", "abandoned", "messages", "failed",
    ]
    one, _ = forage.run_many(sc, [3], threads=1)
    pdt.assert_frame_equal(one, runs.iloc[:1])


def test_sweep_errors_name_the_file(tmp_path):
    sweep = tmp_path / "bad.toml"
    sweep.write_text('name = "bad"\nbase = "e4-homogeneous"\nseeds = 2\n[vary]\nrobots.count = [0]\n')
    with pytest.raises(forage.ScenarioError, match="robots.count: must be at least 1"):
        forage.sweep(sweep)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        forage.run_many(forage.Scenario.builtin("e4-homogeneous"), [1], threads=0)


class Nearest:
    """MaxPriority in Python (see test_allocator.py)."""

    def choose(self, robot, candidates):
        return min(range(len(candidates)), key=lambda i: (candidates[i]["distance"], candidates[i]["puck"]))


def test_run_many_with_a_python_allocator_factory():
    base = forage.Scenario.builtin("e4-homogeneous").with_overrides({"robots.count": 4})
    py = base.with_overrides({"allocation.strategy": "python"})
    made = []

    def factory():
        made.append(Nearest())
        return made[-1]

    runs, robots = forage.run_many(py, [2, 5], allocator=factory)
    assert len(made) == 2  # a fresh object per run
    want_runs, want_robots = forage.run_many(base, [2, 5])
    pdt.assert_frame_equal(runs, want_runs)
    pdt.assert_frame_equal(robots, want_robots)
    with pytest.raises(ValueError, match='allocator= is for scenarios with allocation.strategy = "python"'):
        forage.run_many(base, [1], allocator=Nearest)

    class Boom:
        def choose(self, robot, candidates):
            raise ZeroDivisionError("in choose")

    with pytest.raises(ZeroDivisionError, match="in choose"):
        forage.run_many(py, [1], allocator=Boom)


def test_unfinished_runs_are_marked_and_have_no_completion_time(cli_json):
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"max_time": 100.0})
    runs, _ = forage.run_many(sc, [1, 2])
    assert runs["finished"].dtype == bool and not runs["finished"].any()
    assert runs["completion_time_s"].isna().all()
    assert list(runs["end_time_s"]) == [100.0, 100.0]
    m = cli_json("e4-homogeneous", "--set", "max_time=100")["mission"]
    assert m["finished"] is False and m["completion_time_s"] is None and m["end_time_s"] == 100.0
    done, _ = forage.run_many("e4-homogeneous", [1])
    assert done["finished"].all() and done["completion_time_s"].notna().all()


def test_run_many_takes_a_name_and_checks_its_seeds():
    runs, _ = forage.run_many("e4-homogeneous", [4])
    assert list(runs["seed"]) == [4] and runs["scenario"][0] == "e4-homogeneous"
    with pytest.raises(ValueError, match=r"a seed is an int in 0\.\.=18446744073709551615"):
        forage.run_many("e4-homogeneous", [1, -1])


def test_a_sweep_given_as_keys_is_the_sweep_file_with_those_keys(cli, tmp_path):
    res = forage.sweep(
        "e4-homogeneous",
        vary={"robots.count": [2, 3]},
        seeds=[1, 2],
        set={"max_time": 150.0, "output.every": 50.0},
        threads=2,
        progress=False,
    )
    sweep = tmp_path / "same.toml"
    sweep.write_text(
        'name = "e4-homogeneous"\nbase = "e4-homogeneous"\nseeds = [1, 2]\n'
        '[set]\nmax_time = 150.0\n"output.every" = 50.0\n[vary]\n"robots.count" = [2, 3]\n'
    )
    code, _, err = cli("sweep", str(sweep), "--out", str(tmp_path / "out"))
    assert code == 0, err
    out = tmp_path / "out"
    for frame, name in [(res.runs, "runs"), (res.robots, "robots"), (res.series, "series")]:
        want = pd.read_csv(out / f"{name}.csv")
        pdt.assert_frame_equal(frame.drop(columns=["key"]), want.drop(columns=["key"]), check_dtype=False)
    states = pd.read_csv(out / "robot_states.csv")
    assert isinstance(res.robot_states["state"].dtype, pd.CategoricalDtype)
    assert list(res.robot_states["state"].astype(str)) == list(states["state"])
    assert list(res.robot_states["seconds"]) == list(states["seconds"])
    # Each robot's states add up to its time in the mission (150 s here).
    per_robot = res.robot_states.groupby(["key", "robot"], observed=True)["seconds"].sum()
    assert per_robot.round(6).eq(150.0).all()
    assert len(res.runs) == 4 and list(res.runs["robots.count"]) == [2, 2, 3, 3]
    # A Scenario object as the base, and the older tuple unpacking.
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"max_time": 150.0})
    runs, robots = forage.sweep(sc, vary={"robots.count": [2]}, seeds=1, progress=False)
    assert len(runs) == 1 and len(robots) == 2
    with pytest.raises(forage.ScenarioError, match="robots.count"):
        forage.sweep("e4-homogeneous", vary={"robots.count": [0]}, seeds=1)


def test_a_progress_bar_counts_the_runs(monkeypatch):
    tqdm = pytest.importorskip("tqdm")
    seen = []

    class Bar:
        def __init__(self, total, **kw):
            self.total, self.n = total, 0
            seen.append(self)

        def update(self, k):
            self.n += k

        def close(self):
            pass

    monkeypatch.setattr("tqdm.auto.tqdm", Bar)
    forage.run_many("e4-homogeneous", [1, 2, 3], progress=True)
    assert len(seen) == 1 and seen[0].total == 3 and seen[0].n == 3
    seen.clear()
    forage.run_many("e4-homogeneous", [1], progress=False)
    assert not seen


def test_compare_gives_the_ranking_and_tests_of_forage_compare(cli, tmp_path):
    res = forage.compare("e4-homogeneous", strategies=["max_priority", "random"], reps=4, progress=False)
    assert list(res.ranking.columns) == [
        "block", "robots", "measure", "rank", "arm", "runs", "finished", "mean", "sd", "ci_lo", "ci_hi",
    ]
    assert sorted(res.ranking["arm"]) == ["max_priority", "random"] and list(res.ranking["rank"]) == [1, 2]
    assert len(res.tests) == 1 and set(res.tests[["a", "b"]].iloc[0]) == {"max_priority", "random"}
    # The ranking's means are the runs' own completion times (all finished).
    for row in res.ranking.itertuples():
        times = res.runs.loc[res.runs["arm"] == row.arm, "completion_time_s"]
        assert row.finished == row.runs == 4 == len(times)
        assert row.mean == pytest.approx(times.mean())
    # The same numbers as the forage command's report.
    code, out, err = cli("compare", "e4-homogeneous", "--strategies", "max_priority,random", "--reps", "4")
    assert code == 0, err
    best = res.ranking.iloc[0]
    assert best.arm in out and f"{best['mean']:.1f}" in out
    t = res.tests.iloc[0]
    # All four pairs finished: no finishing test, the time test on 4 pairs.
    assert t.pairs == t.both_finished == 4 and t.only_a_finished == t.only_b_finished == 0
    assert pd.isna(t.finishing_p)
    assert t.a_better + t.b_better + t.ties == 4
    assert 0.0 <= t.time_p <= t.time_p_holm <= 1.0
    # diff is a - b over the paired runs.
    rep_times = {
        arm: res.runs.loc[res.runs["arm"] == arm].set_index("rep")["completion_time_s"] for arm in (t.a, t.b)
    }
    assert t["diff"] == pytest.approx((rep_times[t.a] - rep_times[t.b]).mean())
