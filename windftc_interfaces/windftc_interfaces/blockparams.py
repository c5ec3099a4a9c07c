"""The one parameter path of a block's node: schema -> ROS parameters -> kernel.

Every node of a diagram, the generic :class:`~.blocknode.BlockNode` and the
plant node that drives the clock, builds its component through
:class:`BlockParameters`, so a parameter behaves the same everywhere:

* The component's *selections* (law, observer kind, ... chosen by the
  scenario, :meth:`~.component.Component.selections`) are read-only string
  parameters; a start-up value builds that selection.
* Every numeric schema parameter (``component.SCHEMA``) is declared once,
  under one name, with its unit and range (:func:`~.rosio.declare_schema`).
* A start-up value (``--ros-args -p name:=v`` or a parameter file) goes to
  the block's factory by name, exactly as a scenario's ``blocks:`` value
  does in-process; the node then checks that it arrived in the component
  (a value the factory cannot take is refused with the reason, never
  ignored).
* A live change (``ros2 param set``) of a live parameter is range-checked and
  written to the kernel's packed vector for the next step
  (:meth:`~.component.Component.set_param`); a read-only one is refused with
  its reason.
"""
from __future__ import annotations

from typing import Any, Callable, Dict, Mapping, Optional, Sequence

from .component import Component, block_values
from .rosio import declare_schema


def same_value(a: Any, b: Any) -> bool:
    """Equal, numbers to 1e-12 relative (a file-unit round trip through SI)."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return float(a) == float(b) or abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(b)))
    return a == b


class BlockParameters:
    """Declare a block's parameters on ``node`` and build its component with them.

    Parameters
    ----------
    node : rclpy.node.Node
        The block's node (parameters are declared on it).
    block : Block
        The diagram block.
    scenario : Scenario
        The scenario whose files and ``blocks:`` values give the defaults.
    now : callable, optional
        Sample time (s) of the node, for the record of a live change.

    Attributes
    ----------
    component : Component
        The built component, with every start-up value in it.
    schema : ParamSchema or None
        Its parameter schema.
    given : dict
        The start-up values that differed from the scenario's (file units).
    """

    def __init__(self, node, block, scenario, now: Optional[Callable[[], float]] = None):
        from rcl_interfaces.msg import ParameterDescriptor

        self.node, self.block, self.scenario = node, block, scenario
        self._now = now or (lambda: 0.0)
        probe = self._build({})
        chosen = probe.selections()
        given: Dict[str, Any] = {}
        for name, default in chosen.items():  # selections first: they decide the schema
            got = node.declare_parameter(name, default, ParameterDescriptor(
                read_only=True, description=f"{name} of {block.name}, chosen by the scenario "
                                            "(read-only: a restart builds a new component)")).value
            if got != default:
                given[name] = got
        if given:
            probe = self._build(given)
        self.schema = probe.SCHEMA
        if self.schema is not None:
            current = block_values(probe)
            names = [n for n in self.schema if n not in chosen]
            values = declare_schema(node, self.schema, current, names=names)
            given.update({k: v for k, v in values.items()
                          if not same_value(v, current.get(k, v))})
        self.component: Component = self._build(given) if given else probe
        self.given = given
        self._check_arrived()

    def _build(self, params: Mapping[str, Any]) -> Component:
        from .config import ConfigError
        from .diagram import build_component

        try:
            return build_component(self.block, self.scenario, **params)
        except ConfigError:
            raise
        except (TypeError, ValueError, KeyError) as exc:
            raise ConfigError(f"node {self.node.get_name()}", ", ".join(params) or "scenario",
                              str(exc)) from None

    def _check_arrived(self) -> None:
        """Every start-up value must be what the component runs with (else refuse it)."""
        from .config import ConfigError

        have = block_values(self.component)
        for name, value in self.given.items():
            if name in have and not same_value(have[name], value):
                raise ConfigError(f"node {self.node.get_name()}", name,
                                  f"start-up value {value!r} not taken by the component (it runs "
                                  f"with {have[name]!r}): set it in the scenario file instead")

    def on_set(self, params: Sequence[Any]):
        """``add_on_set_parameters_callback`` handler: schema parameters to the kernel."""
        from rcl_interfaces.msg import SetParametersResult

        changes = []
        for p in params:
            if self.schema is None or p.name not in self.schema:
                continue  # node-level parameters (rclpy checks their descriptors)
            par = self.schema[p.name]
            if not par.live:
                return SetParametersResult(successful=False, reason=f"{p.name} is read-only: "
                                           f"{par.read_only_reason or 'fixed at start'}")
            value = p.value
            if par.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            problem = par.check(value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
            changes.append((p.name, value))
        for name, value in changes:
            self.component.set_param(name, self.schema[name].si(value))
            self.node.note_parameter_change(f"t={self._now():.2f}: {name}={value}")
        return SetParametersResult(successful=True)


__all__ = ["BlockParameters", "same_value"]
