"""hrc.Scenario: constructors, TOML and dict round trips, ScenarioError attributes."""
import pytest

import hrc
from conftest import ROOT


def test_paper_round_trips_through_toml_and_dict():
    sc = hrc.Scenario.paper()
    assert sc.n_e == 2 and sc.t0 == 0.0 and sc.tf == 10.0
    again = hrc.Scenario.from_toml(sc.to_toml())
    assert again.to_dict() == sc.to_dict()
    d = sc.to_dict()
    d["task"]["tf"] = 20.0
    sc2 = hrc.Scenario.from_dict(d)
    assert sc2.tf == 20.0 and sc2.to_dict()["task"]["tf"] == 20.0


def test_load_every_shipped_scenario():
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        sc = hrc.Scenario.load(path)
        assert sc.name and sc.n_e in (1, 2, 3)


def test_scenario_error_points_at_the_key():
    text = hrc.Scenario.paper().to_toml().replace("tf = 10.0", "tf = -1.0", 1)
    with pytest.raises(hrc.ScenarioError) as e:
        hrc.Scenario.from_toml(text, file="mine.toml")
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == "mine.toml"
    assert isinstance(err.line, int) and isinstance(err.column, int)
    assert err.key == "task.tf", (err.key, str(err))


def test_syntax_error_has_line_and_column():
    with pytest.raises(hrc.ScenarioError) as e:
        hrc.Scenario.from_toml("[task]\ntf = \n")
    assert e.value.line == 2 and e.value.column >= 1 and e.value.file == "<string>"
