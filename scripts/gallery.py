"""Regenerate the pictures of docs/gallery.md (needs Chromium for the browser stills):

    python scripts/gallery.py [--out docs/gallery]

* ``<robot>.png``: ``drake-cable show <robot>`` for the three bundled robots (matplotlib);
* ``spiderarm_browser.png``: the SpiderArm's HTML scene in headless Chromium;
* ``run_*.png``: stills of run animations in headless Chromium (full runs of shipped
  scenarios, and one SpiderArm rose with a wider interference buffer and a higher hard limit,
  so that the avoidance is active and the run fails: the marks on the timeline).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import drake_cable as dc
from drake_cable.runner import run_scenario
from drake_cable.scenario import apply_overrides, load_scenario
from drake_cable.visualization import browser
from drake_cable.visualization.media import show_robot

SIZE = (1100, 720)
#: (file, scenario, overrides, time [s] of the still, viewer options)
RUN_STILLS = [
    ("run_bmarm_star.png", "bmarm_star", [], 2.6, ""),
    ("run_fastkit_helix.png", "fastkit_helix", [], 6.0, ""),
    (
        "run_spiderarm_rose_marks.png",
        "spiderarm_rose",
        [
            "controller.interference.buffer=0.26",
            "controller.interference.hard_limit=0.252",
            "controller.interference.hard_band=0",
        ],
        20.0,
        "view=iso",
    ),
]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "gallery"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drake_cable_gallery_") as tmp:
        tmp = Path(tmp)
        for name in dc.bundled_models():
            png, page = show_robot(dc.load_robot(name), tmp / "show", png=True, html=True)
            png.replace(out / png.name)
            print(out / png.name)
            if name == "spiderarm":
                print(browser.screenshot(page, out / "spiderarm_browser.png", fragment="play=0", size=SIZE))
        for file, scenario, overrides, t, options in RUN_STILLS:
            s = apply_overrides(load_scenario(scenario), overrides)
            result = run_scenario(s, out_dir=tmp / file)
            status = "success" if result.success else f"failed at {result.summary['failure_time']:.2f} s"
            fragment = f"t={t}&play=0" + (f"&{options}" if options else "")
            shot = browser.screenshot(tmp / file / "animation.html", out / file, fragment=fragment, size=SIZE)
            print(shot, f"({scenario}: {status})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
