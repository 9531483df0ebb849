"""flexlink: modelling, simulation, control and diagnosis of flexible-link robot arms.

The C++ library (flexlink._flexlink, nanobind) with numpy arrays, plus what is written in Python: the
Controller base class for laws written in Python, scenarios given as dicts, and sweeps on Dask
(flexlink.sweep). The entry point::

    import flexlink
    r = flexlink.simulate(flexlink.load_scenario("data/scenarios/deluca_panzer_2008.yaml"))
    r.t, r.q, r.qd, r.u, r.sensors   # numpy arrays; q is samples x coordinates (theta..., delta...)
"""
from __future__ import annotations

import os
import re
from typing import Any, Mapping

import numpy as np

from ._flexlink import (  # noqa: F401  (re-exported)
    Diagnosis,
    Error,
    InputError,
    Linearization,
    Plant,
    Recording,
    Scenario,
    SimulationResult,
    SolverError,
    TransferFunction,
    __version__,
    linearize,
    static_equilibrium,
)
from . import _flexlink

__all__ = [
    "Controller", "Diagnosis", "Error", "InputError", "Linearization", "Plant", "Recording", "Scenario",
    "SimulationResult", "SolverError", "TransferFunction", "arm_frequencies", "bode", "diagnose", "frequencies",
    "linearize", "load_recording", "load_scenario", "mode_shapes", "plan", "plant", "scenario_dict",
    "simulate", "static_equilibrium", "transfer_function",
]

_DICT_ORIGIN = "<dict>"


def _plain(value: Any, where: str) -> Any:
    """The dict with numpy scalars and arrays made Python numbers and lists (what YAML can hold)."""
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise InputError(f"scenario dict: {where}{k!r}: keys must be strings")
            out[k] = _plain(v, f"{where}{k}.")
        return out
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where.rstrip('.')}[{i}].") for i, v in enumerate(value)]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise InputError(f"scenario dict: {where.rstrip('.')}: a {type(value).__name__} is not a scenario value")


def load_scenario(source: str | os.PathLike | Mapping | Scenario, base_dir: str | os.PathLike | None = None) -> Scenario:
    """Loads and validates a scenario from a YAML file or from a dict with the same keys.

    A wrong key or value raises InputError with the loader's one line: for a file "FILE:LINE:COL: KEY: what",
    for a dict "scenario dict: KEY: what" (e.g. "scenario dict: links[0].lenght: unknown key; did you mean
    'length'?"). Files a dict names (input.file, output.file) are resolved against base_dir (default: the
    current folder).
    """
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        import yaml  # PyYAML: the dict becomes the YAML text the file loader reads

        text = yaml.safe_dump(_plain(source, ""), sort_keys=False, allow_unicode=True)
        try:
            return _flexlink._parse_scenario(text, _DICT_ORIGIN, os.fspath(base_dir or os.getcwd()))
        except InputError as e:
            # the line:column point into the generated text, not into anything the user wrote
            raise InputError(re.sub(r"^<dict>(:\d+:\d+)?: ", "scenario dict: ", str(e))) from None
    return _flexlink._load_scenario_file(os.fspath(source))


def scenario_dict(path: str | os.PathLike) -> dict:
    """A scenario file as a plain dict (to change and pass to load_scenario); files it names are made absolute."""
    import yaml

    with open(path, encoding="utf-8") as f:
        d = yaml.safe_load(f)
    if not isinstance(d, dict):
        raise InputError(f"{os.fspath(path)}: not a YAML mapping")
    folder = os.path.dirname(os.path.abspath(path))
    for section in ("input", "output"):
        s = d.get(section)
        if isinstance(s, dict) and isinstance(s.get("file"), str) and not os.path.isabs(s["file"]):
            s["file"] = os.path.join(folder, s["file"])
    return d


def _takes_scenario(f):
    """f with its first argument a Scenario, a YAML path or a dict (what load_scenario takes)."""
    import functools

    @functools.wraps(f)
    def g(scenario, *args, **kwargs):
        return f(load_scenario(scenario), *args, **kwargs)

    return g


plant = _takes_scenario(_flexlink.plant)
frequencies = _takes_scenario(_flexlink.frequencies)
arm_frequencies = _takes_scenario(_flexlink.arm_frequencies)
mode_shapes = _takes_scenario(_flexlink.mode_shapes)
transfer_function = _takes_scenario(_flexlink.transfer_function)
bode = _takes_scenario(_flexlink.bode)
plan = _takes_scenario(_flexlink.plan)


def load_recording(path: str | os.PathLike, scenario, input_columns: list[str] | None = None) -> Recording:
    """Reads and checks a recording for a scenario (flexdiag's --recording and --input-column)."""
    return _flexlink.load_recording(os.fspath(path), load_scenario(scenario), list(input_columns or []))


class Controller:
    """Base class of a control law written in Python, plugged into simulate(scenario, controller=...).

    The methods are those of the C++ interface (flexlink/control/controller.hpp):

    - name() -> str, used in messages (default: the class name);
    - rate() -> float: the sampling rate [Hz] (zero-order hold), 0 for a continuous law evaluated inside
      the integrator's right-hand side (default 0; a sampled law is much cheaper to run from Python);
    - reads() -> dict: what update() reads, keys joint_angles, joint_rates, full_state, contact_forces
      (bools) and sensors (a list of channel names); the simulator refuses a law reading what the scenario
      does not measure;
    - reset(plant): called before t = 0 with the simulator's Plant (valid during reset() only);
    - update(m) -> array of shape (joints,): the joint torques [N m] for measurement m, whose attributes
      t, joint_angle, joint_rate, sensors, q, qd, contact_force are numpy arrays the host overwrites at each
      call (copy one to keep it).

    clone() (default copy.deepcopy) gives each diagnosis thread its own controller.
    """

    def name(self) -> str:
        return type(self).__name__

    def rate(self) -> float:
        return 0.0

    def reads(self) -> dict:
        return {"joint_angles": True, "joint_rates": True}

    def reset(self, plant: Plant) -> None:
        pass

    def update(self, m) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__}.update(m) must return the joint torques")


def simulate(scenario, controller: Controller | None = None) -> SimulationResult:
    """Simulates a scenario (a Scenario, a YAML path or a dict) as flexsim does.

    With `controller` (any object with the Controller methods) in place of the scenario's controller section;
    the trajectory section still plans the feedforward. Returns a SimulationResult whose t, q, qd, u and
    sensors are read-only numpy views of the C++ result.
    """
    return _flexlink._simulate(load_scenario(scenario), controller)


def diagnose(scenario, recording, out: str | os.PathLike | None = None, input_columns: list[str] | None = None,
             replay: str = "auto", threads: int = 2, segment: float = 2.0, progress=None) -> Diagnosis:
    """flexdiag: replays the nominal scenario against a recording (a path or a Recording), fits the physics
    it may have left out, and returns the Diagnosis; with `out` it also writes report.json, report.html and
    fitted.yaml there. `progress` is called with one line per fitted candidate (from the fitting threads)."""
    nominal = load_scenario(scenario)
    if not isinstance(recording, Recording):
        recording = load_recording(recording, nominal, input_columns)
    elif input_columns:
        raise InputError("input_columns: give them with the recording's path, not with a loaded Recording")
    d = _flexlink._diagnose(nominal, recording, replay, int(threads), float(segment), progress)
    if out is not None:
        d.write(os.fspath(out))
    return d
