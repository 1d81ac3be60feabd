"""The emulated arm: its physics, the arm side of the protocol (real time or lock-step), and the
child process that plays it as another device."""
