"""The Rerun recorder: one object every part of harvest-bt logs through.

It owns its own ``rr.RecordingStream`` (never the global one), so several recorders
(or tests) can run in one process. See the package docstring for how to call it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import py_trees
import rerun as rr
import rerun.blueprint as rrb

from harvest_bt.perception.observation import Observation
from harvest_bt.recording import entities as ep
from harvest_bt.recording import images
from harvest_bt.recording.base import BaseRecorder, Color
from harvest_bt.recording.blueprint import default_blueprint
from harvest_bt.recording.columns import ColumnBuffer
from harvest_bt.recording.jsontext import json_text, plain
from harvest_bt.recording.mjcf_geoms import (
    ModelLayout,
    geom_archetypes,
    local_pose,
    model_layout,
    wxyz_to_xyzw,
)
from harvest_bt.recording.null_recorder import NullRecorder
from harvest_bt.recording.outputs import Outputs, open_outputs
from harvest_bt.recording.tree_graph import STATUS_CODES, STATUS_COLORS, TreeSnapshot
from primitives.exceptions import RecordingError

#: A body gets a new pose row when a position coordinate [m] or a quaternion component
#: moved more than this since its last row.
_POSE_TOL = 1e-4
_FAILED_STATUSES = ("failed", "cancelled", "invalid")
_JOINT_POSITIONS = ep.metric_path("joint_positions")
#: Buffered per-step rows (poses, statuses) are sent at least this often [s of wall time]
#: when a viewer is live (``spawn``, ``serve_web``).
FLUSH_PERIOD_S = 1.0
#: ... and this often when the recording goes to a file only (nobody watches it live;
#: every flush costs ~0.3 ms per entity with rows, ~30 ms in an episode).
FILE_FLUSH_PERIOD_S = 10.0


class Recorder(BaseRecorder):
    """Writes a harvest-bt run to Rerun (file, native viewer, web viewer).

    Args:
        stream: The recording stream to write to (its sinks already set).
        outputs: What the stream writes to (for ``close`` and the user).
        pose_rate_hz: Body poses are logged at most this often in simulated time [Hz].
        jpeg_quality: JPEG quality of colour images, 1-100.
        depth_stride: Depth images are subsampled by this factor (1 = full size).
        flush_period_s: Buffered per-step rows are sent at least this often [s of wall
            time] (:data:`FLUSH_PERIOD_S`; ``create`` gives a file-only recording
            :data:`FILE_FLUSH_PERIOD_S`).
    """

    def __init__(
        self,
        stream: rr.RecordingStream,
        outputs: Outputs | None = None,
        *,
        pose_rate_hz: float = 25.0,
        jpeg_quality: int = 75,
        depth_stride: int = 2,
        flush_period_s: float = FLUSH_PERIOD_S,
    ) -> None:
        if not (flush_period_s > 0.0 and math.isfinite(flush_period_s)):
            raise RecordingError(f"flush_period_s must be > 0, got {flush_period_s}", "Recorder")
        if not (pose_rate_hz > 0.0 and math.isfinite(pose_rate_hz)):
            raise RecordingError(f"pose_rate_hz must be > 0, got {pose_rate_hz}", "Recorder")
        if not 1 <= int(jpeg_quality) <= 100:
            raise RecordingError(f"jpeg_quality must be in 1..100, got {jpeg_quality}", "Recorder")
        if int(depth_stride) < 1:
            raise RecordingError(f"depth_stride must be >= 1, got {depth_stride}", "Recorder")
        self._stream = stream
        self._buffer = ColumnBuffer(stream)
        self._last_flush = time.monotonic()
        self._flush_period = float(flush_period_s)
        self._tick: int | None = None
        self._sim: float | None = None
        # The tick and sim time last set on the stream (see _sync_time).
        self._stream_tick: int | None = None
        self._paths_of: dict[int, tuple[ModelLayout, list[str]]] = {}
        self._stream_sim: float | None = None
        self._outputs = outputs or Outputs(sinks=())
        self._pose_period = 1.0 / pose_rate_hz
        self._jpeg_quality = int(jpeg_quality)
        self._depth_stride = int(depth_stride)
        self._closed = False
        self._layouts: dict[int, tuple[mujoco.MjModel, ModelLayout]] = {}
        self._last_pose_t: float | None = None
        self._last_poses: np.ndarray | None = None  # (n, 7): position, quat wxyz
        self._joint_series: dict[int, tuple[np.ndarray, list[str]]] = {}
        self._last_obs_id: int | None = None
        self._last_mask: object | None = None
        self._intrinsics: object | None = None
        self._snapshot: TreeSnapshot | None = None
        self._last_codes: list[int] | None = None
        self._lanes_styled: set[str] = set()
        # Entity paths of the marker and metric names logged so far (a name is checked
        # and joined once, not on every row).
        self._paths: dict[tuple[Any, str], str] = {}

    @classmethod
    def create(
        cls,
        application_id: str = "harvest-bt",
        rrd: str | Path | None = None,
        spawn: bool = False,
        serve_web: bool = False,
        *,
        recording_id: str | None = None,
        grpc_port: int | None = None,
        web_port: int | None = None,
        open_browser: bool = False,
        blueprint: rrb.Blueprint | None = None,
        pose_rate_hz: float = 25.0,
        jpeg_quality: int = 75,
        depth_stride: int = 2,
        flush_period_s: float | None = None,
    ) -> BaseRecorder:
        """Open a recording to the outputs asked for; a NullRecorder when none is asked.

        Args:
            application_id: Rerun application id (the viewer groups recordings by it).
            rrd: Write an .rrd file here (its folder is created).
            spawn: Start the native viewer (``rerun`` on PATH) and stream to it.
            serve_web: Serve the web viewer on localhost and print its URL.
            recording_id: Rerun recording id; a fresh uuid when None.
            grpc_port: Port of the gRPC server for the web viewer (default 9877).
            web_port: Port of the web viewer's HTTP server (default 9090).
            open_browser: Also open the system browser on the web viewer.
            blueprint: View layout; :func:`default_blueprint` when None.
            pose_rate_hz: See :class:`Recorder`.
            jpeg_quality: See :class:`Recorder`.
            depth_stride: See :class:`Recorder`.
            flush_period_s: See :class:`Recorder`; None: :data:`FLUSH_PERIOD_S` with a
                live viewer (``spawn``, ``serve_web``), :data:`FILE_FLUSH_PERIOD_S` to a
                file only.
        """
        if rrd is None and not spawn and not serve_web:
            return NullRecorder()
        stream = rr.RecordingStream(application_id, recording_id=recording_id)
        outputs = open_outputs(
            rrd, spawn, serve_web, grpc_port=grpc_port, web_port=web_port, open_browser=open_browser
        )
        period = flush_period_s
        if period is None:
            period = FLUSH_PERIOD_S if spawn or serve_web else FILE_FLUSH_PERIOD_S
        bp = blueprint if blueprint is not None else default_blueprint()
        stream.set_sinks(*outputs.sinks)
        stream.send_blueprint(bp, make_active=True, make_default=True)
        return cls(
            stream,
            outputs,
            pose_rate_hz=pose_rate_hz,
            jpeg_quality=jpeg_quality,
            depth_stride=depth_stride,
            flush_period_s=period,
        )

    # --- state -------------------------------------------------------------------
    @property
    def enabled(self) -> bool:
        """True until :meth:`close`."""
        return not self._closed

    @property
    def stream(self) -> rr.RecordingStream:
        """The underlying Rerun stream (for logging something this class lacks).

        Its timelines hold the recorder's current tick and sim time.
        """
        self._sync_time()
        return self._stream

    @property
    def web_url(self) -> str | None:
        """URL of the web viewer when serving one."""
        return self._outputs.web_url

    @property
    def rrd(self) -> Path | None:
        """The .rrd file written, if any."""
        return self._outputs.rrd

    def _log(self, path: str, *archetypes: Any, static: bool = False) -> None:
        if self._closed:
            raise RecordingError(f"{path}: the recorder is closed", where=path)
        self._sync_time()
        self._stream.log(path, *archetypes, static=static)

    def set_time(self, tick: int | None = None, sim_time: float | None = None) -> None:
        """Set the ``tick`` and/or ``sim_time`` [s] of the next logs.

        The stream's own timelines are set just before the next log that reads them
        (buffered rows carry their times; setting a Rerun timeline costs ~25 us, and
        the episode sets both every tick).
        """
        if tick is not None and tick != self._tick:
            self._tick = int(tick)
        if sim_time is not None and sim_time != self._sim:
            if not math.isfinite(sim_time):
                raise RecordingError(f"sim_time must be finite, got {sim_time}", where=ep.SIM_TIME)
            self._sim = float(sim_time)

    def _sync_time(self) -> None:
        """Set the stream's timelines to the recorder's tick and sim time where they differ."""
        if self._tick is not None and self._tick != self._stream_tick:
            self._stream.set_time(ep.TICK, sequence=self._tick)
            self._stream_tick = self._tick
        if self._sim is not None and self._sim != self._stream_sim:
            self._stream.set_time(ep.SIM_TIME, duration=self._sim)
            self._stream_sim = self._sim

    def _times(self) -> tuple[int, float]:
        """(tick, sim time) of a buffered row: 0 on a timeline not set yet."""
        return (self._tick or 0, self._sim or 0.0)

    def _path(self, make: Any, name: str) -> str:
        """``make(name)`` (an entity path function of ``entities``), cached per name."""
        key = (make, name)
        path = self._paths.get(key)
        if path is None:
            path = self._paths[key] = make(name)
        return path

    def _maybe_flush(self) -> None:
        now = time.monotonic()
        if now - self._last_flush >= self._flush_period:
            self.flush()

    def flush(self) -> None:
        """Send the buffered per-step rows now (a live viewer then shows them)."""
        self._buffer.flush()
        self._last_flush = time.monotonic()

    # --- robot and plants --------------------------------------------------------
    def _layout(self, model: mujoco.MjModel) -> ModelLayout:
        entry = self._layouts.get(id(model))
        if entry is None or entry[0] is not model:
            entry = (model, model_layout(model))
            self._layouts[id(model)] = entry
        return entry[1]

    def log_model(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Log every drawn geom (static) and every body's pose at ``data.time``.

        ``data`` should hold computed kinematics (after ``mj_forward`` or a step); when
        it does not, they are computed on a copy, never on ``data``.
        """
        layout = self._layout(model)
        posed = data
        if model.nbody > 1 and not np.any(data.xquat[1:, 0]):  # kinematics never computed
            posed = mujoco.MjData(model)
            posed.qpos[:] = data.qpos
            posed.mocap_pos[:] = data.mocap_pos
            posed.mocap_quat[:] = data.mocap_quat
            mujoco.mj_kinematics(model, posed)
        for b in layout.static:
            self._log(layout.body_paths[b], self._pose(posed, int(b)), static=True)
        for g, path, archetype in geom_archetypes(model):
            if archetype is None:
                continue
            self._log(path, local_pose(model, g), archetype, static=True)
        self._last_poses = None
        self.log_body_poses(model, posed, force=True)

    @staticmethod
    def _pose(data: mujoco.MjData, b: int) -> rr.Transform3D:
        return rr.Transform3D(
            translation=data.xpos[b].astype(np.float32),
            quaternion=rr.Quaternion(xyzw=wxyz_to_xyzw(data.xquat[b])),
        )

    def log_body_poses(
        self, model: mujoco.MjModel, data: mujoco.MjData, *, force: bool = False
    ) -> bool:
        """Log moving bodies' world poses at ``data.time``, at most at the pose rate.

        Also logs the actuated joints' positions as ``metrics/joint_positions``.
        Returns True when it logged.
        """
        t = float(data.time)
        last = self._last_pose_t
        if not force and last is not None and last <= t < last + self._pose_period - 1e-12:
            return False
        if self._closed:
            raise RecordingError("log_body_poses: the recorder is closed", where=ep.BODIES)
        layout = self._layout(model)
        self._last_pose_t = t
        self.set_time(sim_time=t)
        tick = self._times()[0]
        ids = layout.moving
        # One (n, 7) row per body: position, then quaternion (w, x, y, z); one tolerance
        # for both halves, so one comparison per instant.
        pose = np.concatenate((data.xpos[ids], data.xquat[ids]), axis=1)
        last_pose = self._last_poses
        if last_pose is not None and not force and len(last_pose) == len(ids):
            changed = _row_max(np.abs(pose - last_pose)) > _POSE_TOL
            if not changed.any():
                pose = last_pose  # nothing moved: the held poses (never written to)
            elif not changed.all():
                pose = np.where(changed[:, None], pose, last_pose)
        else:
            changed = np.ones(len(ids), dtype=bool)
        self._last_poses = pose
        # Rows of every moving body at once; split per body at flush (columns.py).
        self._buffer.add_pose_block(self._moving_paths(layout), tick, t, pose, changed)
        self._log_joints(model, data, tick, t)
        self._maybe_flush()
        return True

    def _moving_paths(self, layout: ModelLayout) -> list[str]:
        """Entity paths of the layout's moving bodies, in ``layout.moving`` order (cached)."""
        entry = self._paths_of.get(id(layout))
        if entry is None or entry[0] is not layout:
            entry = (layout, [layout.body_paths[b] for b in np.asarray(layout.moving).tolist()])
            self._paths_of[id(layout)] = entry
        return entry[1]

    def _log_joints(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int, t: float) -> None:
        entry = self._joint_series.get(id(model))
        if entry is None:
            kinds = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
            joints = sorted(
                {
                    int(model.actuator_trnid[a, 0])
                    for a in range(model.nu)
                    if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
                    and int(model.jnt_type[model.actuator_trnid[a, 0]]) in kinds
                }
            )
            adr = np.array([model.jnt_qposadr[j] for j in joints], dtype=np.int64)
            names = [model.joint(j).name or f"joint{j}" for j in joints]
            entry = (adr, names)
            self._joint_series[id(model)] = entry
            if names:
                self._log(_JOINT_POSITIONS, rr.SeriesLines(names=names), static=True)
        adr, names = entry
        if names:
            self._buffer.add_scalar(_JOINT_POSITIONS, tick, t, data.qpos[adr])

    # --- camera ------------------------------------------------------------------
    def log_camera(
        self,
        obs: Observation,
        leaf_mask: Any | None = None,
        detections: Sequence[Any] | Mapping[str, Any] | None = None,
    ) -> None:
        """Log one frame (colour, depth and pose once per Observation) plus overlays."""
        k = obs.intrinsics
        self.set_time(sim_time=float(obs.sim_time))
        if self._intrinsics != k:
            self._intrinsics = k
            s = self._depth_stride
            self._log(ep.CAMERA_IMAGE, _pinhole(k.matrix(), k.width, k.height), static=True)
            kd = k.matrix() / s
            kd[2, 2] = 1.0
            dw, dh = -(-k.width // s), -(-k.height // s)
            self._log(ep.CAMERA_DEPTH, _pinhole(kd, dw, dh), static=True)
            self._log(
                ep.CAMERA_LEAF_MASK,
                rr.AnnotationContext([(0, "background", (0, 0, 0, 0)), (1, "leaf", (0, 220, 0))]),
                static=True,
            )
        if self._last_obs_id != id(obs):
            self._last_obs_id = id(obs)
            pose = np.asarray(obs.cam_to_world, dtype=float)
            self._log(ep.CAMERA, rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3]))
            self._log(ep.CAMERA_RGB, images.jpeg(obs.rgb, self._jpeg_quality, ep.CAMERA_RGB))
            depth = images.depth_mm(obs.depth, self._depth_stride, ep.CAMERA_DEPTH_IMAGE)
            self._log(ep.CAMERA_DEPTH_IMAGE, rr.DepthImage(depth, meter=1000.0))
        if leaf_mask is not None:
            self._last_mask = leaf_mask
            mask = images.segmentation(leaf_mask, ep.CAMERA_LEAF_MASK)
            if mask.shape != (k.height, k.width):
                raise RecordingError(
                    f"{ep.CAMERA_LEAF_MASK}: mask shape {mask.shape} differs from the image "
                    f"({k.height}, {k.width})",
                    where=ep.CAMERA_LEAF_MASK,
                )
            self._log(ep.CAMERA_LEAF_MASK, rr.SegmentationImage(mask, opacity=0.45))
        if detections is not None:
            boxes, labels = _boxes(detections)
            self._log(
                ep.CAMERA_DETECTIONS,
                rr.Boxes2D(array=boxes, array_format=rr.Box2DFormat.XYXY, labels=labels)
                if len(boxes)
                else rr.Clear(recursive=False),
            )

    # --- markers -----------------------------------------------------------------
    def log_marker(
        self,
        name: str,
        point: Sequence[float],
        label: str = "",
        color: Color | None = None,
        radius: float = 0.01,
        buffered: bool = False,
    ) -> None:
        """Log a point marker ``world/markers/<name>`` with a label shown in 3D.

        ``buffered``: kept with the per-step rows and sent with them (within the flush
        period, or at :meth:`flush`), for a marker logged every few ticks (one
        ``Points3D`` logged at once costs ~0.4 ms).
        """
        path = self._path(ep.marker_path, name)
        p = _point(point, path)
        if buffered:
            if self._closed:
                raise RecordingError(f"{path}: the recorder is closed", where=path)
            self._buffer.add_point(path, *self._times(), p, float(radius), color, label)
            self._maybe_flush()
            return
        self._log(
            path,
            rr.Points3D(
                [p],
                radii=[radius],
                colors=[color] if color is not None else None,
                labels=[label] if label else None,
                show_labels=bool(label),
            ),
        )

    def log_line(
        self,
        name: str,
        start: Sequence[float],
        end: Sequence[float],
        label: str = "",
        color: Color | None = None,
    ) -> None:
        """Log a segment ``world/markers/<name>`` (e.g. IK target to reached tool)."""
        path = ep.marker_path(name)
        strip = [_point(start, path), _point(end, path)]
        self._log(
            path,
            rr.LineStrips3D(
                [strip],
                colors=[color] if color is not None else None,
                labels=[label] if label else None,
                radii=[0.002],
            ),
        )

    # --- tree --------------------------------------------------------------------
    def log_tree(self, root: py_trees.behaviour.Behaviour) -> None:
        """Log the tree's laid-out graph (static): nodes, labels, positions, edges.

        Node colours follow on the timelines (:meth:`log_tree_status`).
        """
        self.flush()  # colours of a previous shape go out before the new shape
        snap = TreeSnapshot.of(root)
        self._snapshot = snap
        self._last_codes = None
        self._log(
            ep.TREE_GRAPH,
            rr.GraphNodes(
                list(snap.keys),
                positions=list(snap.positions),
                labels=list(snap.labels),
                show_labels=True,
            ),
            rr.GraphEdges(list(snap.edges), graph_type="directed"),
            static=True,
        )

    def log_tree_status(self, root: py_trees.behaviour.Behaviour, tick: int | None = None) -> None:
        """Log node colours and status lanes (0 invalid, 1 running, 2 success, 3 failure).

        Only changes are written: a lane holds its last value until the node's status
        changes (read it latest-at). The graph is (re)logged when the tree's shape
        differs from the last one logged.
        """
        if tick is not None:
            self.set_time(tick=tick)
        if self._snapshot is None or not self._snapshot.matches(root):
            self.log_tree(root)
        snap = self._snapshot
        if snap is None:  # pragma: no cover - log_tree always sets it
            raise RecordingError("the tree graph was not logged", where=ep.TREE_GRAPH)
        statuses = snap.statuses(root)
        codes = [STATUS_CODES[s] for s in statuses]
        last = self._last_codes
        if last == codes:
            return
        if self._closed:
            raise RecordingError("log_tree_status: the recorder is closed", where=ep.TREE)
        t_tick, t_sim = self._times()
        self._buffer.add_colors(ep.TREE_GRAPH, t_tick, t_sim, [STATUS_COLORS[s] for s in statuses])
        for i, (key, code) in enumerate(zip(snap.keys, codes, strict=True)):
            if last is not None and last[i] == code:
                continue
            path = ep.status_path(key)
            if path not in self._lanes_styled:
                self._lanes_styled.add(path)
                self._log(
                    path, rr.SeriesLines(names=[key], interpolation_mode="StepAfter"), static=True
                )
            self._buffer.add_scalar(path, t_tick, t_sim, float(code))
        self._last_codes = codes
        self._maybe_flush()

    def log_blackboard(self, changes: Mapping[str, Any]) -> None:
        """Log ``key = value`` lines (values shortened to 200 characters)."""
        if not changes:
            return
        lines = [f"{k} = {_short(v)}" for k, v in sorted(changes.items())]
        self._log(ep.TREE_BLACKBOARD, rr.TextLog("\n".join(lines), level="DEBUG"))

    # --- primitives, perception, metrics ---------------------------------------------
    def log_primitive(self, arm: str, primitive: Any, result: Any | None = None) -> str:
        """Log the primitive's exact JSON on ``primitives/<arm>``; then its result."""
        path = ep.primitive_path(arm)
        text = json_text(primitive)
        self._log(path, rr.TextLog(text, level="INFO"))
        if result is not None:
            self.log_result(arm, result)
        return text

    def log_result(self, arm: str, result: Any) -> str:
        """Log a result on ``primitives/<arm>/result`` (WARN when it failed).

        A result's ``final_error_mm`` also goes to ``metrics/tool_error_mm/<arm>``.
        """
        path = f"{ep.primitive_path(arm)}/result"
        text = json_text(result)
        try:
            parsed = json.loads(text)
        except json.JSONDecodeError:
            parsed = {}
        status = parsed.get("status") if isinstance(parsed, dict) else None
        level = "WARN" if status in _FAILED_STATUSES else "INFO"
        self._log(path, rr.TextLog(text, level=level))
        err = parsed.get("final_error_mm") if isinstance(parsed, dict) else None
        if isinstance(err, int | float) and math.isfinite(err):
            self.log_scalar(f"tool_error_mm/{arm}", float(err))
        return text

    def log_perception(self, question: str, answer: Any, truss: str | None = None) -> None:
        """Log an answer under ``perception/<question>``: JSON, evidence, images, latency.

        An image that is the very array last logged as the camera's leaf mask is not
        logged twice.
        """
        path = ep.perception_path(question)
        record = {"question": question, "truss": truss, "answer": plain(answer)}
        self._log(path, rr.TextLog(json_text(record), level="INFO"))
        evidence = getattr(answer, "evidence", None)
        if evidence:
            doc = json.dumps(plain(evidence), indent=2, sort_keys=True)
            self._log(f"{path}/evidence", rr.TextDocument(doc))
        latency = getattr(answer, "latency_ms", None)
        if isinstance(latency, int | float) and math.isfinite(latency):
            self.log_scalar(f"perception_latency_ms/{question}", float(latency))
        for name, image in (getattr(answer, "images", None) or {}).items():
            if image is self._last_mask:
                continue  # the camera's leaf mask already holds this very array
            where = f"{path}/images/{ep.part(str(name))}"
            self._log(where, images.image_archetype(image, self._jpeg_quality, where))

    def log_scalar(self, name: str, value: float | Sequence[float]) -> None:
        """Log ``value`` (a number or one number per series) under ``metrics/<name>``.

        Buffered like poses: sent within the flush period, or at :meth:`flush`.
        """
        path = self._path(ep.metric_path, name)
        if type(value) is float:  # the common case: one number, nothing to convert
            if self._closed:
                raise RecordingError(f"{path}: the recorder is closed", where=path)
            self._buffer.add_scalar(path, *self._times(), value)
            self._maybe_flush()
            return
        try:
            arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{path}: a scalar must be numeric, got {value!r}", path) from exc
        if arr.ndim != 1:
            raise RecordingError(f"{path}: expected a number or a 1-D list, got {arr.shape}", path)
        if self._closed:
            raise RecordingError(f"{path}: the recorder is closed", where=path)
        self._buffer.add_scalar(path, *self._times(), arr)
        self._maybe_flush()

    def log_report(self, report: Any) -> None:
        """Log the report as the static JSON document ``metrics/report``."""
        self._log(
            ep.REPORT, rr.TextDocument(json_text(report), media_type="text/plain"), static=True
        )

    # --- end ---------------------------------------------------------------------
    def close(self, serve_for_s: float | None = 0.0) -> None:
        """Flush and finish the outputs; when serving the web viewer, serve first.

        Args:
            serve_for_s: Seconds to keep the web viewer up after the run; None serves
                until Ctrl-C (KeyboardInterrupt ends it cleanly). Ignored unless serving.
        """
        if self._closed:
            return
        self.flush()
        self._stream.flush()
        if self._outputs.web_url is not None and (serve_for_s is None or serve_for_s > 0):
            try:
                if serve_for_s is None:
                    print(f"Serving {self._outputs.web_url} - press Ctrl-C to stop.", flush=True)
                    while True:
                        time.sleep(0.5)
                else:
                    time.sleep(float(serve_for_s))
            except KeyboardInterrupt:
                pass
        self._closed = True
        self._stream.flush()
        self._stream.disconnect()


