"""The host's end of the RTX serial line (planner side): link, driver, homing, kinematics, arm.

Nothing here imports :mod:`grasper.rtx.emulator`: the host sees only the bytes on the line.
"""
