"""The fixed-margin layout of the run plots: every label on the canvas, no axes over another's
labels (the cheap layout replaced matplotlib's tight_layout, so this is what could go wrong)."""

import numpy as np
import pytest

from drake_cable.plotting import lay_out, new_figure


def texts_of(fig):
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    for ax in fig.axes:
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        xs = [lab for v, lab in zip(ax.get_xticks(), ax.get_xticklabels()) if x0 <= v <= x1]
        ys = [lab for v, lab in zip(ax.get_yticks(), ax.get_yticklabels()) if y0 <= v <= y1]
        items = [ax.title, ax.xaxis.label, ax.yaxis.label, *xs, *ys]  # the ticks drawn (in view)
        for t in items:
            if t.get_visible() and t.get_text():
                yield ax, t.get_window_extent(renderer)


@pytest.mark.parametrize("shared", [True, False])
def test_labels_stay_on_the_canvas_and_off_the_next_axes(shared):
    t = np.linspace(0.0, 10.0, 200)
    fig, axes = new_figure(3, 1, figsize=(8, 4.8), sharex=shared)
    for k, ax in enumerate(axes):
        ax.plot(t, 0.5955 + 1e-3 * np.sin(t * (k + 1)))  # wide tick labels: 0.5945 …
        ax.set_ylabel("‖e‖ [mm]")
        ax.set_xlabel("t [s]" if (k == 2 or not shared) else "")
    axes[0].set_title("bmarm_star (bmarm): operational-space tracking")
    lay_out(fig)
    width, height = fig.canvas.get_width_height()
    boxes = list(texts_of(fig))
    assert len(boxes) > 12  # titles, labels and the tick labels in view
    for _, box in boxes:
        assert box.x0 >= 0 and box.y0 >= 0 and box.x1 <= width and box.y1 <= height, box
    renderer = fig.canvas.get_renderer()
    frames = [ax.get_window_extent(renderer) for ax in axes]
    for ax, box in boxes:  # a label of one axes never lies inside another axes' frame
        for other, frame in zip(axes, frames):
            if other is not ax:
                assert not box.overlaps(frame), (box, frame)
