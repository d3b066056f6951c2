"""The view layout a harvest-bt recording opens with.

Left: the 3D scene (robot, plants, markers and the camera frustum) over the metric
plots. Right: the head camera (colour with leaf mask and detections; depth in a second
tab), the behaviour tree graph, and the text logs (primitives per arm, perception,
blackboard) next to the per-node status lanes.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from harvest_bt.recording import entities as ep


def default_blueprint() -> rrb.Blueprint:
    """The default layout; sent with every recording."""
    scene = rrb.Spatial3DView(
        name="scene",
        origin="/",
        contents=[f"/{ep.WORLD}/**", f"/{ep.CAMERA}/**"],
    )
    metrics = rrb.TimeSeriesView(name="metrics", origin=f"/{ep.METRICS}")
    camera = rrb.Tabs(
        rrb.Spatial2DView(name="camera", origin=f"/{ep.CAMERA_IMAGE}"),
        rrb.Spatial2DView(name="depth", origin=f"/{ep.CAMERA_DEPTH}"),
        rrb.Spatial2DView(name="perception images", origin=f"/{ep.PERCEPTION}"),
    )
    tree = rrb.GraphView(name="behaviour tree", origin=f"/{ep.TREE_GRAPH}")
    logs = rrb.Tabs(
        rrb.TextLogView(name="primitives", origin=f"/{ep.PRIMITIVES}"),
        rrb.TextLogView(name="perception", origin=f"/{ep.PERCEPTION}"),
        rrb.TextLogView(name="blackboard", origin=f"/{ep.TREE_BLACKBOARD}"),
        rrb.TimeSeriesView(name="node status", origin=f"/{ep.TREE_STATUS}"),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(scene, metrics, row_shares=[3, 1]),
            rrb.Vertical(camera, tree, logs, row_shares=[2, 2, 2]),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
