"""The calibration example's case edits (issue 25, item 4): what each run of the sweep gets is
the shipped drum with only the swept values changed, and tumble accepts it."""
import importlib.util
import pathlib
import tomllib

import tumble

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location(
    "calibrate_friction", ROOT / "examples" / "python" / "calibrate_friction.py")
calibrate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(calibrate)


def pairs(case):
    return {tuple(p["materials"]): p for p in case["pair"]}


def test_a_sweep_point_changes_only_the_swept_values():
    shipped = tomllib.loads(calibrate.CASE.read_text())
    edited = tomllib.loads(calibrate.case_text(0.3, 6.0))
    assert edited["simulation"]["duration"] == 6.0
    assert pairs(edited)[("glass", "glass")]["friction"] == 0.3
    assert "rolling" not in edited["model"]
    edited["simulation"]["duration"] = shipped["simulation"]["duration"]
    pairs(edited)[("glass", "glass")]["friction"] = pairs(shipped)[("glass", "glass")]["friction"]
    assert edited == shipped


def test_a_rolling_sweep_point_adds_rolling_resistance_to_glass_glass_only():
    text = calibrate.case_text(0.3, 6.0, rolling=0.05)
    case = tomllib.loads(text)
    assert case["model"]["rolling"] == "epsd2"
    assert pairs(case)[("glass", "glass")]["rolling_friction"] == 0.05
    assert pairs(case)[("glass", "perspex")]["rolling_friction"] == 0.0
    sim = tumble.Simulation.from_toml(text, calibrate.CASE.parent)
    assert len(sim) == 1200
