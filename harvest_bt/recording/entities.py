"""Entity paths and timelines of a harvest-bt recording, in one place.

The roots are fixed by the design (``world/``, ``camera/``, ``tree/``,
``primitives/left``, ``primitives/right``, ``perception/``, ``metrics/``); every path
the recorder writes is built here so tests, the replay tool and the blueprint agree.
Names that come from outside (MJCF bodies such as ``plant0/stem``, tree node names)
are escaped into one path part each, so ``plant0/stem`` stays one entity and never
becomes a child of a ``plant0`` entity (which would chain their transforms).
"""

from __future__ import annotations

from functools import lru_cache

import rerun as rr

from primitives.exceptions import RecordingError

#: Timeline of behaviour-tree ticks (sequence).
TICK = "tick"
#: Timeline of simulated time (duration, seconds).
SIM_TIME = "sim_time"

WORLD = "world"
BODIES = "world/bodies"
MARKERS = "world/markers"
CAMERA = "camera"
#: The pinhole entity; images, masks and detections are its children.
CAMERA_IMAGE = "camera/image"
CAMERA_RGB = "camera/image/rgb"
#: A second pinhole at the (reduced) depth resolution; the depth image is its child.
CAMERA_DEPTH = "camera/depth"
CAMERA_DEPTH_IMAGE = "camera/depth/image"
CAMERA_LEAF_MASK = "camera/image/leaf_mask"
CAMERA_DETECTIONS = "camera/image/detections"
TREE = "tree"
TREE_GRAPH = "tree/graph"
TREE_STATUS = "tree/status"
TREE_BLACKBOARD = "tree/blackboard"
PRIMITIVES = "primitives"
PERCEPTION = "perception"
METRICS = "metrics"
#: The episode's report, one static JSON document (read by ``harvest-bt replay``).
REPORT = "metrics/report"

ARMS: tuple[str, ...] = ("left", "right")


@lru_cache(maxsize=8192)
def part(name: str) -> str:
    """Escape an outside name (body, geom, node) into exactly one entity-path part.

    Cached: the recorder builds the same paths (metrics, markers, statuses) every tick.
    """
    if not name:
        raise RecordingError("an entity name must not be empty", where="entity name")
    return str(rr.escape_entity_path_part(name))


def body_path(body_name: str) -> str:
    """Entity of one MuJoCo body: ``world/bodies/<body name>``."""
    return f"{BODIES}/{part(body_name)}"


@lru_cache(maxsize=4096)
def marker_path(name: str) -> str:
    """Entity of one 3D marker: ``world/markers/<name>`` (``/`` in name nests)."""
    return f"{MARKERS}/{_nested(name, 'marker name')}"


def status_path(node_key: str) -> str:
    """Entity of one tree node's status lane: ``tree/status/<node>``."""
    return f"{TREE_STATUS}/{part(node_key)}"


def primitive_path(arm: str) -> str:
    """Text-log entity of one arm: ``primitives/left`` or ``primitives/right``.

    Raises:
        RecordingError: ``arm`` is not ``left`` or ``right``.
    """
    if arm not in ARMS:
        raise RecordingError(
            f"arm {arm!r} is not an arm; valid arms: {', '.join(ARMS)}", where=PRIMITIVES
        )
    return f"{PRIMITIVES}/{arm}"


def perception_path(question: str) -> str:
    """Entity of one perceiver question: ``perception/<question>``."""
    return f"{PERCEPTION}/{part(question)}"


@lru_cache(maxsize=4096)
def metric_path(name: str) -> str:
    """Entity of one scalar series: ``metrics/<name>`` (``/`` in name nests)."""
    return f"{METRICS}/{_nested(name, 'metric name')}"


def _nested(name: str, what: str) -> str:
    parts = [p for p in name.split("/") if p]
    if not parts:
        raise RecordingError(f"{what} {name!r} has no path part", where=what)
    return "/".join(part(p) for p in parts)
