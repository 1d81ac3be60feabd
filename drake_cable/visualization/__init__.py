"""Pictures and animations of robots and runs, headless.

* :mod:`~drake_cable.visualization.scene`: the world-frame geometry of a robot at one or many q.
* :mod:`~drake_cable.visualization.run_frames`: a run's trace as animation frames and events.
* :mod:`~drake_cable.visualization.layers`: that geometry as styled drawing primitives.
* :mod:`~drake_cable.visualization.picture`: PNG pictures (matplotlib, Agg).
* :mod:`~drake_cable.visualization.html`: self-contained HTML pages (own canvas viewer).
* :mod:`~drake_cable.visualization.media`: the files ``drake-cable show`` and ``run`` write.
* :mod:`~drake_cable.visualization.browser`: headless Chromium screenshots (tests, docs).
"""

from drake_cable.visualization.media import show_robot, write_run_animation
from drake_cable.visualization.scene import RobotLayout, SceneGeometry, robot_geometry, robot_layout

__all__ = [
    "RobotLayout",
    "SceneGeometry",
    "robot_geometry",
    "robot_layout",
    "show_robot",
    "write_run_animation",
]
