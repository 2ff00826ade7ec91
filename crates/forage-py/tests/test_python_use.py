"""Python as a Python user expects it: pictures (a notebook's SVG, snapshots,
an RGB array, the replay page), pickling, a scenario name wherever a
Scenario goes, seeds checked, tidy frames, and the forage command line run
from Python (`forage.cli`, `python -m forage`)."""

import io
import json
import pickle
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import forage
from forage.env import ForagingEnv


def delivered(sim):
    return sim.report()["mission"]["delivered"]


# Pictures ----------------------------------------------------------------


def test_a_simulation_shows_as_an_svg_with_its_time_and_deliveries():
    sim = forage.Simulation("e4-homogeneous", seed=2)
    sim.step(600)
    svg = sim._repr_svg_()
    root = ET.fromstring(svg)  # well-formed XML
    assert root.tag.endswith("svg")
    # The caption: the time as the step makes it and the deliveries so far.
    caption = f"t = {sim.time:.1f} s · {delivered(sim)}/54 delivered"
    assert caption in svg, svg[-600:]
    assert sim.snapshot("svg") == sim.snapshot() and sim.snapshot().startswith("<svg")
    assert caption not in sim.snapshot("svg", caption=False)
    # Not recording: no HTML, so the notebook shows the SVG.
    assert sim._repr_html_() is None


def test_snapshots_as_png_bytes_and_files(tmp_path):
    sim = forage.Simulation("e4-homogeneous", seed=1)
    sim.step(100)
    png = sim.snapshot("png", width=320)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width = int.from_bytes(png[16:20], "big")
    assert width == 320
    sim.snapshot(tmp_path / "a.svg")
    sim.snapshot(str(tmp_path / "a.png"), width=200)
    assert (tmp_path / "a.svg").read_text().startswith("<svg")
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match=r"a\.gif: a snapshot is written as \.svg or \.png"):
        sim.snapshot(tmp_path / "a.gif")
    with pytest.raises(ValueError, match="width must be between 64 and 8192 pixels, got 10"):
        sim.snapshot("png", width=10)
    with pytest.raises(TypeError, match='takes "svg", "png" or a path'):
        sim.snapshot(3)


def test_the_rgb_array_is_the_png_decoded():
    sim = forage.Simulation("e4-heterogeneous", seed=4)
    sim.step(50)
    img = sim.image(width=240)
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[1] == 240 and img.shape[2] == 3
    # The same picture as the PNG: the same size.
    png = sim.snapshot("png", width=240)
    h = int.from_bytes(png[20:24], "big")
    assert img.shape[0] == h
    # Not one colour: the arena, robots and pucks are drawn.
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 5


def test_the_environment_renders_rgb_arrays_and_gives_its_state():
    env = ForagingEnv("e4-homogeneous", render_mode="rgb_array", render_width=200)
    assert env.metadata["render_modes"] == ["rgb_array"]
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape[1:] == (200, 3)
    state = env.state()
    n, k = len(env.possible_agents), len(env.kinds)
    assert state.dtype == np.float32 and state.shape == (n * env.observation_size + k + 1,)
    # Nothing delivered and no time gone at the start.
    assert (state[-(k + 1):-1] == 1.0).all() and state[-1] == 0.0
    for _ in range(100):
        env.step({a: 0 for a in env.agents})
    state = env.state()
    sim = env.simulation
    p = sim.pucks()
    reds = p["kind"] == 0
    left = np.mean(p["state"][reds] != forage.PUCK_STATES.index("delivered"))
    assert state[-(k + 1)] == pytest.approx(left)
    assert state[-1] == pytest.approx(sim.time / sim.max_time)
    space = env.state_space()
    low = space["low"] if isinstance(space, dict) else space.low
    assert low.shape == state.shape
    assert ForagingEnv("e4-homogeneous").render() is None
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array', got 'human'"):
        ForagingEnv("e4-homogeneous", render_mode="human")


def test_a_recording_is_the_replay_forage_run_records(tmp_path, cli):
    sim = forage.Simulation("e4-homogeneous", seed=5)
    sim.record(tmp_path / "py.replay")
    report = sim.run()
    code, _, err = cli("run", "e4-homogeneous", "--seed", "5", "--record", str(tmp_path / "cli.replay"))
    assert code == 0, err
    assert (tmp_path / "py.replay").read_bytes() == (tmp_path / "cli.replay").read_bytes()
    assert sim.replay() == (tmp_path / "cli.replay").read_bytes()
    assert report["mission"]["delivered"] == 54
    page = sim._repr_html_()
    assert page.startswith("<iframe srcdoc=") and "sandbox" in page
    forage.html(tmp_path / "py.replay", tmp_path / "page.html")
    text = (tmp_path / "page.html").read_text()
    assert text.startswith("<!") and "e4-homogeneous" in text
    assert forage.html(sim) == forage.html(sim.replay())
    with pytest.raises(RuntimeError, match="recording already"):
        sim.record()
    with pytest.raises(ValueError, match="every must be at least 1"):
        forage.Simulation("e4-homogeneous").record(every=0)
    (tmp_path / "bad.replay").write_bytes(b"not a replay")
    with pytest.raises(ValueError, match="bad.replay"):
        forage.html(tmp_path / "bad.replay")