def _row_max(a: np.ndarray) -> np.ndarray:
    """Largest entry of each row (``a.max(axis=1)`` without numpy's Python-level wrapper)."""
    return np.maximum.reduce(a, axis=1)


def _pinhole(k: np.ndarray, width: int, height: int) -> rr.Pinhole:
    return rr.Pinhole(
        image_from_camera=k,
        resolution=[width, height],
        camera_xyz=rr.ViewCoordinates.RDF,
        image_plane_distance=0.25,
    )


def _point(point: Sequence[float], where: str) -> list[float]:
    try:
        p = [float(x) for x in point]
    except (TypeError, ValueError) as exc:
        raise RecordingError(f"{where}: a point needs 3 numbers, got {point!r}", where) from exc
    if len(p) != 3 or not all(math.isfinite(x) for x in p):
        raise RecordingError(f"{where}: a point needs 3 finite numbers, got {point!r}", where)
    return p


def _boxes(detections: Sequence[Any] | Mapping[str, Any]) -> tuple[np.ndarray, list[str]]:
    items: list[tuple[str, Any]]
    if isinstance(detections, Mapping):
        items = [(str(k), v) for k, v in detections.items()]
    else:
        items = [(str(getattr(d, "id", i)), getattr(d, "box", d)) for i, d in enumerate(detections)]
    boxes = np.array([[float(x) for x in box] for _, box in items], dtype=np.float32)
    if len(items) and boxes.shape[1:] != (4,):
        raise RecordingError(
            f"{ep.CAMERA_DETECTIONS}: a detection box is (u0, v0, u1, v1), got {boxes.shape}",
            where=ep.CAMERA_DETECTIONS,
        )
    return boxes.reshape(-1, 4), [label for label, _ in items]


def _short(value: Any, limit: int = 200) -> str:
    if isinstance(value, np.ndarray):
        return f"array{value.shape} {value.dtype}"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        # Only the first fields: a dataclass repr of images or answers with evidence
        # costs milliseconds per tick, and only 200 characters are kept anyway.
        parts = []
        for f in dataclasses.fields(value)[:4]:
            parts.append(f"{f.name}={_short(getattr(value, f.name), 60)}")
        text = f"{type(value).__name__}({', '.join(parts)}, ...)"
        return text if len(text) <= limit else text[: limit - 3] + "..."
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
