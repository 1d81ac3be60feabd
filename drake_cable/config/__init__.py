"""The settings of drake-cable: plain dataclasses, one module per section of a scenario file,
each with ``problems()`` listing what is wrong with its values (checked once, where the setting
is defined). They import nothing of the project but :mod:`drake_cable.errors`.

* :mod:`~drake_cable.config.scenario`: :class:`Scenario` (the whole file) and θ;
* :mod:`~drake_cable.config.trajectory`, :mod:`~drake_cable.config.controller`,
  :mod:`~drake_cable.config.simulation` (simulation and feedback), :mod:`~drake_cable.config.learning`
  (ILC), :mod:`~drake_cable.config.hardware` (the link and the emulated arm).
"""