# Pickling ----------------------------------------------------------------


def test_a_scenario_pickles_through_its_toml():
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"robots.count": 5})
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and hash(back) == hash(sc)
    assert back.to_toml() == sc.to_toml() and back.name == sc.name
    assert len(forage.Simulation(back).robots()["id"]) == 5
    assert forage.Simulation(back).run() == forage.Simulation(sc).run()


def test_a_simulation_pickles_mid_run_and_goes_on_identically():
    sim = forage.Simulation("e4-homogeneous", seed=9)
    sim.step(700)
    sim.inject("add_puck", kind="green", x=10.0, y=10.0)
    sim.step(300)
    copy = pickle.loads(pickle.dumps(sim))
    assert copy.steps == sim.steps == 1000 and copy.seed == 9
    for column in ("x", "y", "heading", "state"):
        assert (copy.robots()[column] == sim.robots()[column]).all()
    assert copy.run() == sim.run()


def test_a_simulation_with_a_python_allocator_says_how_to_pickle_instead():
    sc = forage.Scenario.builtin("e4-homogeneous").with_overrides({"allocation.strategy": "python"})

    class First:
        def choose(self, robot, candidates):
            return 0

    sim = forage.Simulation(sc, allocator=First())
    with pytest.raises(TypeError, match="pickle the Scenario and the seed instead"):
        pickle.dumps(sim)


# Names, seeds, frames ----------------------------------------------------


def test_a_name_or_path_wherever_a_scenario_goes(root):
    assert forage.Simulation("e4-homogeneous").run() == forage.Simulation(forage.Scenario.builtin("e4-homogeneous")).run()
    path = root / "scenarios" / "e4-homogeneous.toml"
    if path.exists():
        assert forage.Simulation(path).scenario.name == "e4-homogeneous"
    with pytest.raises(forage.ScenarioError, match="no-such-mission"):
        forage.Simulation("no-such-mission")
    with pytest.raises(TypeError, match="expected a forage.Scenario, a scenario file's path or a built-in scenario's name, got int"):
        forage.Simulation(3)


@pytest.mark.parametrize("bad", [-1, 2**64, -(2**70)])
def test_seeds_out_of_range_are_a_value_error_naming_the_range(bad):
    with pytest.raises(ValueError, match=r"a seed is an int in 0\.\.=18446744073709551615 \(0 to 2\*\*64 - 1\), got " + str(bad)):
        forage.Simulation("e4-homogeneous", seed=bad)


def test_seeds_are_whole_numbers():
    assert forage.Simulation("e4-homogeneous", seed=np.uint64(2**64 - 1)).seed == 2**64 - 1
    assert forage.Simulation("e4-homogeneous", seed=np.int32(4)).seed == 4
    for bad in (1.5, True, "3"):
        with pytest.raises(TypeError, match="a seed is an int in"):
            forage.Simulation("e4-homogeneous", seed=bad)


def test_robot_and_puck_frames_use_categoricals_and_missing_values():
    import pandas as pd

    sim = forage.Simulation("e4-heterogeneous", seed=3)
    sim.step(400)
    r, rf = sim.robots(), sim.robots_frame()
    assert isinstance(rf["state"].dtype, pd.CategoricalDtype)
    assert list(rf["state"].cat.categories) == sim.state_names
    assert list(rf["state"].astype(str)) == [sim.state_names[s] for s in r["state"]]
    assert list(rf["carrying"].isna()) == list(r["carrying"] < 0)
    assert list(rf["carrying"].dropna()) == list(r["carrying"][r["carrying"] >= 0])
    pf = sim.pucks_frame()
    assert list(pf["state"].cat.categories) == list(forage.PUCK_STATES)
    assert list(pf["kind"].astype(str)) == [sim.kinds[k] for k in sim.pucks()["kind"]]
    assert pf["robot"].isna().sum() == (sim.pucks()["robot"] < 0).sum()


# The command line ----------------------------------------------------------


def test_the_command_line_from_python_is_the_forage_command(cli):
    r = forage.cli(["run", "e4-homogeneous", "--seed", "3", "--json"], capture=True)
    assert r.returncode == 0, r.stderr
    code, out, err = cli("run", "e4-homogeneous", "--seed", "3", "--json")
    assert json.loads(r.stdout) == json.loads(out)
    bad = forage.cli(["run", "no-such-mission"], capture=True)
    assert bad.returncode == 2 and "no-such-mission" in bad.stderr
    with pytest.raises(subprocess.CalledProcessError):
        forage.cli(["run", "no-such-mission"], capture=True, check=True)
    # `python -m forage`, which the wheel's `forage` script runs.
    m = subprocess.run([sys.executable, "-m", "forage", "--version"], capture_output=True, text=True)
    assert m.returncode == 0 and m.stdout.startswith("forage ")
    h = subprocess.run([sys.executable, "-m", "forage", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "Usage:" in h.stdout


def test_the_command_line_relays_into_a_replaced_stdout(monkeypatch):
    buf, errs = io.StringIO(), io.StringIO()
    monkeypatch.setattr(sys, "stdout", buf)
    monkeypatch.setattr(sys, "stderr", errs)
    r = forage.cli(["list"])
    assert r.returncode == 0
    assert "e4-homogeneous" in buf.getvalue()
