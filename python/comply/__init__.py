"""comply: compliance-map synthesis for force-controlled robotic assembly.

Load a task, sample or build its compliance map, query it, run closed-loop campaigns::

    import comply, numpy as np
    task = comply.Task.load("tasks/block_tracking.toml")
    cmap = task.build(samples=100_000)
    hit = cmap.query([0, 0, 9.32, 0, 0.126, 0])          # comply.Hit or None
    batch = cmap.query_batch(np.zeros((1000, 6)))         # dict of numpy arrays
    report = task.simulate(cmap, trials=100)              # dict, as `comply simulate --report`

Units: wrenches are (fx, fy, fz, mx, my, mz) in N and N·m about the moving part's reference
point, world axes; twists are (vx, vy, vz, wx, wy, wz) in m/s and rad/s, world axes, with
‖S v‖ = 1. Reports are the dicts `json.load` makes of the CLI's report files.

Errors raise ``comply.BadInput`` (the input is at fault; the message names the file, line and
key) or its base ``comply.Error``.
"""

from ._comply import BadInput, Error, Hit, Map, Task, __version__


class ComplyWarning(UserWarning):
    """Something that may be wrong but stops nothing (a task warning, a shard that touched nothing)."""


__all__ = ["BadInput", "ComplyWarning", "Error", "Hit", "Map", "Task", "__version__"]
