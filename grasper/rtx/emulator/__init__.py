"""The far end of the RTX serial line: the emulated controller and the mechanism (sim side).

Nothing here imports :mod:`grasper.rtx.host`: the controller sees only the bytes on the line.
"""
