"""The n-gon fit gives the vertices it gave before the issue 11 speed-up, on the piece sets.

The reference (``data/ngon_reference.npz``, see ``ngon_reference.py``) holds sensed
contours of the training and held-out pieces at every clutter level and of the
perception bench's outlines, with the fits recorded from the fitter as it was.
"""

from __future__ import annotations

import numpy as np
import pytest

from grasper.perception.ngon import best_ngon, fit_ngon

from .ngon_reference import LIMIT_MM, load

REF = load()


def test_reference_covers_both_piece_sets_and_every_clutter_level() -> None:
    groups = {label.rsplit("/", 2)[0] for label in REF["labels"]}
    for pieces in ("train", "heldout"):
        for clutter in ("none", "low", "high"):
            assert f"{pieces}/{clutter}" in groups
    assert len(REF["contours"]) > 300


@pytest.mark.parametrize("pieces", ["train", "heldout", "bench"])
def test_fit_ngon_gives_the_recorded_vertices(pieces: str) -> None:
    checked = 0
    for label, contour, vertices, n, err in zip(
        REF["labels"], REF["contours"], REF["vertices"], REF["n"], REF["hausdorff_mm"], strict=True
    ):
        if not label.startswith(pieces):
            continue
        fit = fit_ngon(contour, LIMIT_MM)
        assert fit.n == n, label
        np.testing.assert_array_equal(fit.vertices_mm, vertices, err_msg=label)
        assert fit.hausdorff_mm == pytest.approx(err, abs=1e-12), label
        checked += 1
    assert checked > 20


def test_best_ngon_gives_the_recorded_vertices() -> None:
    for k, n, vertices in REF["best"]:
        np.testing.assert_array_equal(best_ngon(REF["contours"][k], n), vertices, err_msg=REF["labels"][k])
