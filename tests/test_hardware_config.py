"""Hardware settings: the scenario's ``hardware`` section is checked with messages naming the field;
links that cannot be opened give a HardwareError naming the setting."""

import pytest
from pydrake.common.yaml import yaml_dump_typed

import drake_cable as dc
from drake_cable.config.hardware import HardwareConfig
from drake_cable.errors import HardwareError
from drake_cable.hardware.links import open_transport
from drake_cable.scenario import load_scenario, parse_scenario

HW = "robot: bmarm\nmode: hardware\ncontroller: {rate_hz: 200}\n"


def test_shipped_hardware_scenario():
    s = load_scenario("bmarm_helix_hardware")
    assert s.mode == "hardware" and s.hardware.transport == "lcm" and s.hardware.lcm.lcm_url == "memq://"
    assert s.controller.rate_hz == 200 and s.controller.kp == [20000] and s.controller.kd == [282]
    assert s.theta.alpha == 1e-6 and s.theta.beta == 1.0 and s.q_initial == [0.08, 0, 0, -0.2]
    t = s.trajectory
    assert (t.shape, t.radius, t.height, t.turns, t.plane) == ("spherical_helix", 0.06, 0.012, 3, "xz")


def test_defaults_are_valid_in_both_modes():
    s = parse_scenario(HW, "hw.yaml")
    assert yaml_dump_typed(s.hardware) == yaml_dump_typed(HardwareConfig())  # Drake's structs have no ==
    assert s.hardware.watchdog_periods == 10 and s.hardware.realtime_rate == 1.0
    # a 1 kHz simulation scenario is not held to the hardware event timing
    parse_scenario("robot: bmarm\ncontroller: {rate_hz: 1000}\n", "sim.yaml")


@pytest.mark.parametrize(
    "section, message",
    [
        ("hardware: {transport: can}", "hardware.transport: must be one of lcm, serial"),
        ("hardware: {transport: serial}", "hardware.serial_port: must name the serial device"),
        (
            "hardware: {watchdog_periods: 0}",
            "hardware.watchdog_periods: must be an integer in \\[1, 100000\\]",
        ),
        ("hardware: {lcm: {lcm_url: ''}}", "hardware.lcm.lcm_url: must be set"),
        ("hardware: {status_channel: DRAKE_CABLE_COMMAND}", "hardware.status_channel: must differ"),
        ("hardware: {max_length_rate: -1}", "hardware.max_length_rate: must be positive"),
        ("hardware: {realtime_rate: 0}", "hardware.realtime_rate: must be in \\[0.01, 100\\]"),
        ("hardware: {receive_lead: 0}", "hardware.receive_lead: must be positive"),
        ("hardware: {send_delay: 0.0046}", "hardware.send_delay: receive_lead \\+ send_delay"),
        ("hardware: {forward_dynamics_substeps: 0}", "hardware.forward_dynamics_substeps"),
        ("hardware: {emulator: {drop_probability: 1.5}}", "hardware.emulator.drop_probability: must be in"),
        ("hardware: {emulator: {time_step: 0.005}}", "hardware.emulator.time_step"),
        ("hardware: {emulator: {cable_stiffness: 0}}", "hardware.emulator.cable_stiffness"),
        ("hardware: {emulator: {stop_after: -1}}", "hardware.emulator.stop_after"),
        ("hardware: {emulator: {seed: -2}}", "hardware.emulator.seed"),
        ("hardware: {watchdog: 3}", "watchdog"),  # unknown field
    ],
)
def test_bad_hardware_sections_name_the_field(section, message):
    with pytest.raises(dc.ScenarioError, match=message):
        parse_scenario(HW + section + "\n", "bad.yaml")


def test_links_that_cannot_be_opened_are_named(tmp_path):
    with pytest.raises(HardwareError, match="hardware.serial_port: /dev/no_such_tty: no such device"):
        open_transport(HardwareConfig(transport="serial", serial_port="/dev/no_such_tty"))
    not_a_tty = tmp_path / "file"
    not_a_tty.write_text("")
    with pytest.raises(HardwareError, match=f"hardware.serial_port: cannot open {not_a_tty}"):
        open_transport(HardwareConfig(transport="serial", serial_port=str(not_a_tty)))
    with pytest.raises(HardwareError, match="hardware.serial_port: no serial device"):
        open_transport(HardwareConfig(transport="serial"))
    assert isinstance(HardwareError("x"), dc.DrakeCableError)


def test_build_diagram_rejects_a_transport_in_simulation_mode():
    from drake_cable.closed_loop import build_closed_loop

    with pytest.raises(dc.ScenarioError, match="only used in mode hardware"):
        build_closed_loop(parse_scenario("robot: bmarm\n", "sim.yaml"), lcm=object())
