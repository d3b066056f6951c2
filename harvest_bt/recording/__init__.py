"""Rerun recording of a harvest-bt run: one recorder every part logs through.

Open one recorder per run and hand it to every part (tree nodes get it in ``setup``)::

    from harvest_bt.recording import Recorder

    rec = Recorder.create(rrd="run.rrd", spawn=False, serve_web=False)  # NullRecorder if
    rec.log_model(model, data)                  # no output is asked; same methods
    tree.add_post_tick_handler(rec.tree_post_tick_handler(sim_time=lambda: data.time))
    # every control step (cheap: logs at most at pose_rate_hz of sim time, 25 Hz):
    rec.log_body_poses(model, data)
    # when a node sends a primitive and when its result arrives:
    rec.set_time(tick=tick, sim_time=data.time)
    rec.log_primitive("right", primitive_dict)  # returns the JSON text logged
    rec.log_result("right", result)             # Result (to_json()), dict or JSON text
    # when the perceiver looks (not every step):
    rec.log_camera(obs, leaf_mask=mask, detections=trusses)  # TrussRef list, boxes, or dict
    rec.log_perception("occlusion", answer, truss="plant0/truss0")
    rec.log_marker("cut_point/estimated", xyz, label="cut point (estimated)")
    rec.log_marker("cut_point/true", xyz, label="ground truth (scoring only)")
    rec.log_marker("ik/right/target", xyz); rec.log_marker("ik/right/reached", xyz)
    rec.log_scalar("trusses_harvested", n); rec.log_scalar("real_time_factor", rtf)
    rec.log_report(report)  # at the end: `harvest-bt replay run.rrd` reads it back
    rec.close()        # with serve_web: keeps serving until Ctrl-C (close(serve_for_s=0) not)

Per-step rows (body poses, node statuses, scalars) are buffered and sent as columns
at least once a second of wall time with a live viewer, every ten seconds to a file
only (``flush_period_s``; ``rec.flush()`` sends them now; ``close`` sends the rest),
which keeps the cost per control step to a few microseconds and the files small.

Trees ticked without a ``BehaviourTree`` can call ``rec.log_tree_status(root, tick)``
after each tick instead of the handler. ``with Recorder.create(...) as rec:`` closes it.

Entity layout (timelines ``tick`` = tree tick, ``sim_time`` = simulated seconds):

- ``world/bodies/<body>`` pose of each body (moving ones over sim time, ~25 Hz, only
  when moved); ``world/bodies/<body>/<geom>`` each visual geom as a Rerun primitive
  or mesh (static). Names are escaped so ``plant0/stem`` is one entity.
- ``world/markers/<name>`` 3D points and segments.
- ``camera`` camera pose; ``camera/image`` pinhole with ``rgb`` (JPEG), ``leaf_mask``
  (segmentation) and ``detections`` (boxes); ``camera/depth`` pinhole at reduced
  resolution with ``image`` (uint16 mm depth).
- ``tree/graph`` nodes (laid out, coloured by status) and directed edges;
  ``tree/status/<node>`` status lanes (0 invalid, 1 running, 2 success, 3 failure,
  written on change); ``tree/blackboard`` changed keys.
- ``primitives/<arm>`` the exact JSON of each primitive sent
  (``json.dumps(obj, sort_keys=True)``); ``primitives/<arm>/result`` its result.
- ``perception/<question>`` answer JSON, ``.../evidence`` document, ``.../images/<name>``.
- ``metrics/<name>`` scalars (``joint_positions``, ``tool_error_mm/<arm>``,
  ``perception_latency_ms/<question>``, and whatever callers add).

- ``metrics/report`` the episode's report (static JSON document), if logged.

Read a recording back with :mod:`harvest_bt.recording.readback`; re-run one with
:mod:`harvest_bt.recording.replay` (``harvest-bt replay``).
"""

from __future__ import annotations

from harvest_bt.recording.base import BaseRecorder, blackboard_changes
from harvest_bt.recording.blueprint import default_blueprint
from harvest_bt.recording.jsontext import json_text
from harvest_bt.recording.null_recorder import NullRecorder
from harvest_bt.recording.recorder import Recorder
from harvest_bt.recording.tree_graph import STATUS_CODES, STATUS_COLORS, TreeSnapshot

__all__ = [
    "STATUS_CODES",
    "STATUS_COLORS",
    "BaseRecorder",
    "NullRecorder",
    "Recorder",
    "TreeSnapshot",
    "blackboard_changes",
    "default_blueprint",
    "json_text",
]
