"""The windftc topic contract: names, layouts, units, QoS and rates.

This module is the single place that names a topic or says which element of a
message means what.  It is pure Python (no rclpy import) so that the ROS-free
cores, the in-process simulator and the offline report can all use it.

Convention for vector signals
-----------------------------
Every vector signal travels as a ``sensor_msgs/msg/JointState`` used as a
*stamped, named float vector*: ``header.stamp`` is the simulation time of the
sample (the lockstep step key), ``name[i]`` is the channel name and
``position[i]`` its value in the SI unit listed here.  ``velocity`` and
``effort`` are left empty.  The names travel with every message, so any stock
ROS 2 tool (``ros2 topic echo``, Foxglove, PlotJuggler) plots channels by
name, and a real sensor driver can be adapted by name rather than by index.
Degrees never appear on a topic; they exist only where the thesis states
values (parameter files), converted once on load.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Mapping, Sequence, Tuple

#: Simulation / control sample time of the benchmark (Odgaard et al. 2013).
CONTROL_DT = 0.01
#: Namespace of every windftc topic (``/clock`` excepted).
NS = "/windftc"


@dataclass(frozen=True)
class Channel:
    """One element of a vector signal."""

    name: str
    unit: str
    description: str
    low: float = float("-inf")
    high: float = float("inf")


@dataclass(frozen=True)
class QosSpec:
    """ROS-free description of a QoS profile (mapped to rclpy in adapters)."""

    reliability: str = "reliable"  # reliable | best_effort
    durability: str = "volatile"  # volatile | transient_local
    history: str = "keep_last"  # keep_last | keep_all
    depth: int = 100


#: Control-loop data: reliable, deep queue so that lockstep never loses a step.
QOS_CONTROL = QosSpec("reliable", "volatile", "keep_last", 10000)
#: Sensor data as from a real driver; reliable here so the graph is lossless.
QOS_SENSOR = QosSpec("reliable", "volatile", "keep_last", 10000)
#: Status that late joiners must see (fault state, run info).
QOS_LATCHED = QosSpec("reliable", "transient_local", "keep_last", 1)
#: /clock as rosgraph expects it.
QOS_CLOCK = QosSpec("reliable", "volatile", "keep_last", 10000)


@dataclass(frozen=True)
class Topic:
    """A topic of the windftc graph."""

    key: str
    name: str
    msg_type: str
    publisher: str
    description: str
    rate_hz: float
    qos: QosSpec = QOS_CONTROL
    channels: Tuple[Channel, ...] = field(default_factory=tuple)

    @property
    def channel_names(self) -> Tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    def index(self) -> Dict[str, int]:
        return {c.name: i for i, c in enumerate(self.channels)}


DEG = 3.141592653589793 / 180.0
RAD = "rad"
RADS = "rad/s"
NM = "N*m"
W = "W"
MS = "m/s"
ONE = "1"

_BETA_LO, _BETA_HI = -3.0 * DEG, 90.0 * DEG
# Physical plausibility bounds used to reject corrupt messages (not control
# limits): a sensor that reads outside these is broken, not merely faulty.
_OMEGA_R_HI = 5.0  # rad/s, ~3x rated rotor speed
_OMEGA_G_HI = 500.0  # rad/s, ~3x rated generator speed
_TAU_G_HI = 1.0e5  # N*m, ~3x rated generator torque
_P_HI = 2.0e7  # W
_V_HI = 80.0  # m/s


def _pitch_channels(suffix: str, what: str) -> Tuple[Channel, ...]:
    return tuple(
        Channel(f"beta{i}{suffix}", RAD, f"pitch angle of blade {i}{what}", -0.2, 1.8)
        for i in (1, 2, 3)
    )


SENSOR_CHANNELS: Tuple[Channel, ...] = (
    *_pitch_channels("_m1", ", sensor 1"),
    *_pitch_channels("_m2", ", sensor 2"),
    Channel("omega_r_m1", RADS, "rotor speed, sensor 1", -1.0, _OMEGA_R_HI),
    Channel("omega_r_m2", RADS, "rotor speed, sensor 2", -1.0, _OMEGA_R_HI),
    Channel("omega_g_m1", RADS, "generator speed, sensor 1", -50.0, _OMEGA_G_HI),
    Channel("omega_g_m2", RADS, "generator speed, sensor 2", -50.0, _OMEGA_G_HI),
    Channel("tau_g_m", NM, "generator torque, measured", -_TAU_G_HI, _TAU_G_HI),
    Channel("p_g_m", W, "generated electrical power, measured", -_P_HI, _P_HI),
    Channel("v_w_m", MS, "hub-height wind speed, measured", -5.0, _V_HI),
)

TRUTH_CHANNELS: Tuple[Channel, ...] = (
    *_pitch_channels("", " (true)"),
    *(Channel(f"beta_dot{i}", RADS, f"pitch rate of blade {i} (true)", -1.0, 1.0) for i in (1, 2, 3)),
    Channel("omega_r", RADS, "rotor speed (true)", -1.0, _OMEGA_R_HI),
    Channel("omega_g", RADS, "generator speed (true)", -50.0, _OMEGA_G_HI),
    Channel("theta_delta", RAD, "drivetrain torsion angle (true)"),
    Channel("tau_g", NM, "generator torque (true)", -_TAU_G_HI, _TAU_G_HI),
    Channel("p_g", W, "generated electrical power (true)", -_P_HI, _P_HI),
    Channel("tau_aero", NM, "aerodynamic rotor torque (true)"),
    Channel("v_w", MS, "effective rotor wind speed, eq. GrindEQ__4-27_ (true)", -5.0, _V_HI),
    Channel("v_hub", MS, "hub-height wind v_m + v_s before shear/tower shadow", -5.0, _V_HI),
    Channel("cp", ONE, "power coefficient, eq. Equation_4_"),
    Channel("lambda", ONE, "tip-speed ratio"),
)

ESTIMATE_CHANNELS: Tuple[Channel, ...] = (
    *_pitch_channels("", " (fault-accommodated estimate)"),
    Channel("omega_r", RADS, "rotor speed estimate", -1.0, _OMEGA_R_HI),
    Channel("omega_g", RADS, "generator speed estimate", -50.0, _OMEGA_G_HI),
    Channel("tau_g", NM, "generator torque (passed through)", -_TAU_G_HI, _TAU_G_HI),
    Channel("p_g", W, "generated power (passed through)", -_P_HI, _P_HI),
    Channel("v_w", MS, "wind speed (passed through)", -5.0, _V_HI),
)

FDI_CHANNELS: Tuple[Channel, ...] = tuple(
    Channel(c.name, ONE, f"fault flag of '{c.name}' (1 = isolated as faulty)", 0.0, 1.0)
    for c in SENSOR_CHANNELS[:10]
)

PITCH_CMD_CHANNELS: Tuple[Channel, ...] = tuple(
    Channel(f"beta_ref{i}", RAD, f"pitch reference of blade {i}", _BETA_LO - 1e-9, _BETA_HI + 1e-9)
    for i in (1, 2, 3)
)

TORQUE_CMD_CHANNELS: Tuple[Channel, ...] = (
    Channel("tau_g_ref", NM, "generator torque reference", -_TAU_G_HI, _TAU_G_HI),
)

PLANT_PARAM_CHANNELS: Tuple[Channel, ...] = (
    *(Channel(f"omega_n{i}", RADS, f"pitch actuator natural frequency, blade {i}", 0.1, 100.0) for i in (1, 2, 3)),
    *(Channel(f"zeta{i}", ONE, f"pitch actuator damping ratio, blade {i}", 0.01, 5.0) for i in (1, 2, 3)),
    Channel("friction_factor", ONE, "multiplier on drivetrain viscous friction B_r, B_g (F7)", 0.1, 10.0),
    Channel("tau_g_offset", NM, "additive converter torque offset (F8, benchmark fault 8)", -1e4, 1e4),
    Channel("eta_dt_factor", ONE, "multiplier on the drivetrain efficiency eta_dt (benchmark fault 9)",
            0.1, 1.5),
)

FAULT_IDS: Tuple[str, ...] = ("F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8")
FAULT_STATE_CHANNELS: Tuple[Channel, ...] = tuple(
    Channel(f, ONE, f"ground-truth activation of fault {f} (0 off .. 1 fully on)", 0.0, 1.0)
    for f in FAULT_IDS
)


def _t(key, name, msg_type, publisher, description, rate_hz, qos=QOS_CONTROL, channels=()):
    return Topic(key, name, msg_type, publisher, description, rate_hz, qos, tuple(channels))


JOINT_STATE = "sensor_msgs/msg/JointState"

TOPICS: Dict[str, Topic] = {
    t.key: t
    for t in (
        _t("clock", "/clock", "rosgraph_msgs/msg/Clock", "plant",
           "simulation time; published once per step", 1 / CONTROL_DT, QOS_CLOCK),
        _t("sensors_raw", f"{NS}/plant/sensors_raw", JOINT_STATE, "plant",
           "raw (fault-free, noisy) duplicated sensors of the turbine", 1 / CONTROL_DT,
           QOS_SENSOR, SENSOR_CHANNELS),
        _t("truth", f"{NS}/plant/truth", JOINT_STATE, "plant",
           "ground-truth plant state for recording and analysis (never read by controllers)",
           1 / CONTROL_DT, QOS_SENSOR, TRUTH_CHANNELS),
        _t("sensors", f"{NS}/sensors", JOINT_STATE, "fault_injector",
           "sensors as the controllers see them (after sensor-fault injection); "
           "remap a real turbine's sensors here", 1 / CONTROL_DT, QOS_SENSOR, SENSOR_CHANNELS),
        _t("plant_params", f"{NS}/faults/plant_params", JOINT_STATE, "fault_injector",
           "actuator/system fault parameters applied by the plant at this step",
           1 / CONTROL_DT, QOS_CONTROL, PLANT_PARAM_CHANNELS),
        _t("fault_state", f"{NS}/faults/state", JOINT_STATE, "fault_injector",
           "ground-truth fault activation", 1 / CONTROL_DT, QOS_CONTROL, FAULT_STATE_CHANNELS),
        _t("fault_command", f"{NS}/faults/command", "std_msgs/msg/String", "user",
           "live injection: 'start F5 [key=value ...]' or 'stop F5'", 0.0, QOS_CONTROL),
        _t("estimates", f"{NS}/observer/estimates", JOINT_STATE, "sensor_observer",
           "fault-accommodated measurements used by the controllers", 1 / CONTROL_DT,
           QOS_CONTROL, ESTIMATE_CHANNELS),
        _t("fdi_flags", f"{NS}/observer/fault_flags", JOINT_STATE, "sensor_observer",
           "per-sensor isolation flags", 1 / CONTROL_DT, QOS_CONTROL, FDI_CHANNELS),
        _t("cmd_pitch", f"{NS}/cmd/pitch", JOINT_STATE, "pitch_controller",
           "pitch angle references", 1 / CONTROL_DT, QOS_CONTROL, PITCH_CMD_CHANNELS),
        _t("cmd_torque", f"{NS}/cmd/torque", JOINT_STATE, "torque_controller",
           "generator torque reference", 1 / CONTROL_DT, QOS_CONTROL, TORQUE_CMD_CHANNELS),
        _t("run_status", f"{NS}/run/status", "std_msgs/msg/String", "plant",
           "run state: 'waiting' until the graph is connected, then 'done N' after N steps", 1.0, QOS_LATCHED),
        _t("recorder_ready", f"{NS}/run/recorder_ready", "std_msgs/msg/String", "recorder",
           "latched once the recorder has matched every publisher it waits for", 0.0, QOS_LATCHED),
        _t("recorder_progress", f"{NS}/run/recorder_progress", "rosgraph_msgs/msg/Clock", "recorder",
           "oldest latest-recorded stamp over the recorded sample topics; the plant never runs "
           "more than max_lead_steps ahead of it (back-pressure, no sample lost)", 10.0, QOS_CONTROL),
        _t("diagnostics", "/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "every node",
           "rejected-message counters and node health", 1.0, QOS_CONTROL),
    )
}

#: Inputs the plant needs, all stamped with t_k, before it integrates t_k -> t_k+1.
PLANT_LOCKSTEP_INPUTS: Tuple[str, ...] = ("cmd_pitch", "cmd_torque", "plant_params")


def layout(key: str) -> Tuple[str, ...]:
    """Channel names of the vector topic ``key`` (e.g. ``layout('sensors')``)."""
    return TOPICS[key].channel_names


def as_dict(key: str, values: Sequence[float]) -> Dict[str, float]:
    """Map a vector in contract order to ``{channel: value}``."""
    names = layout(key)
    if len(values) != len(names):
        raise ValueError(f"{key}: expected {len(names)} values, got {len(values)}")
    return dict(zip(names, (float(v) for v in values)))


def from_dict(key: str, values: Mapping[str, float]) -> Tuple[float, ...]:
    """Map ``{channel: value}`` to a tuple in contract order (all channels required)."""
    names = layout(key)
    missing = [n for n in names if n not in values]
    if missing:
        raise KeyError(f"{key}: missing channels {missing}")
    return tuple(float(values[n]) for n in names)


def check_vector(key: str, values: Sequence[float]) -> str | None:
    """Return ``None`` if ``values`` is a valid sample of ``key``, else the reason.

    Rejects wrong length, NaN/Inf and values outside the channel's physical
    plausibility range.  Used by every node before it accepts a message.
    """
    chans = TOPICS[key].channels
    if len(values) != len(chans):
        return f"wrong length {len(values)} (expected {len(chans)})"
    for c, v in zip(chans, values):
        if v != v or v in (float("inf"), float("-inf")):
            return f"non-finite value in '{c.name}'"
        if v < c.low or v > c.high:
            return f"'{c.name}'={v:g} {c.unit} outside [{c.low:g}, {c.high:g}]"
    return None


#: ROS 2 type description hashes (RIHS01) of the message types used, as
#: rclpy reports them for Kilted; written into bag metadata by the ROS-free
#: simulator and checked against the live graph in the tests.
TYPE_HASHES: Dict[str, str] = {
    "sensor_msgs/msg/JointState":
        "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
    "rosgraph_msgs/msg/Clock":
        "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564",
    "std_msgs/msg/String":
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
    "diagnostic_msgs/msg/DiagnosticArray":
        "RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e",
}

# ---- issue 11: supervisor ----
TOPICS.update({t.key: t for t in (
    _t("applied", f"{NS}/plant/applied", JOINT_STATE, "plant",
       "what the plant applied for the step from this sample (after the supervisor), its state, "
       "command age, missed periods and the sample-to-command latency", 1 / CONTROL_DT, QOS_SENSOR, (
           *(Channel(f"beta_ref{i}", RAD, f"applied pitch reference of blade {i}") for i in (1, 2, 3)),
           Channel("tau_g_ref", NM, "applied generator torque reference"),
           Channel("safe", ONE, "supervisor in the safe state (1) or armed (0)", 0.0, 1.0),
           Channel("cause", ONE, "safe-state cause: 0 none, 1 pitch timeout, 2 torque timeout, "
                   "3 overspeed, 4 no commands yet"),
           Channel("cmd_age", ONE, "periods since the newest pitch/torque command (0 = on time)"),
           Channel("missed", ONE, "periods so far without a fresh command, once commands had "
                   "arrived (the last one held)"),
           Channel("latency", "s", "wall time from publishing this sample to receiving its "
                   "last command (-1 if none arrived before the step)"),
       )),
    _t("supervisor_command", f"{NS}/supervisor/command", "std_msgs/msg/String", "user",
       "supervisor: 'reset' re-arms after a safe-state trip once commands are fresh again; "
       "'trip' forces the safe state", 0.0, QOS_CONTROL),
)})


# ---- chapter 6 (issue 9) ----
# The 1.5 MW DFIG of thesis chapter 6 (docs/ch6.md): rotor-side current loop at
# 5 kHz (dt = 2e-4 s), speed loop at 100 Hz.  Each port is published once per
# sample of its block (the diagram's schedule): the 100 Hz ports once per 10 ms,
# a reader holding the last value in between.  Motor convention, power-invariant synchronous dq frame
# (docs/ch6.md): P_s, Q_s are absorbed by the stator (< 0 when generating).
_CH6_RATE = 5000.0
_CH6_SPEED_RATE = 100.0
_I_HI, _V_RHI, _PS_HI = 2.0e4, 5.0e3, 2.0e7
_DFIG_RAW_CHANNELS: Tuple[Channel, ...] = (
    Channel("i_dr", "A", "rotor current, d axis (stator-referred)", -_I_HI, _I_HI),
    Channel("i_qr", "A", "rotor current, q axis (stator-referred)", -_I_HI, _I_HI),
    Channel("i_ds", "A", "stator current, d axis", -_I_HI, _I_HI),
    Channel("i_qs", "A", "stator current, q axis", -_I_HI, _I_HI),
    Channel("v_s_alpha", "V", "stator voltage, alpha axis (stationary frame)", -_V_RHI, _V_RHI),
    Channel("v_s_beta", "V", "stator voltage, beta axis (stationary frame)", -_V_RHI, _V_RHI),
    Channel("i_s_alpha", "A", "stator current, alpha axis", -_I_HI, _I_HI),
    Channel("i_s_beta", "A", "stator current, beta axis", -_I_HI, _I_HI),
    Channel("p_s", W, "stator active power absorbed (eq. 6-13)", -_PS_HI, _PS_HI),
    Channel("q_s", "var", "stator reactive power absorbed (eq. 6-13)", -_PS_HI, _PS_HI),
    Channel("omega_r", RADS, "generator (high-speed shaft) mechanical speed Omega", -50.0, _OMEGA_G_HI),
    Channel("t_em", NM, "electromagnetic torque on the rotor (eq. 6-10)", -_TAU_G_HI, _TAU_G_HI),
    Channel("theta_s", RAD, "grid (stator-frame) angle in [0, 2 pi)", -1.0, 7.0),
    Channel("slip", ONE, "slip s = (omega_s - N_P Omega)/omega_s", -5.0, 5.0),
    Channel("v_dr_m", "V", "rotor voltage d applied by the converter over the last sample", -_V_RHI, _V_RHI),
    Channel("v_qr_m", "V", "rotor voltage q applied by the converter over the last sample", -_V_RHI, _V_RHI),
)
TOPICS.update({
    t.key: t
    for t in (
        _t("dfig_raw", f"{NS}/dfig/raw", JOINT_STATE, "plant",
           "raw (fault-free) DFIG signals, stator-flux-oriented dq frame", _CH6_RATE,
           QOS_SENSOR, _DFIG_RAW_CHANNELS),
        _t("dfig_sensors", f"{NS}/dfig/sensors", JOINT_STATE, "dfig_fault_injector",
           "DFIG signals as the observer/controllers see them (rotor currents after F3)",
           _CH6_RATE, QOS_SENSOR, _DFIG_RAW_CHANNELS),
        _t("dfig_fault_state", f"{NS}/dfig/fault_state", JOINT_STATE, "dfig_fault_injector",
           "ground-truth activation of the F3 rotor-current sensor faults", _CH6_RATE,
           QOS_CONTROL, (Channel("f_i_dr", ONE, "i_dr sensor faulty (ground truth)", 0.0, 1.0),
                         Channel("f_i_qr", ONE, "i_qr sensor faulty (ground truth)", 0.0, 1.0))),
        _t("dfig_current_est", f"{NS}/dfig/current_estimates", JOINT_STATE, "dfig_current_observer",
           "validated rotor currents (measured or reconstructed), estimates, flags, residuals",
           _CH6_RATE, QOS_CONTROL, (
               Channel("i_dr", "A", "validated i_dr (measured, or eq. 6-49 when flagged)", -_I_HI, _I_HI),
               Channel("i_qr", "A", "validated i_qr (measured, or eq. 6-49 when flagged)", -_I_HI, _I_HI),
               Channel("i_dr_hat", "A", "observer estimate of i_dr", -_I_HI, _I_HI),
               Channel("i_qr_hat", "A", "observer estimate of i_qr", -_I_HI, _I_HI),
               Channel("fault_dr", ONE, "i_dr sensor isolated as faulty (R > T)", 0.0, 1.0),
               Channel("fault_qr", ONE, "i_qr sensor isolated as faulty (R > T)", 0.0, 1.0),
               Channel("r_dr", "A", "residual |i_dr,meas - i_dr,hat|", 0.0, 1.0e6),
               Channel("r_qr", "A", "residual |i_qr,meas - i_qr,hat|", 0.0, 1.0e6),
               Channel("i_dr_rec", "A", "stator-side reconstruction of i_dr (eq. 6-49)", -_I_HI, _I_HI),
               Channel("i_qr_rec", "A", "stator-side reconstruction of i_qr (eq. 6-49)", -_I_HI, _I_HI))),
        _t("dfig_rotor_voltage", f"{NS}/dfig/cmd/rotor_voltage", JOINT_STATE, "dfig_current_controller",
           "rotor-side converter voltage command (+ the sliding surfaces S_1, S_2)", _CH6_RATE,
           QOS_CONTROL, (Channel("v_dr", "V", "rotor voltage command, d axis", -_V_RHI, _V_RHI),
                         Channel("v_qr", "V", "rotor voltage command, q axis", -_V_RHI, _V_RHI),
                         Channel("s_1", "A", "sliding surface S_1 (i_dr loop, eq. 6-19)"),
                         Channel("s_2", "A", "sliding surface S_2 (i_qr loop, eq. 6-19)"))),
        _t("dfig_current_ref", f"{NS}/dfig/cmd/current_ref", JOINT_STATE, "dfig_speed_controller",
           "rotor-current references of the speed loop (one message per 100 Hz step, held between)",
           _CH6_SPEED_RATE, QOS_CONTROL, (
               Channel("i_dr_ref", "A", "i_dr reference (Q_s = 0, eq. 6-18)", -_I_HI, _I_HI),
               Channel("i_qr_ref", "A", "i_qr reference (eq. 6-17)", -_I_HI, _I_HI),
               Channel("t_em_ref", NM, "electromagnetic torque reference (eq. 6-37)", -_TAU_G_HI, _TAU_G_HI),
               Channel("s_3", RADS, "sliding surface S_3 of the speed loop (eq. 6-35)"))),
        _t("dfig_speed_ref", f"{NS}/dfig/speed_ref", JOINT_STATE, "dfig_aero",
           "MPPT speed reference and load-torque estimate (one message per 100 Hz step, held between)",
           _CH6_SPEED_RATE, QOS_CONTROL, (
               Channel("omega_ref", RADS, "generator speed reference lambda_opt v N_GB / R (low-passed)",
                       -50.0, _OMEGA_G_HI),
               Channel("t_load_hat", NM, "load torque estimate T_r (motor convention)", -_TAU_G_HI, _TAU_G_HI))),
        _t("dfig_load", f"{NS}/dfig/load", JOINT_STATE, "dfig_aero",
           "load torque on the generator shaft T_r = -T_aero/N_GB (motor convention; one message "
           "per 100 Hz step, held between)", _CH6_SPEED_RATE,
           QOS_CONTROL, (Channel("t_load", NM, "load torque T_r", -_TAU_G_HI, _TAU_G_HI),)),
    )
})


# ---- chapter 5 (issue 8) ----
# CART 600 kW two-mass turbine, F2 torque loss, region-II torque laws (docs/ch5.md).
# T_G (tau_g) is the high-speed-shaft generator torque throughout; the torque
# reference keeps the chapter-4 key ``cmd_torque`` (same meaning, same channel).
_CART_TAU_HI = 2.0e4  # N*m, ~6x the 3500 N*m CART limit (plausibility, not control)
_CART_TLS_HI = 1.0e6  # N*m, low-speed shaft
CART_SENSOR_CHANNELS: Tuple[Channel, ...] = (
    Channel("omega_r_m", RADS, "rotor speed, measured", -1.0, _OMEGA_R_HI),
    Channel("omega_g_m", RADS, "generator speed, measured", -50.0, _OMEGA_G_HI),
    Channel("tau_g_m", NM, "generator torque (high-speed shaft), measured", -_CART_TAU_HI, _CART_TAU_HI),
    Channel("beta_m", RAD, "blade pitch, measured (0 in region II)", -0.2, 1.8),
    Channel("v_w_m", MS, "effective rotor wind speed, measured (the seed's 'true wind')", -5.0, _V_HI),
)
CART_TRUTH_CHANNELS: Tuple[Channel, ...] = (
    Channel("omega_r", RADS, "rotor speed (true)", -1.0, _OMEGA_R_HI),
    Channel("omega_g", RADS, "generator speed (true)", -50.0, _OMEGA_G_HI),
    Channel("theta_delta", RAD, "low-speed shaft torsion angle (true)"),
    Channel("tau_g", NM, "generator torque, high-speed shaft (true)", -_CART_TAU_HI, _CART_TAU_HI),
    Channel("tau_aero", NM, "aerodynamic rotor torque T_a (true)"),
    Channel("tau_ls", NM, "low-speed shaft torque T_LS, eq. ENERGIES__5_ (true)", -_CART_TLS_HI, _CART_TLS_HI),
    Channel("p_a", W, "aerodynamic power P_a = T_a omega_r (true)", -_P_HI, _P_HI),
    Channel("p_e", W, "electric power P_e = eta_g omega_g T_G (true)", -_P_HI, _P_HI),
    Channel("cp", ONE, "power coefficient (true)"),
    Channel("lambda", ONE, "tip-speed ratio (true)"),
    Channel("v_w", MS, "effective rotor wind speed (true)", -5.0, _V_HI),
    Channel("beta", RAD, "blade pitch (true)", -0.2, 1.8),
)
WIND_ESTIMATE_CHANNELS: Tuple[Channel, ...] = (
    Channel("v_w_hat", MS, "effective wind speed estimate (EKF)", -5.0, _V_HI),
    Channel("tau_aero_hat", NM, "aerodynamic torque at the estimate"),
    Channel("omega_r_hat", RADS, "rotor speed estimate (EKF state, predicted)", -1.0, _OMEGA_R_HI),
)
TORQUE_LAW_CHANNELS: Tuple[Channel, ...] = (
    Channel("e", RADS, "speed tracking error omega_ref - omega (the law's speed)"),
    Channel("s", ONE, "sliding variable of the law (in the law's own surface units)"),
    Channel("omega_r_ref", RADS, "reference omega_r,opt = lambda_opt v_f / R, eq. ENERGIES__8_"),
    Channel("tau_aero_hat", NM, "aerodynamic torque the law uses"),
    Channel("v_w_used", MS, "wind speed the law uses (measured or estimated)", -5.0, _V_HI),
)
TOPICS.update({
    t.key: t
    for t in (
        _t("cart_sensors", f"{NS}/plant/cart/sensors", JOINT_STATE, "plant",
           "CART 600 kW measurements (chapter 5)", 1 / CONTROL_DT, QOS_SENSOR, CART_SENSOR_CHANNELS),
        _t("cart_truth", f"{NS}/plant/cart/truth", JOINT_STATE, "plant",
           "CART 600 kW ground truth for recording and analysis (never read by controllers)",
           1 / CONTROL_DT, QOS_SENSOR, CART_TRUTH_CHANNELS),
        _t("wind_estimate", f"{NS}/observer/wind_estimate", JOINT_STATE, "wind_estimator",
           "effective wind speed estimator (EKF on the one-mass model)", 1 / CONTROL_DT,
           QOS_CONTROL, WIND_ESTIMATE_CHANNELS),
        _t("torque_law", f"{NS}/control/torque_law", JOINT_STATE, "torque_controller",
           "internal signals of the region-II torque law (error, surface, reference)",
           1 / CONTROL_DT, QOS_CONTROL, TORQUE_LAW_CHANNELS),
        _t("cmd_torque_applied", f"{NS}/faults/cmd_torque_applied", JOINT_STATE, "torque_loss",
           "generator torque reference after the actuator fault u_f = zeta_f u (eq. ENERGIES__88_)",
           1 / CONTROL_DT, QOS_CONTROL, TORQUE_CMD_CHANNELS),
    )
})


# ---- issue 12: fault diagnoser ----
#: Model-based FDI of the actuator/system faults (windftc_control.diagnoser):
#: per-blade actuator detection, F5/F6 isolation per blade, F7, F8.
ACTUATOR_FLAG_CHANNELS: Tuple[Channel, ...] = (
    *(Channel(f"pitch{i}", ONE, f"pitch actuator {i} deviates from its nominal model (detected)", 0.0, 1.0)
      for i in (1, 2, 3)),
    *(Channel(f"F5_{i}", ONE, f"pitch actuator {i} isolated as F5 (hydraulic pressure drop)", 0.0, 1.0)
      for i in (1, 2, 3)),
    *(Channel(f"F6_{i}", ONE, f"pitch actuator {i} isolated as F6 (high air content)", 0.0, 1.0)
      for i in (1, 2, 3)),
    Channel("F7", ONE, "drivetrain friction increase isolated (torque balance of eq. 4-7)", 0.0, 1.0),
    Channel("F8", ONE, "converter torque offset isolated (torque reference vs measured torque)", 0.0, 1.0),
)
DIAGNOSER_IDENT_CHANNELS: Tuple[Channel, ...] = (
    *(Channel(f"omega_n{i}", RADS, f"identified pitch natural frequency, blade {i}", 0.0, 100.0)
      for i in (1, 2, 3)),
    *(Channel(f"zeta{i}", ONE, f"identified pitch damping ratio, blade {i}", 0.0, 5.0) for i in (1, 2, 3)),
    Channel("friction_factor", ONE, "estimated drivetrain friction factor (1 = nominal)", -1e3, 1e3),
    Channel("tau_g_offset", NM, "estimated converter torque offset", -_TAU_G_HI, _TAU_G_HI),
    *(Channel(f"r_pitch{i}", ONE, f"pitch residual statistic of blade {i} (EWMA of r^2/sigma^2, 1 = noise)",
              0.0, 1e12) for i in (1, 2, 3)),
    Channel("r_drivetrain", NM, "filtered torque-balance residual of eq. 4-7 (rotor side)", -1e12, 1e12),
    Channel("r_converter", NM, "smoothed converter residual tau_g_m - model(tau_g_ref)", -1e12, 1e12),
)
TOPICS.update({
    "fdi_actuator": _t("fdi_actuator", f"{NS}/diagnoser/fault_flags", JOINT_STATE, "fault_diagnoser",
                       "actuator/system fault flags of the model-based diagnoser (F5-F8)",
                       1 / CONTROL_DT, QOS_CONTROL, ACTUATOR_FLAG_CHANNELS),
    "fdi_ident": _t("fdi_ident", f"{NS}/diagnoser/identified", JOINT_STATE, "fault_diagnoser",
                    "identified actuator/system parameters and residual statistics",
                    1 / CONTROL_DT, QOS_CONTROL, DIAGNOSER_IDENT_CHANNELS),
    "cmd_pitch_ftc": _t("cmd_pitch_ftc", f"{NS}/cmd/pitch_ftc", JOINT_STATE, "fault_diagnoser",
                        "actively accommodated pitch references (equal to cmd_pitch when off)",
                        1 / CONTROL_DT, QOS_CONTROL, PITCH_CMD_CHANNELS),
    "cmd_torque_ftc": _t("cmd_torque_ftc", f"{NS}/cmd/torque_ftc", JOINT_STATE, "fault_diagnoser",
                         "actively accommodated torque reference (equal to cmd_torque when off)",
                         1 / CONTROL_DT, QOS_CONTROL, TORQUE_CMD_CHANNELS),
})


# ---- frames (issue 17) ----
#: Message type of a frame: several samples of one vector topic in one message.
FRAME_MSG = "std_msgs/msg/Float64MultiArray"
#: A port of a container faster than this is published as frames (the recorder cannot
#: take one message per sample of a 5 kHz loop); slower ports one message per sample.
FRAME_ABOVE_HZ = 1000.0


def frame_topic(key: str) -> str:
    """Name of the frame topic of vector topic ``key``: ``<topic>/frames``.

    Layout (``windftc_interfaces.cdr.encode_frame``): ``data`` row-major, one row
    per sample ``[t, c_0 .. c_{n-1}]``: ``t`` the sample's stamp in s (the
    ``header.stamp`` the per-sample message would carry, exact to the ns), then
    the topic's channels in contract order; ``layout.dim[0]`` = (``sample``,
    rows, rows x (1 + n)), ``layout.dim[1]`` = (``t+channels``, 1 + n, 1 + n).
    """
    return TOPICS[key].name + "/frames"
