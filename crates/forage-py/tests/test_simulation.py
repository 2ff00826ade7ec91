"""forage.Simulation: stepping, numpy state checked against the report and
against itself, live changes as the viewer makes them, and the report
equal to `forage run --json`."""

import threading
import time

import numpy as np
import pytest

import forage


def test_report_equals_forage_run_json(cli_json):
    for name in ["e4-homogeneous", "e1-heterogeneous"]:
        sim = forage.Simulation(forage.Scenario.builtin(name))
        assert sim.run() == cli_json(name)
        assert sim.done and sim.end_reason == "all_delivered"
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous"), seed=7)
    sim.step(10**9)
    assert sim.report() == cli_json("e4-homogeneous", "--seed", "7")


def test_step_time_and_done():
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous"), seed=3)
    assert (sim.time, sim.steps, sim.done, sim.end_reason) == (0.0, 0, False, None)
    assert sim.step(25) == 25
    assert sim.steps == 25 and sim.time == pytest.approx(25 * sim.dt)
    ran = sim.step(10**9)
    assert sim.done and sim.step(5) == 0
    assert sim.steps == 25 + ran == sim.report()["mission"]["steps"]


def test_robot_and_puck_columns_agree_with_each_other_and_the_report():
    sim = forage.Simulation(forage.Scenario.builtin("e4-heterogeneous"), seed=2)
    x0, y0, x1, y1 = sim.arena
    grip = []
    for _ in range(30):
        sim.step(40)
        r, p = sim.robots(), sim.pucks()
        n, m = len(r["id"]), len(p["id"])
        assert all(len(v) == n for v in r.values()) and all(len(v) == m for v in p.values())
        assert (r["id"] == np.arange(n)).all() and (p["id"] == np.arange(m)).all()
        assert ((r["x"] >= x0) & (r["x"] <= x1) & (r["y"] >= y0) & (r["y"] <= y1)).all()
        assert ((r["state"] >= 0) & (r["state"] < len(sim.state_names))).all()
        # Who carries what, both ways round.
        carried = np.flatnonzero(p["state"] == forage.PUCK_STATES.index("carried"))
        assert sorted(r["carrying"][r["carrying"] >= 0]) == sorted(carried)
        for puck in carried:
            holder = p["robot"][puck]
            assert r["carrying"][holder] == puck
            # Held at the gripper: straight ahead of the carrier, always at the
            # same distance (robot radius + puck radius; E4's are all alike).
            dx, dy = p["x"][puck] - r["x"][holder], p["y"][puck] - r["y"][holder]
            off = (np.arctan2(dy, dx) - r["heading"][holder] + np.pi) % (2 * np.pi) - np.pi
            assert abs(off) < 1e-9
            grip.append(np.hypot(dx, dy))
        # A specialist only ever carries its own kind (E4 heterogeneous, switch = never).
        for robot in np.flatnonzero(r["carrying"] >= 0):
            assert p["kind"][r["carrying"][robot]] == r["speciality"][robot]
        delivered = p["state"] == forage.PUCK_STATES.index("delivered")
        assert ((p["home"] >= 0) == delivered).all()
        assert r["delivered"].sum() == delivered.sum()
        if sim.done:
            break
    assert len(grip) > 10 and max(grip) - min(grip) < 1e-9
    rep = sim.report()
    assert [rb["delivered"] for rb in rep["robots"]] == list(sim.robots()["delivered"])
    assert [rb["distance_m"] for rb in rep["robots"]] == pytest.approx(list(sim.robots()["distance_m"]))


def test_robots_are_numpy_arrays_of_fixed_types():
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous"))
    r = sim.robots()
    assert r["x"].dtype == np.float64 and r["state"].dtype == np.int64 and r["alive"].dtype == np.bool_
    assert (r["heading"] >= -np.pi).all() and (r["heading"] <= np.pi).all()


def test_inject_applies_the_viewers_changes():
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous"))
    sim.step(50)
    pucks = len(sim.pucks()["id"])
    sim.inject("add_puck", kind="green", x=2.0, y=2.0)
    sim.inject("add_puck", kind=0, x=3.0, y=2.0)
    p = sim.pucks()
    assert len(p["id"]) == pucks + 2
    assert list(p["kind"][-2:]) == [1, 0] and list(p["x"][-2:]) == [2.0, 3.0]
    sim.inject("fail_robot", robot=2)
    assert not sim.robots()["alive"][2]
    sim.inject("add_obstacle", centre=(13.0, 5.0), radius=0.5)
    rep = sim.run()
    assert rep["mission"]["pucks"] == pucks + 2
    assert rep["mission"]["failed_robots"] == 1


@pytest.mark.parametrize(
    "event, fields, error, message",
    [
        ("add_puck", dict(kind=7, x=1.0, y=1.0), ValueError, "there is no kind 7; kinds are 0 to 2"),
        ("add_puck", dict(kind="mauve", x=1.0, y=1.0), ValueError, "there is no kind `mauve`; kinds are red, green, blue"),
        ("add_puck", dict(kind=0, x=float("nan"), y=1.0), ValueError, "the puck position is not a number"),
        ("add_puck", dict(kind=0, x=-50.0, y=1.0), ValueError, "is outside the arena"),
        ("add_puck", dict(kind=0, x=1.0), TypeError, "add_puck needs kind, x and y"),
        ("add_obstacle", dict(min=(1.0, 1.0), max=(1.0, 3.0)), ValueError, "an obstacle must have a positive size and lie inside the arena"),
        ("add_obstacle", dict(centre=(1.0, 1.0)), TypeError, "add_obstacle needs min and max, or centre and radius"),
        ("fail_robot", dict(robot=99), ValueError, "robot 99"),
        ("fail_robot", dict(robot=1, x=2), TypeError, "fail_robot takes robot, not `x`"),
        ("explode", dict(), ValueError, "unknown event `explode`; expected add_puck, add_obstacle or fail_robot"),
    ],
)
def test_bad_changes_are_refused_and_change_nothing(event, fields, error, message):
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous"))
    sim.step(5)
    before = sim.pucks(), sim.robots()
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        sim.inject(event, **fields)
    after = sim.pucks(), sim.robots()
    for a, b in zip(before, after):
        assert a.keys() == b.keys() and all((a[k] == b[k]).all() for k in a)


def test_a_mission_out_of_time_takes_no_changes():
    sim = forage.Simulation(forage.Scenario.builtin("e4-homogeneous").with_overrides({"max_time": 5.0}))
    sim.run()
    assert sim.end_reason == "max_time"
    with pytest.raises(ValueError, match=r"the mission has ended \(max_time\); restart to run it again"):
        sim.inject("add_puck", kind=0, x=2.0, y=2.0)


def test_same_seed_same_run_on_any_thread_count():
    # 1100 robots: over the 1024 from which the per-robot pass uses threads.
    sc = forage.Scenario.builtin("scale-1000").with_overrides({"scale.robots": 1100, "max_time": 20.0})
    a = forage.Simulation(sc, seed=5, threads=1)
    b = forage.Simulation(sc, seed=5, threads=2)
    assert len(a.robots()["id"]) == 1100
    a.step(150)
    b.step(150)
    for k, v in a.robots().items():
        assert (v == b.robots()[k]).all(), k
    for k, v in a.pucks().items():
        assert (v == b.pucks()[k]).all(), k


def test_step_releases_the_gil():
    """Another Python thread makes progress while a long step runs."""
    sim = forage.Simulation(forage.Scenario.builtin("scale-1000").with_overrides({"max_time": 30.0}))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.perf_counter()
    sim.step(200)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(during) >= 3, (len(during), end - start)
