"""The UMI RTX arm's serial line, both ends of it.

* :mod:`grasper.rtx.host` is the host's end: what GRASPER's executor drives, on a real
  arm or an emulated one (planner side): the link (framing, 8 ms spacing, IP selection,
  resync), the driver (named motors), homing, nominal kinematics and the table-frame arm.
* :mod:`grasper.rtx.emulator` is the far end, standing in for the controller box and the
  mechanism (simulator side): the two IPs, their axes, the mechanism behind them, fault
  injection, and the two lines that carry the bytes, a pseudo-terminal (``grasper
  emulator``, any client) and an in-process line (simulated trials).
* Both ends share only the facts of the arm: :mod:`grasper.rtx.protocol` (the bytes on the
  wire, pure), :mod:`grasper.rtx.joints` (which motor sits on which IP and controller,
  encoder scales, limits) and :mod:`grasper.rtx.errors`.  Neither end imports the other
  (``tests/rtx/test_layout.py``); only the benchmarks use both, :mod:`grasper.rtx.bench`
  in this process and :mod:`grasper.rtx.latency` through ``grasper emulator``.
"""
