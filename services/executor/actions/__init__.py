"""The primitive actions, run through physics and checked in the world afterwards.

`Executor` (`executor.py`) is the sim core's whole API: navigate_to, pick_up, put_down, open
(open_box, open_drawer), inject_fault, snapshot, ground_truth, semantic_map and reset. One
action runs at a time; a second request while one runs raises `BusyError`. An unknown id raises
`UnknownNameError` listing the known ids. Everything else, failures in the world included, comes
back as an `ActionResult`. Each action's motion is a module of its own: `navigate`, `pick`,
`put_down` (`two_arm` for a hold with both arms, `placing` for where an object is set down),
`open_container`. None of them sees the `Executor`: each gets an `ActionContext` and returns an
`Outcome` (`context`), and the Executor keeps what the outcome says is held; `common` holds the
failure they raise and the thresholds that judge them.
"""

from services.executor.actions.common import OPEN_SUCCESS_FRACTION, ActionFailed
from services.executor.actions.executor import Executor

__all__ = ["OPEN_SUCCESS_FRACTION", "ActionFailed", "Executor"]
