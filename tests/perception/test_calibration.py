"""CameraCalibration: the overhead pinhole pixel <-> table mapping."""

from __future__ import annotations

import dataclasses
import doctest

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import grasper.calibration
import grasper.perception.geometry
import grasper.perception.ngon
import grasper.perception.validate
from grasper.calibration import CameraCalibration
from grasper.workcell import WORKSPACE_CENTER_MM, WORKSPACE_HALF_SIZE_MM

NOMINAL = CameraCalibration.nominal()


def test_nominal_covers_the_workspace_at_0_6_mm_per_px() -> None:
    assert NOMINAL.mm_per_px() == pytest.approx(0.6)
    corners = NOMINAL.pixel_to_table([[-0.5, -0.5], [399.5, 399.5]])
    cx, cy = WORKSPACE_CENTER_MM
    h = WORKSPACE_HALF_SIZE_MM
    assert np.allclose(corners, [[cx - h, cy + h], [cx + h, cy - h]])


def test_image_axes_are_a_map_view() -> None:
    uv = NOMINAL.table_to_pixel([[340.0, 0.0], [330.0, 10.0]])
    centre = NOMINAL.table_to_pixel([[330.0, 0.0]])[0]
    assert uv[0, 0] > centre[0] and uv[0, 1] == pytest.approx(centre[1])  # +x -> right
    assert uv[1, 1] < centre[1] and uv[1, 0] == pytest.approx(centre[0])  # +y -> up


def test_yaw_turns_the_view_counter_clockwise() -> None:
    turned = NOMINAL.with_errors(dyaw_deg=90.0)
    # the image's right (+u) now looks along table +y
    xy = turned.pixel_to_table([[turned.cx_px + 10.0, turned.cy_px]])[0]
    assert np.allclose(xy, [330.0, 6.0])


def test_points_above_the_table_look_further_out() -> None:
    edge = [[450.0, 0.0]]
    assert NOMINAL.table_to_pixel(edge, z_mm=6.0)[0, 0] > NOMINAL.table_to_pixel(edge)[0, 0]


@given(
    st.floats(-200, 200), st.floats(-200, 200),
    st.floats(-3, 3), st.floats(-3, 3), st.floats(-5, 5), st.floats(0.98, 1.02), st.floats(0, 20),
)
def test_round_trip(x: float, y: float, dx: float, dy: float, dyaw: float, scale: float, z: float) -> None:
    cal = NOMINAL.with_errors(dx_mm=dx, dy_mm=dy, dyaw_deg=dyaw, scale=scale)
    xy = np.array([[330.0 + x, y]])
    back = cal.pixel_to_table(cal.table_to_pixel(xy, z_mm=z), z_mm=z)
    assert np.allclose(back, xy, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fx_px": 0.0}, "fx_px must be finite and positive, got 0.0"),
        ({"camera_height_mm": -1.0}, "camera_height_mm must be finite and positive, got -1.0"),
        ({"yaw_deg": float("inf")}, "yaw_deg must be finite, got inf"),
        ({"width_px": 0}, "width_px must be a positive int, got 0"),
        ({"height_px": 400.0}, "height_px must be a positive int, got 400.0"),
    ],
)
def test_invalid_calibrations(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError) as err:
        dataclasses.replace(NOMINAL, **kwargs)
    assert str(err.value) == message


def test_bad_point_arrays() -> None:
    with pytest.raises(ValueError, match=r"uv must have shape \(N, 2\), got \(3,\)"):
        NOMINAL.pixel_to_table([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"xy must have shape \(N, 2\), got \(2, 3\)"):
        NOMINAL.table_to_pixel(np.zeros((2, 3)))


@pytest.mark.parametrize(
    "module",
    [grasper.calibration, grasper.perception.geometry, grasper.perception.ngon, grasper.perception.validate],
)
def test_doctests(module: object) -> None:
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)  # type: ignore[arg-type]
    assert result.failed == 0 and result.attempted > 0
