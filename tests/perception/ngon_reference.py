"""Reference n-gon fits on the piece sets, recorded once and compared by ``test_ngon_reference``.

The contours are what perception senses in simulated pictures of the training and
held-out pieces (every clutter level, workcell seed 1, scenes 0..19) and of the
perception bench's outlines; each is stored with the vertices, n and error that
``fit_ngon`` gave when it was recorded (commit 21f3245, before the issue 11 speed-up),
and, for every tenth contour, ``best_ngon`` at n - 1.  Re-record only on purpose:
``python -m tests.perception.ngon_reference`` (it overwrites ``data/ngon_reference.npz``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

DATA = Path(__file__).parent / "data" / "ngon_reference.npz"
LIMIT_MM = 1.5  # the perception default (HAUSDORFF_LIMIT_MM) at recording time
_SCENES = 20


def _ragged(arrays: list[npt.NDArray[np.float64]]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.intp]]:
    return np.concatenate(arrays), np.cumsum([0] + [len(a) for a in arrays])


def load() -> dict[str, list]:
    """The recorded contours and fits: ``contours``, ``labels``, ``vertices``, ``n``,
    ``hausdorff_mm``, and ``best`` (index, n, vertices) for the best_ngon checks."""
    d = np.load(DATA)
    cut = lambda flat, off: [flat[a:b] for a, b in zip(off[:-1], off[1:], strict=True)]  # noqa: E731
    return {
        "contours": cut(d["contours"], d["contour_off"]),
        "labels": [str(s) for s in d["labels"]],
        "vertices": cut(d["vertices"], d["vertex_off"]),
        "n": d["n"].tolist(),
        "hausdorff_mm": d["hausdorff_mm"].tolist(),
        "best": list(zip(d["best_index"].tolist(), d["best_n"].tolist(),
                         cut(d["best_vertices"], d["best_off"]), strict=True)),
    }


def _sensed_contours() -> tuple[list[npt.NDArray[np.float64]], list[str]]:
    from grasper.calibration import CameraCalibration
    from grasper.perception import perceive
    from grasper.perception.bench import bench_image, bench_outlines
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    contours, labels = [], []
    for pieces in ("train", "heldout"):
        for clutter in ("none", "low", "high"):
            world, camera = Workcell(1, pieces=pieces, clutter=clutter, trial=0), OverheadCamera(1)
            for trial in range(_SCENES):
                if trial:
                    world.reset(trial)
                image, cal = camera.capture(world.piece_outlines_mm(), frame=trial)
                for obj in perceive(image, cal).objects:
                    contours.append(np.asarray(obj.contour_mm, dtype=np.float64))
                    labels.append(f"{pieces}/{clutter}/{trial}/{obj.name}")
    cal = CameraCalibration.nominal()
    for n_pieces in (1, 3, 6):
        for variant in range(5):
            for obj in perceive(bench_image(bench_outlines(n_pieces, variant), variant), cal).objects:
                contours.append(np.asarray(obj.contour_mm, dtype=np.float64))
                labels.append(f"bench/{n_pieces}/{variant}/{obj.name}")
    return contours, labels


def record() -> None:
    """Fit every sensed contour with the current fitter and write the reference file."""
    from grasper.perception.ngon import best_ngon, fit_ngon

    contours, labels = _sensed_contours()
    fits = [fit_ngon(c, LIMIT_MM) for c in contours]
    best = [(k, fits[k].n - 1) for k in range(0, len(contours), 10) if fits[k].n > 3]
    best_vs = [best_ngon(contours[k], n) for k, n in best]
    c_flat, c_off = _ragged(contours)
    v_flat, v_off = _ragged([f.vertices_mm for f in fits])
    b_flat, b_off = _ragged(best_vs)
    DATA.parent.mkdir(exist_ok=True)
    np.savez_compressed(
        DATA, contours=c_flat, contour_off=c_off, labels=np.array(labels), vertices=v_flat,
        vertex_off=v_off, n=np.array([f.n for f in fits]), hausdorff_mm=np.array([f.hausdorff_mm for f in fits]),
        best_index=np.array([k for k, _ in best]), best_n=np.array([n for _, n in best]),
        best_vertices=b_flat, best_off=b_off,
    )
    print(f"{len(contours)} contours, {len(best)} best_ngon checks -> {DATA}")  # noqa: T201 - script output


if __name__ == "__main__":  # pragma: no cover - recording script
    record()
