"""simulate() from Python equals flexsim's CSV on every shipped scenario, and its arrays are what they say."""
import os

import numpy as np
import pytest

import flexlink
from conftest import ROOT, read_csv, run_app, shipped_scenarios


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_every_number_equals_flexsim(path, tmp_path):
    if path.parent.name == "real" and not (ROOT.parent / "shared/data/real").is_dir():
        pytest.skip("the real recordings (../shared/data/real) are not beside this clone")  # as the label-real tests
    out = tmp_path / "out.csv"
    p = run_app("flexsim", path.name, "-o", out, "--quiet", cwd=path.parent)
    assert p.returncode == 0, p.stderr
    want = read_csv(out)
    r = flexlink.simulate(flexlink.load_scenario(path))
    assert r.columns == list(want)
    for name, column in want.items():
        got = r.table[name]
        span = max(np.ptp(column), 1e-300)
        # both come from the same C++ code and the CSV holds shortest round-trip numbers: equal to 1e-12 of
        # the channel's range (in practice bit for bit)
        assert np.max(np.abs(got - column)) <= 1e-12 * span, name


def test_the_entry_point_as_the_readme_writes_it():
    os.chdir(ROOT)
    r = flexlink.simulate(flexlink.load_scenario("data/scenarios/deluca_panzer_2008.yaml"))
    n = r.t.size
    assert r.t[0] == 0.0 and n == 3001
    assert r.q.shape == (n, 4) and r.qd.shape == (n, 4) and r.u.shape == (n, 1)
    # q in the CSV's order: theta1, delta1_1, delta1_2, delta1_3
    names = ["theta1", "delta1_1", "delta1_2", "delta1_3"]
    for k, name in enumerate(names):
        assert np.array_equal(r.q[:, k], r.table[name])
        assert np.array_equal(r.qd[:, k], r.table["d" + name])
    assert np.array_equal(r.u[:, 0], r.table["tau1"])
    assert list(r.sensors) == ["hub_angle", "strain_base", "tip_acc"]
    assert "deluca_panzer_2008" in r.summary


def test_arrays_are_views_of_the_cpp_result_not_copies():
    r = flexlink.simulate(flexlink.load_scenario(ROOT / "data/scenarios/deluca_panzer_2008.yaml"))
    assert np.shares_memory(r.t, r.table["t"])            # the same C++ column
    assert np.shares_memory(r.sensors["tip_acc"], r.table["tip_acc"])
    assert r.q.flags.f_contiguous and not r.q.flags.writeable
    with pytest.raises(ValueError):
        r.t[0] = 1.0
    t = r.t
    del r  # the view keeps the result alive
    assert t[-1] == 3.0


def test_a_dict_scenario_equals_its_file(tmp_path):
    path = ROOT / "data/scenarios/default.yaml"
    d = flexlink.scenario_dict(path)
    d["links"][0]["flexural_rigidity"] = np.float64(2.4507)  # numpy scalars are accepted
    a = flexlink.simulate(path)
    b = flexlink.simulate(d)
    for name in a.columns:
        assert np.array_equal(a.table[name], b.table[name]), name


def test_write_csv_writes_what_flexsim_writes(tmp_path):
    path = ROOT / "data/scenarios/deluca_panzer_2008.yaml"
    run_app("flexsim", path, "-o", tmp_path / "a.csv", "--quiet")
    flexlink.simulate(path).write_csv(str(tmp_path / "b.csv"))
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
