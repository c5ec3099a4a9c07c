"""Active fault-tolerant control: the ``ch4_ftc`` diagram (issue 12).

The ``ch4`` diagram with one difference: the plant integrates the
*accommodated* commands of the ``fault_diagnoser`` block
(``cmd_pitch_ftc``, ``cmd_torque_ftc``) instead of the controllers' ones,
and the diagnoser drives its models with the commands it publishes
(``ftc_applied``).  Accommodation is enabled per fault by the diagnoser's
parameters ``accommodate_pitch`` (F5/F6) and ``accommodate_converter`` (F8);
:func:`ftc_diagnoser_component` turns both on unless told otherwise.

Registered as ``ch4_ftc`` by entry point (``windftc.diagrams``); the in-process runner and
the comparison of passive / active / no accommodation
(:mod:`windftc.studies.ch4.fdi_report`) use it directly.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any, Mapping, Optional

from windftc_interfaces.diagram import Diagram

from .diagrams import CH4

from .diagnoser import diagnoser_component

FTC_UPDATE_INPUTS = ("cmd_pitch_ftc", "cmd_torque_ftc", "plant_params")


def ftc_plant_component(scenario, **overrides):
    """The ch4 plant whose update reads the accommodated commands."""
    from windftc_plant.factory import plant_component

    comp = plant_component(scenario, **overrides)
    comp.UPDATE_INPUTS = FTC_UPDATE_INPUTS  # instance attribute: same kernels, other wiring
    return comp


def ftc_diagnoser_component(scenario, values: Optional[Mapping[str, Any]] = None,
                            accommodate_pitch: bool = True, accommodate_converter: bool = True,
                            **overrides):
    """The diagnoser of ``ch4_ftc``: its commands reach the plant; accommodation on by default."""
    v = {"accommodate_pitch": bool(accommodate_pitch),
         "accommodate_converter": bool(accommodate_converter), **dict(values or {})}
    return diagnoser_component(scenario, v, ftc_applied=True, **overrides)


def _ch4_ftc() -> Diagram:
    blocks = []
    for b in CH4.blocks:
        if b.name == "plant":
            b = replace(b, component="windftc_control.ftc:ftc_plant_component",
                        update_inputs=FTC_UPDATE_INPUTS)
        elif b.name == "fault_diagnoser":
            b = replace(b, component="windftc_control.ftc:ftc_diagnoser_component")
        blocks.append(b)
    return Diagram("ch4_ftc", tuple(blocks))


CH4_FTC = _ch4_ftc()


__all__ = ["CH4_FTC", "ftc_plant_component", "ftc_diagnoser_component"]
