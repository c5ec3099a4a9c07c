"""Sensor observer node: FDI and accommodation of the duplicated sensors (F1-F4).

Reads ``/windftc/sensors`` (remap a real turbine's sensors here) and publishes
fault-accommodated estimates and per-sensor fault flags.  With the observer
enabled, every entry of :data:`windftc_control.schemas.OBSERVER_PARAMS` is a
node parameter (file units, defaults from the scenario's observer file,
live: a change applies on the next sample).
"""
from __future__ import annotations


import numpy as np
from rcl_interfaces.msg import SetParametersResult

from windftc_faults.scenario import load_scenario
from windftc_interfaces.rosio import TransformNode, declare_schema, spin_node

from .factory import controllers_config, observer_component, observer_file_values
from .schemas import OBSERVER_PARAMS


class SensorObserverNode(TransformNode):
    def __init__(self):
        super().__init__("sensor_observer", "sensors", ("estimates", "fdi_flags"))
        self.declare_parameter("scenario", "thesis_ch4")
        sc = load_scenario(self.get_parameter("scenario").value)
        c = controllers_config(sc.controllers, sc.source)["observer"]
        values = None
        if c["enabled"]:
            defaults = observer_file_values(sc)  # noise sigmas from the turbine file
            values = declare_schema(self, OBSERVER_PARAMS, defaults)
        self.observer = self.component = observer_component(sc, values)
        self._x = np.zeros(13)
        if c["enabled"]:
            self.add_on_set_parameters_callback(self._on_set)
        self.set_period(sc.dt)  # last: compiles the kernels (warm-up)

    def _on_set(self, params) -> SetParametersResult:
        changes = []
        for p in params:
            if p.name not in OBSERVER_PARAMS:
                continue
            par = OBSERVER_PARAMS[p.name]
            problem = par.check(p.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
            changes.append((p.name, par.si(p.value)))
        for name, v in changes:
            self.component.set_param(name, v)
            self.note_parameter_change(f"t={self.input.last_t or 0.0:.2f}: {name}")
        return SetParametersResult(successful=True)

    def compute(self, t, sensors):
        self._x[:] = sensors
        est, flags = self.component.step(t, self._x)
        return (est.copy(), flags.copy())


def main(args=None) -> int:
    return spin_node(SensorObserverNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
