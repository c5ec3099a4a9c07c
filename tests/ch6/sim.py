"""Chapter-6 runs for the tests: the declared ``ch6`` diagram, in-process.

plant (DFIG) -> dfig_aero (MPPT reference of the scenario's wind file) -> F3
injector -> observer (ASE or SMO) -> speed loop (100 Hz, held) -> FTSMC/FSMC
current loop (5 kHz) -> plant: :data:`windftc_interfaces.diagram.CH6` in the
fused loop (:class:`windftc_interfaces.fused.FusedLoop`), the components built from a
shipped scenario (``thesis_ch6_ase`` for sec. 6.4, ``thesis_ch6_smo`` for
sec. 6.5) with overrides.  Ports are read by contract channel name:
``run["dfig_current_est.fault_dr"]``.

The gains are the controllers' schema defaults (the "hand gains" of
docs/ch6.md, which these tests were written on) unless ``tuned=True`` keeps the
scenario's DWPFA-tuned files.
"""
from __future__ import annotations

import copy
from typing import Dict, Optional, Sequence

import numpy as np

from windftc_interfaces.fused import FusedLoop
from windftc.sim import CHUNK, build_components, sample_times
from windftc_interfaces.scenario import Scenario, apply_text_overrides, load_scenario, parse_scenario
from windftc_interfaces.contract import TOPICS
from windftc_interfaces.diagram import CH6

#: ports kept by :func:`run` (every block output but the load torque)
RECORD = ("dfig_raw", "dfig_fault_state", "dfig_current_est", "dfig_speed_ref", "dfig_current_ref",
          "dfig_rotor_voltage")


def scenario(base: str = "thesis_ch6_ase", *, duration: Optional[float] = None,
             observer: Optional[str] = None, controller: Optional[str] = None,
             windows: Optional[Sequence] = None, d: Optional[float] = None,
             model: Optional[int] = None, tuned: bool = False) -> Scenario:
    """A shipped chapter-6 scenario with overrides (its own values where ``None``).

    ``windows``: F3 windows ``(start, end, channel, kind, value)`` replacing the
    scenario's ``current_faults``; ``d``: the lumped uncertainty ``d_f = d_h``;
    ``model``: 0 reduced, 1 full-order DFIG.
    """
    sc = load_scenario(base)
    if not tuned:  # hand gains: the schema defaults
        ctl = copy.deepcopy(dict(sc.controllers))
        ctl["current"] = {k: v for k, v in ctl["current"].items() if k != "gains"}
        ctl["speed"] = {k: v for k, v in (ctl.get("speed") or {}).items() if k != "gains"}
        sc = sc.with_overrides(controllers=ctl)
    items = []
    if duration is not None:
        items.append(f"duration={duration}")
    if observer is not None:
        items.append(f"controllers.observer.kind={observer}")
    if controller is not None:
        items.append(f"controllers.current.kind={controller}")
    sc = apply_text_overrides(sc, items)
    if windows is None and d is None and model is None:
        return sc
    # Scenario.with_overrides / --set have no key for the scenario's ``plant`` mapping or its
    # ``current_faults`` (yet): edit the scenario's data and validate it again as a file.
    data = sc.to_dict()
    if windows is not None:
        data["current_faults"] = [{"channel": c, "kind": k, "value": v, "start": s, "end": e}
                                  for s, e, c, k, v in windows]
    plant = dict(data.get("plant") or {})
    if d is not None:
        plant.update(d_f=d, d_h=d)
    if model is not None:
        plant["model"] = int(model)
    data["plant"] = plant
    return parse_scenario(data, sc.source)


class Ch6Run:
    """Every ``decim``-th sample of a run: ``run["topic.channel"]`` (contract names), ``run.t``."""

    def __init__(self, t: np.ndarray, ports: Dict[str, np.ndarray]):
        self.t = t
        self.ports = ports

    def __getitem__(self, key: str) -> np.ndarray:
        topic, _, channel = key.partition(".")
        return self.ports[topic][:, TOPICS[topic].index()[channel]]


def run(sc: Scenario, decim: int = 10) -> Ch6Run:
    """Run ``sc`` in the fused loop, keeping every ``decim``-th sample (in chunks: a 200 s run
    has 10^6 samples)."""
    comps = build_components(sc, dia=CH6)
    for c in comps.values():
        c.reset()
    times = sample_times(sc)
    loop = FusedLoop(CH6, comps, times, RECORD)
    chunk = (CHUNK // decim) * decim
    parts: Dict[str, list] = {k: [] for k in RECORD}
    while not loop.done:
        rec = loop.run_chunk(chunk)  # starts on a multiple of decim
        for k in RECORD:
            parts[k].append(rec[k][::decim])
    ports = {k: np.concatenate(v) for k, v in parts.items()}
    return Ch6Run(times[:loop.k:decim], ports)
