"""The type stubs: they match the extension module (mypy's stubtest), and
a typed user script using the public API type-checks (mypy)."""

import pathlib
import shutil
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("mypy")

HERE = pathlib.Path(__file__).resolve().parent


def run_mypy(*args, cwd):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd)


def test_the_stubs_match_the_extension_module(tmp_path):
    r = run_mypy("mypy.stubtest", "forage._forage", "--ignore-missing-stub", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_typed_script_type_checks_and_a_wrong_one_does_not(tmp_path):
    good = tmp_path / "good.py"
    good.write_text(textwrap.dedent('''
        import forage
        sc: forage.Scenario = forage.Scenario.builtin("e4-homogeneous")
        sim = forage.Simulation(sc, seed=3)
        ran: int = sim.step(10)
        t: float = sim.time
        svg: str = sim.snapshot("svg")
        png: bytes = sim.snapshot("png")
        names: list[str] = forage.builtins()
    '''))
    r = run_mypy("mypy", "--strict", "--no-incremental", str(good), cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = tmp_path / "bad.py"
    bad.write_text('import forage\nt: str = forage.Simulation("e4-homogeneous").time\n')
    r = run_mypy("mypy", "--no-incremental", str(bad), cwd=tmp_path)
    assert r.returncode == 1 and 'Incompatible types in assignment (expression has type "float", variable has type "str")' in r.stdout
