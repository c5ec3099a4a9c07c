"""The declared diagrams of windftc: blocks and the topics joining them (registered by entry point).

Each diagram names, per block, its node (package, executable, module), its
component factory (``module:function(scenario, **params)``) and its ports by
contract key; :class:`windftc_interfaces.diagram.Diagram` checks and orders
them.  They live here, in the package that depends on every package whose
blocks they wire, and are registered in ``setup.py`` under the entry-point
group ``windftc.diagrams`` (``ch4_ftc`` is declared in :mod:`.ftc`).
"""
from __future__ import annotations

from windftc_interfaces.diagram import Block, Diagram

#: The chapter-4 graph: plant -> injector -> observer -> pitch/torque -> plant.
CH4 = Diagram("ch4", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.factory:plant_component",
          inputs=(), outputs=("sensors_raw", "truth"),
          update_inputs=("cmd_pitch", "cmd_torque", "plant_params")),
    Block("fault_injector", "windftc_faults", "fault_injector", "windftc_faults.injector_node",
          "windftc_control.factory:injector_component",
          inputs=("sensors_raw",), outputs=("sensors", "plant_params", "fault_state")),
    Block("sensor_observer", "windftc_control", "sensor_observer", "windftc_control.observer_node",
          "windftc_control.factory:observer_component",
          inputs=("sensors",), outputs=("estimates", "fdi_flags")),
    Block("pitch_controller", "windftc_control", "pitch_controller", "windftc_control.pitch_node",
          "windftc_control.factory:pitch_component",
          inputs=("estimates",), outputs=("cmd_pitch",)),
    Block("torque_controller", "windftc_control", "torque_controller", "windftc_control.torque_node",
          "windftc_control.factory:torque_component",
          inputs=("estimates",), outputs=("cmd_torque",)),
    Block("fault_diagnoser", "windftc_control", "fault_diagnoser", "windftc_control.diagnoser_node",
          "windftc_control.diagnoser:diagnoser_component",
          inputs=("sensors", "estimates", "cmd_pitch", "cmd_torque"),
          outputs=("fdi_actuator", "fdi_ident", "cmd_pitch_ftc", "cmd_torque_ftc")),
),  # the simulated turbine and its sensor-fault injector: one piece of simulated hardware
   placements={"plant_injector": (("plant", "fault_injector"),)})


#: The chapter-5 graph: CART plant -> wind estimator -> region-II torque law ->
#: F2 torque loss -> plant (docs/ch5.md).
CH5 = Diagram("ch5", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.cart_plant:cart_plant_component",
          inputs=(), outputs=("cart_sensors", "cart_truth"),
          update_inputs=("cmd_torque_applied",)),
    Block("wind_estimator", "windftc_control", "wind_estimator", "windftc_control.wind_estimator_node",
          "windftc_control.region2:wind_estimator_component",
          inputs=("cart_sensors",), outputs=("wind_estimate",)),
    Block("torque_controller", "windftc_control", "region2_torque_controller",
          "windftc_control.region2_node", "windftc_control.region2:region2_component",
          inputs=("cart_sensors", "wind_estimate"), outputs=("cmd_torque", "torque_law")),
    Block("torque_loss", "windftc_faults", "torque_loss", "windftc_faults.torque_loss_node",
          "windftc_faults.torque_loss_block:torque_loss_component",
          inputs=("cmd_torque",), outputs=("cmd_torque_applied", "fault_state")),
), default_scenario="thesis_ch5")

#: The chapter-6 graph (docs/ch6.md): DFIG -> aero/MPPT, F3 -> current observer ->
#: speed (100 Hz) -> current controller (5 kHz) -> DFIG.  The base rate is the
#: current loop's (scenario dt = 2e-4 s); the speed controller steps at its own
#: ``dt`` parameter (the speed-loop sample time of eqs. 6-35..6-37, 0.01 s) and the
#: aero block at its wind file's step (0.01 s): every 50th sample, their outputs
#: held in between by the schedule (windftc_interfaces.diagram.Schedule).
CH6 = Diagram("ch6", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.dfig_plant:plant_component",
          inputs=(), outputs=("dfig_raw",),
          update_inputs=("dfig_rotor_voltage", "dfig_load")),
    Block("dfig_aero", "windftc_control", "dfig_aero", "windftc_control.dfig_aero_node",
          "windftc_control.mppt:aero_component",
          inputs=("dfig_raw",), outputs=("dfig_load", "dfig_speed_ref"), period="wind_dt"),
    Block("dfig_fault_injector", "windftc_faults", "dfig_fault_injector",
          "windftc_faults.current_fault_node", "windftc_faults.current_faults:current_fault_component",
          inputs=("dfig_raw",), outputs=("dfig_sensors", "dfig_fault_state")),
    Block("dfig_current_observer", "windftc_control", "dfig_current_observer",
          "windftc_control.current_observer_node", "windftc_control.dfig_blocks:observer_component",
          inputs=("dfig_sensors",), outputs=("dfig_current_est",)),
    Block("dfig_speed_controller", "windftc_control", "dfig_speed_controller",
          "windftc_control.speed_controller_node", "windftc_control.dfig_blocks:speed_component",
          inputs=("dfig_speed_ref", "dfig_sensors"), outputs=("dfig_current_ref",), period="dt"),
    Block("dfig_current_controller", "windftc_control", "dfig_current_controller",
          "windftc_control.current_controller_node", "windftc_control.dfig_blocks:current_component",
          inputs=("dfig_current_ref", "dfig_current_est", "dfig_sensors"),
          outputs=("dfig_rotor_voltage",)),
), default_scenario="thesis_ch6_ase",
   # the 5 kHz electrical loop in one container (no process hop inside a 200 us period);
   # the 100 Hz speed controller and aero block in their own processes
   placements={"default": (("plant", "dfig_fault_injector", "dfig_current_observer",
                            "dfig_current_controller"),)})
