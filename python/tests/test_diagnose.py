"""diagnose() from Python is flexdiag: the same report (bar its wall-clock time) and the same files."""
import json

import numpy as np
import pytest

import flexlink
from conftest import RECORDINGS, run_app

NOMINAL = RECORDINGS / "nominal_open.yaml"
RECORDING = RECORDINGS / "open_payload_mass.csv"


def without_run_time(path):
    d = json.loads(path.read_text())
    d.pop("run_time")
    return d


def test_the_report_and_files_are_flexdiags(tmp_path):
    p = run_app("flexdiag", "--scenario", NOMINAL, "--recording", RECORDING, "--out", tmp_path / "app",
                "--threads", "2", "--quiet")
    assert p.returncode == 0, p.stderr
    lines = []
    d = flexlink.diagnose(NOMINAL, RECORDING, out=tmp_path / "py", threads=2, progress=lines.append)
    assert without_run_time(tmp_path / "py/report.json") == without_run_time(tmp_path / "app/report.json")
    assert (tmp_path / "py/fitted.yaml").read_bytes() == (tmp_path / "app/fitted.yaml").read_bytes()
    assert d.verdict == "missing: payload_mass"
    (best,) = d.selected
    (mass,) = best["parameters"]
    # the truth plant's payload is 0.015 kg (data/recordings/make_recordings.sh). The fit is 0.01563, 4 % high,
    # and its 95 % interval (0.01544-0.01583) misses the truth: a model-form bias of the nominal model against the
    # truth plant's independent physics, not noise (README "Diagnosis", interval coverage 7/15)
    lo, hi = mass["interval95"]
    assert mass["name"] == "mass" and abs(mass["value"] - 0.015) < 0.05 * 0.015 and lo < mass["value"] < hi
    assert best["heldout_after"] < 0.8 * best["heldout_before"]
    assert len(lines) >= len(d.candidates) and all(isinstance(x, str) for x in lines)
    assert set(d.measured) == set(d.channels) and d.t.size == d.measured[d.channels[0]].size
    assert isinstance(d.fitted_scenario, flexlink.Scenario)


def test_bad_recording_and_options():
    with pytest.raises(flexlink.InputError, match="open_payload_mass.csv.*'nope'|nope"):
        flexlink.diagnose(NOMINAL, RECORDING, input_columns=["nope"])
    with pytest.raises(flexlink.InputError, match="^replay: 'sideways' is not one of"):
        flexlink.diagnose(NOMINAL, RECORDING, replay="sideways")
    with pytest.raises(flexlink.InputError, match="^threads: must be at least 1"):
        flexlink.diagnose(NOMINAL, RECORDING, threads=0)
