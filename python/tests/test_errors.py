"""Bad input from Python: the library's one-line messages as flexlink.InputError, nothing half done."""
import numpy as np
import pytest

import flexlink
from conftest import ROOT, run_app

MALFORMED = sorted((ROOT / "tests/scenarios/malformed").glob("*.yaml"))


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.stem)
def test_a_malformed_file_raises_the_line_flexsim_prints(path, tmp_path):
    p = run_app("flexsim", path, "-o", tmp_path / "x.csv")
    assert p.returncode == 2
    want = p.stderr.strip().removeprefix("flexsim: ")
    with pytest.raises(flexlink.InputError) as e:
        flexlink.simulate(flexlink.load_scenario(path))
    assert str(e.value) == want


def test_a_wrong_dict_key_names_the_key_without_a_line():
    d = flexlink.scenario_dict(ROOT / "data/scenarios/default.yaml")
    d["links"][0]["lenght"] = d["links"][0].pop("length")
    with pytest.raises(flexlink.InputError) as e:
        flexlink.load_scenario(d)
    assert str(e.value).startswith("scenario dict: links[0].lenght: unknown key; did you mean 'length'?")


def test_a_wrong_dict_value_and_type():
    d = flexlink.scenario_dict(ROOT / "data/scenarios/default.yaml")
    d["links"][0]["length"] = -0.7
    with pytest.raises(flexlink.InputError, match=r"^scenario dict: links\[0\]\.length: must be > 0, got -0.7"):
        flexlink.load_scenario(d)
    d["links"][0]["length"] = object()
    with pytest.raises(flexlink.InputError, match=r"^scenario dict: links\[0\]\.length: a object is not a scenario value"):
        flexlink.load_scenario(d)


def test_errors_are_one_hierarchy():
    assert issubclass(flexlink.InputError, flexlink.Error)
    assert issubclass(flexlink.SolverError, flexlink.Error)
    with pytest.raises(flexlink.InputError, match="no such file|cannot open|not found"):
        flexlink.load_scenario(ROOT / "no_such.yaml")


def test_plant_arguments_of_the_wrong_size():
    p = flexlink.plant(ROOT / "data/scenarios/default.yaml")
    with pytest.raises(flexlink.InputError, match="^q: expected 4 values, got 3"):
        p.forward_dynamics(np.zeros(3), np.zeros(4), np.zeros(1))
