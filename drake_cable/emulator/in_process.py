"""An emulated arm in this process, on a fresh in-process link (a ``memq://`` LCM pair or a
pseudo-terminal): in real time it runs in a thread; in lock-step the loop's clock drives it.
(For the arm as another device, in its own process, see :mod:`drake_cable.emulator.process`.)"""

from __future__ import annotations

from dataclasses import dataclass

from drake_cable.emulator.arm import ArmEmulator
from drake_cable.emulator.lockstep import DirectArmClock
from drake_cable.hardware.links import memq_link, pty_link
from drake_cable.hardware.transport import Transport

__all__ = ["EmulatedArm", "emulated_arm"]


@dataclass
class EmulatedArm:
    """An :class:`~drake_cable.emulator.arm.ArmEmulator` in this process and the controller end of its link.

    Attributes:
        emulator: the emulator (a running thread in real time; idle until advanced in lock-step).
        transport: the controller end, for ``build_closed_loop(scenario, transport=...)``.
        via: ``"lcm"`` (in-process ``memq://``) or ``"serial"`` (a pseudo-terminal).
        device: the pty's slave path (serial), else "".
        clock: the lock-step clock for ``build_closed_loop(..., clock=...)`` (lock-step), else None.
    """

    emulator: object
    transport: Transport
    via: str
    device: str = ""
    clock: object = None

    def stop(self) -> None:
        """Stop the emulator (the arm stops answering; the links stay open)."""
        self.emulator.stop()

    def close(self) -> None:
        self.emulator.stop()
        for t in (self.transport, self.emulator.transport):
            if not t.closed:
                t.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def emulated_arm(
    scenario, via: str = "lcm", *, config=None, start: bool = True, lockstep: bool = False
) -> EmulatedArm:
    """An emulated arm for ``scenario`` (its robot at q_initial, ``config`` or
    ``scenario.hardware.emulator``) in this process on a fresh link: in real time it runs in a
    thread (started unless ``start`` is False); in lock-step it is advanced by :attr:`EmulatedArm.clock`."""
    hw = scenario.hardware
    if via == "lcm":
        controller, arm = memq_link(hw)
        device = ""
    elif via == "serial":
        controller, arm, device = pty_link(hw)
    else:
        raise ValueError(f"via: must be 'lcm' or 'serial', got {via!r}")
    try:
        emulator = ArmEmulator.from_scenario(scenario, arm, config=config)
    except BaseException:
        controller.close()
        arm.close()
        raise
    clock = DirectArmClock(emulator) if lockstep else None
    if start and not lockstep:
        emulator.start()
    return EmulatedArm(emulator, controller, via, device, clock)
