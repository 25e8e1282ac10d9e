"""Smoke test of the bridge: Python -> Prolog -> py_call back into grasper -> Python."""

from __future__ import annotations

import janus_swi as janus

import grasper.workcell as workcell


def test_prolog_calls_back_into_a_grasper_module() -> None:
    janus.consult(
        "bridge_smoke",
        data="reach(R) :- py_call('grasper.workcell':'LINK1_MM', A), "
        "py_call('grasper.workcell':'LINK2_MM', B), R is A + B.",
    )
    result = janus.query_once("reach(R)")
    assert result["truth"] is True
    assert result["R"] == workcell.LINK1_MM + workcell.LINK2_MM


def test_inputs_travel_as_bindings_and_failures_do_not_raise() -> None:
    assert janus.query_once("X is Y * 2", {"Y": 21})["X"] == 42
    assert janus.query_once("member(x, L)", {"L": ["a", "b"]})["truth"] is False
