"""``python -m drake_cable.emulator CONTROL_FD [CLOCK_FD]``: the emulated arm's child process
(started by :class:`drake_cable.emulator.process.EmulatorProcess`, not by hand)."""

import sys

from drake_cable.emulator.process import child_main

if __name__ == "__main__":
    fds = [int(a) for a in sys.argv[1:3]]
    sys.exit(child_main(fds[0], fds[1] if len(fds) > 1 else None))
