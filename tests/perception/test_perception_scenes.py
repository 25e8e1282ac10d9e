"""Perception on rendered scenes recovers each piece's outline within the documented error."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest
import shapely

from grasper.calibration import CameraCalibration
from grasper.perception import (
    HAUSDORFF_LIMIT_MM,
    SENSING_ERROR_MM,
    ObjectFacts,
    PerceptionResult,
    perceive,
)
from grasper.perception.geometry import hausdorff_mm
from grasper.perception.ngon import best_ngon
from grasper.sim.camera import OverheadCamera
from grasper.workcell import WORKSPACE_CENTER_MM

from .shapes import CX, CY, scene, square

SEEDS = (0, 1, 2)


def _calibration_error_mm(outline: npt.NDArray[np.float64], true: CameraCalibration,
                          nominal: CameraCalibration) -> float:
    """Largest displacement of the outline's points by the calibration error, mm."""
    seen = nominal.pixel_to_table(true.table_to_pixel(outline))
    return float(np.linalg.norm(seen - outline, axis=1).max())


def _match(result: PerceptionResult, outline: npt.NDArray[np.float64]) -> ObjectFacts:
    centre = outline.mean(axis=0)
    return min(result.objects, key=lambda o: float(np.linalg.norm(o.contour_mm.mean(axis=0) - centre)))


@pytest.fixture(scope="module", params=SEEDS)
def rendered(request: pytest.FixtureRequest) -> tuple[OverheadCamera, list, PerceptionResult]:
    seed = int(request.param)
    shapes = scene(seed)
    cam = OverheadCamera(seed)
    image, cal = cam.capture([o for _, o, _ in shapes])
    return cam, shapes, perceive(image, cal)


def test_every_piece_is_found_once(rendered) -> None:
    _, shapes, result = rendered
    assert len(result.objects) == len(shapes)
    assert result.merged == () and result.at_edge == () and result.outcome == "ok"
    assert len({_match(result, o).name for _, o, _ in shapes}) == len(shapes)


def test_outline_within_documented_error(rendered) -> None:
    cam, shapes, result = rendered
    nominal = cam.nominal_calibration
    for name, outline, _ in shapes:
        obj = _match(result, outline)
        ngon = np.array(obj.vertices_mm)
        # what the camera shows: the true outline seen through the true calibration
        seen = nominal.pixel_to_table(cam.true_calibration.table_to_pixel(outline))
        assert hausdorff_mm(seen, obj.contour_mm) <= SENSING_ERROR_MM, name
        assert hausdorff_mm(seen, ngon) <= SENSING_ERROR_MM + HAUSDORFF_LIMIT_MM, name
        bound = _calibration_error_mm(outline, cam.true_calibration, nominal)
        assert hausdorff_mm(outline, ngon) <= bound + SENSING_ERROR_MM + HAUSDORFF_LIMIT_MM, name


def test_calibration_error_is_felt(rendered) -> None:
    """The recovered outline is displaced from the truth by about the calibration error:
    perception reads through the nominal calibration and does not see the true one."""
    cam, shapes, result = rendered
    for _, outline, _ in shapes:
        bound = _calibration_error_mm(outline, cam.true_calibration, cam.nominal_calibration)
        sensed = shapely.Polygon(_match(result, outline).contour_mm).centroid
        true = shapely.Polygon(outline).centroid
        assert sensed.distance(true) <= bound + 0.3
    errors = cam.errors
    assert max(abs(errors.dx_mm), abs(errors.dy_mm)) > 0.05  # the seeds used do have errors


def test_reported_hausdorff_is_the_shapely_value(rendered) -> None:
    _, _, result = rendered
    for obj in result.objects:
        reference = hausdorff_mm(obj.contour_mm, np.array(obj.vertices_mm))
        assert obj.hausdorff_mm <= HAUSDORFF_LIMIT_MM
        assert obj.hausdorff_mm == pytest.approx(reference, abs=0.05)


def test_n_is_minimal(rendered) -> None:
    _, _, result = rendered
    for obj in result.objects:
        assert obj.n == len(obj.vertices_mm) >= 3
        fewer = best_ngon(obj.contour_mm, obj.n - 1)
        assert len(fewer) == obj.n - 1
        assert hausdorff_mm(obj.contour_mm, fewer) > HAUSDORFF_LIMIT_MM, obj.name


def test_polygons_get_their_true_vertex_count(rendered) -> None:
    _, shapes, result = rendered
    for name, outline, vertices in shapes:
        if vertices is not None:
            assert _match(result, outline).n == vertices, name


def test_vertices_are_ccw_and_names_by_distance(rendered) -> None:
    _, _, result = rendered
    assert [o.name for o in result.objects] == [f"o{k}" for k in range(1, len(result.objects) + 1)]
    centre = np.asarray(WORKSPACE_CENTER_MM)
    dists = [np.linalg.norm(o.contour_mm.mean(axis=0) - centre) for o in result.objects]
    assert dists == sorted(dists)
    for obj in result.objects:
        v = np.array(obj.vertices_mm)
        assert 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0


def test_tighter_limit_needs_more_vertices() -> None:
    cam = OverheadCamera(5)
    image, cal = cam.capture([scene(0)[3][1]])  # the heart
    loose = perceive(image, cal, hausdorff_limit_mm=2.0).objects[0]
    tight = perceive(image, cal, hausdorff_limit_mm=0.8).objects[0]
    assert tight.n > loose.n
    assert tight.hausdorff_mm <= 0.8 and loose.hausdorff_mm <= 2.0


def test_empty_workspace() -> None:
    image, cal = OverheadCamera(3).capture([])
    result = perceive(image, cal)
    assert result.empty and result.objects == () and result.target is None
    assert result.outcome == "empty"


def test_touching_pieces_are_one_merged_blob() -> None:
    image, cal = OverheadCamera(4).capture([square(CX - 21, CY, 44.0), square(CX + 21, CY + 10, 44.0)])
    result = perceive(image, cal)
    assert [o.name for o in result.objects] == ["o1"]
    assert result.merged == ("o1",) and result.outcome == "target_merged"


def test_separate_pieces_are_not_merged() -> None:
    image, cal = OverheadCamera(4).capture([square(CX - 30, CY, 44.0), square(CX + 30, CY + 10, 44.0)])
    result = perceive(image, cal)
    assert len(result.objects) == 2 and result.merged == ()


def test_piece_over_the_image_edge() -> None:
    image, cal = OverheadCamera(6).capture([square(CX, CY, 40.0), square(CX + 110, CY - 40, 40.0)])
    result = perceive(image, cal)
    assert len(result.objects) == 2
    assert result.at_edge == ("o2",) and result.outcome == "ok"


def test_target_over_the_image_edge() -> None:
    image, cal = OverheadCamera(6).capture([square(CX + 110, CY, 40.0)])
    assert perceive(image, cal).outcome == "target_at_edge"


def test_specks_are_dropped() -> None:
    image, cal = OverheadCamera(7).capture([square(CX, CY, 40.0), square(CX + 70, CY + 70, 5.0)])
    result = perceive(image, cal)
    assert len(result.objects) == 1 and result.specks == 1
