"""The DDS set-up every igprm ROS 2 process runs with, and where Nav2's interface was built.

DDS traffic stays on this machine: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, the Fast DDS
profile ``igprm/data/ros/fastdds-loopback.xml`` (UDP on 127.0.0.1 plus shared memory, the
built-in transports off) in ``FASTRTPS_DEFAULT_PROFILES_FILE``, and a ``ROS_DOMAIN_ID``. They
must be in the environment before rclpy is imported, so nothing here imports rclpy.

``nav2_msgs`` (Nav2 Jazzy's ComputePathToPose action) is not on PyPI: ``make ros`` builds it
into ``build/ros/install`` (tools/build_ros_interfaces.sh); :func:`use_interfaces` puts that
install on the import path of the running process.
"""

from __future__ import annotations

import ctypes
import logging
import os
import sys
from pathlib import Path
from typing import Mapping, MutableMapping

from igprm.errors import ParameterError

logger = logging.getLogger(__name__)

#: The Fast DDS profile that keeps every participant on the loopback interface.
LOOPBACK_PROFILE = Path(__file__).resolve().parents[1] / "data" / "ros" / "fastdds-loopback.xml"
DISCOVERY_RANGE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
PROFILES_FILE = "FASTRTPS_DEFAULT_PROFILES_FILE"
DOMAIN_ID = "ROS_DOMAIN_ID"
#: The variables :func:`check_loopback` requires.
LOOPBACK_VARIABLES: tuple[str, ...] = (DISCOVERY_RANGE, PROFILES_FILE, DOMAIN_ID)
#: Domain ids Fast DDS maps to valid ports on Linux (the ROS 2 documentation's safe range).
MAX_DOMAIN_ID = 101
#: Where ``make ros`` installs nav2_msgs, and the variable that names another install.
INTERFACES_ENV = "IGPRM_ROS_INTERFACES"
DEFAULT_INTERFACES = Path(__file__).resolve().parents[3] / "build" / "ros" / "install"


def loopback_environment(domain_id: int, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) with the loopback set-up and
    ``ROS_DOMAIN_ID=domain_id``: the environment to start a ROS 2 process with."""
    if isinstance(domain_id, bool) or not isinstance(domain_id, int) or not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise ParameterError(f"ROS_DOMAIN_ID must be an integer in 0..{MAX_DOMAIN_ID}, got {domain_id!r}")
    env = dict(os.environ if base is None else base)
    env.update({DISCOVERY_RANGE: "LOCALHOST", PROFILES_FILE: str(LOOPBACK_PROFILE), DOMAIN_ID: str(domain_id)})
    return env


def check_loopback(environ: Mapping[str, str] | None = None) -> None:
    """Raise ParameterError unless ``environ`` (default: this process's) keeps DDS on the
    loopback interface: discovery range LOCALHOST, a profiles file that exists and allows
    only 127.0.0.1 and shared memory, and a domain id in 0..101."""
    env = os.environ if environ is None else environ
    missing = [name for name in LOOPBACK_VARIABLES if not env.get(name, "").strip()]
    if missing:
        raise ParameterError(f"ROS 2 needs {', '.join(missing)} set before rclpy is imported (DDS on "
                             f"loopback only: {DISCOVERY_RANGE}=LOCALHOST, {PROFILES_FILE}={LOOPBACK_PROFILE})")
    if env[DISCOVERY_RANGE].strip().upper() != "LOCALHOST":
        raise ParameterError(f"{DISCOVERY_RANGE} is {env[DISCOVERY_RANGE]!r}; DDS stays on loopback: LOCALHOST")
    profile = Path(env[PROFILES_FILE])
    try:
        text = profile.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"{PROFILES_FILE}={profile}: cannot read the Fast DDS profile ({exc.strerror})") from None
    if "<useBuiltinTransports>false</useBuiltinTransports>" not in text or "127.0.0.1" not in text:
        raise ParameterError(f"{PROFILES_FILE}={profile}: not a loopback-only profile (it must turn the built-in "
                             "transports off and allow only 127.0.0.1); use " + str(LOOPBACK_PROFILE))
    domain = env[DOMAIN_ID].strip()
    if not domain.isdigit() or int(domain) > MAX_DOMAIN_ID:
        raise ParameterError(f"{DOMAIN_ID} must be an integer in 0..{MAX_DOMAIN_ID}, got {domain!r}")


def apply_loopback_defaults(environ: MutableMapping[str, str] | None = None) -> list[str]:
    """Fill in the loopback discovery range and profile where they are unset (``igprm ros``
    does this before importing rclpy); returns the names it set. ``ROS_DOMAIN_ID`` is left
    as given (ROS 2's default 0 when unset)."""
    env = os.environ if environ is None else environ
    defaults = {DISCOVERY_RANGE: "LOCALHOST", PROFILES_FILE: str(LOOPBACK_PROFILE)}
    set_now = [name for name in defaults if not env.get(name, "").strip()]
    for name in set_now:
        env[name] = defaults[name]
    return set_now


def interfaces_prefix() -> Path | None:
    """The install prefix of the built nav2_msgs (``$IGPRM_ROS_INTERFACES``, else the
    checkout's ``build/ros/install``), or None when it is not there."""
    text = os.environ.get(INTERFACES_ENV, "").strip()
    prefix = Path(text) if text else DEFAULT_INTERFACES
    return prefix if (prefix / "share" / "nav2_msgs").is_dir() else None


def use_interfaces(prefix: Path | None = None) -> Path | None:
    """Make the nav2_msgs install at ``prefix`` (default :func:`interfaces_prefix`) importable
    in this process: its site-packages on ``sys.path``, the prefix on ``AMENT_PREFIX_PATH``,
    and its libraries loaded (the type support is looked up by library name, which would
    otherwise need ``LD_LIBRARY_PATH`` set before the process started). Returns the prefix
    used, or None when there is none (a nav2_msgs already importable is used as it is)."""
    prefix = interfaces_prefix() if prefix is None else Path(prefix)
    if prefix is None:
        return None
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"
    if str(site) not in sys.path:
        sys.path.insert(0, str(site))
    ament = os.environ.get("AMENT_PREFIX_PATH", "")
    if str(prefix) not in ament.split(os.pathsep):
        os.environ["AMENT_PREFIX_PATH"] = os.pathsep.join(p for p in (str(prefix), ament or sys.prefix) if p)
    for lib in sorted((prefix / "lib").glob("lib*.so")):
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    logger.info("nav2_msgs from %s", prefix)
    return prefix
