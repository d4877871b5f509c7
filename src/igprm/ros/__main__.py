"""``python -m igprm.ros [--ros-args -p regions_file:=FILE ...]``: run igprm_planner.

DDS is kept on loopback unless the environment says otherwise: ``ROS_AUTOMATIC_DISCOVERY_RANGE``
and ``FASTRTPS_DEFAULT_PROFILES_FILE`` are filled in where unset (:mod:`igprm.ros.env`), before
rclpy is imported. Exit codes as the ``igprm`` command's: 1 for bad input (a parameter, a
regions file), 0 when shut down.
"""

from __future__ import annotations

import logging
import sys
from typing import Sequence

from igprm.errors import IgprmError, ParameterError

logger = logging.getLogger(__name__)


def run(argv: Sequence[str] | None = None) -> int:
    """Set up DDS, find nav2_msgs, start the node with ``argv`` (ROS arguments) and spin.

    Raises:
        ParameterError: rclpy (the ``ros`` extra) is not installed.
        IgprmError: a bad parameter or regions file at start-up.
    """
    from igprm.ros.env import apply_loopback_defaults, use_interfaces

    set_now = apply_loopback_defaults()
    if set_now:
        logger.info("DDS on loopback: set %s", ", ".join(set_now))
    use_interfaces()
    try:
        from igprm.ros.node import spin
    except ModuleNotFoundError as exc:
        raise ParameterError(f"igprm ros needs ROS 2 Jazzy's Python packages ({exc.name} is missing): "
                             "pip install 'igprm[ros]'") from None
    return spin(["igprm_planner", *(sys.argv[1:] if argv is None else argv)])


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: :func:`run`, library errors as one line on stderr (exit 1)."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        return run(argv)
    except IgprmError as exc:
        print(f"igprm ros: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
