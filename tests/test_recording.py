"""The recorder, read back with Rerun's own reader (and the ``rerun rrd`` CLI)."""

from __future__ import annotations

import inspect
import json
import math
import os
import shutil
import signal
import subprocess

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import py_trees
import pytest

from harvest_bt.perception.observation import Intrinsics, Observation
from harvest_bt.recording import (
    STATUS_CODES,
    BaseRecorder,
    NullRecorder,
    Recorder,
    TreeSnapshot,
    blackboard_changes,
    json_text,
)
from harvest_bt.recording import entities as ep
from harvest_bt.recording.mjcf_geoms import drawn_geoms, model_layout
from harvest_bt.recording.readback import read_recording
from primitives.exceptions import HarvestBTError, RecordingError
from primitives.executor.result import Reason, Result, Status

SMALL_MJCF = """
<mujoco model="small">
  <option timestep="0.002"/>
  <asset>
    <mesh name="tet" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/>
    <material name="red" rgba="0.9 0.1 0.1 1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.3 0.3 0.3 1"/>
    <camera name="head" pos="-0.6 0 1.0" xyaxes="0 -1 0 0.5 0 1" fovy="60"/>
    <body name="plant0/stem" pos="0.5 0 0">
      <geom name="plant0/stem/geom" type="cylinder" size="0.01 0.5" pos="0 0 0.5"
            rgba="0.2 0.6 0.2 1"/>
    </body>
    <body name="arm" pos="0 0 0.5">
      <joint name="arm/hinge" type="hinge" axis="0 0 1"/>
      <geom name="arm/link" type="capsule" size="0.02 0.15" pos="0.15 0 0" euler="0 90 0"
            group="2" rgba="0.8 0.8 0.2 1"/>
      <geom name="arm/link_col" type="capsule" size="0.02 0.15" pos="0.15 0 0"
            euler="0 90 0" group="3"/>
      <body name="arm/tool" pos="0.3 0 0">
        <geom name="arm/tool/box" type="box" size="0.02 0.03 0.04" material="red"/>
        <geom name="arm/tool/mesh" type="mesh" mesh="tet"/>
      </body>
    </body>
    <body name="ball" pos="0.3 0.3 1">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.05" rgba="0.9 0.2 0.1 1"/>
      <geom name="egg" type="ellipsoid" size="0.02 0.03 0.04" pos="0 0 0.08"/>
    </body>
    <body name="hidden_only" pos="0 1 0.2">
      <geom name="hidden_box" type="box" size="0.05 0.05 0.05" group="3"/>
    </body>
  </worldbody>
  <actuator>
    <position name="arm/hinge" joint="arm/hinge" kp="5"/>
  </actuator>
</mujoco>
"""


@pytest.fixture
def small() -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_string(SMALL_MJCF)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _entity(*parts: str) -> str:
    return "/" + "/".join(parts)


# --- model and poses -------------------------------------------------------------------
def test_every_visual_geom_becomes_a_rerun_primitive(small, tmp_path):
    model, data = small
    path = tmp_path / "model.rrd"
    rec = Recorder.create(rrd=path)
    rec.log_model(model, data)
    rec.close()
    got = read_recording(path)
    body = ep.body_path
    expected = {
        f"/{body('world')}/floor": "Boxes3D:half_sizes",
        f"/{body('plant0/stem')}/geom": "Cylinders3D:lengths",
        f"/{body('arm')}/link": "Capsules3D:lengths",
        f"/{body('arm/tool')}/box": "Boxes3D:half_sizes",
        f"/{body('arm/tool')}/mesh": "Mesh3D:vertex_positions",
        f"/{body('ball')}/ball": "Ellipsoids3D:half_sizes",
        f"/{body('ball')}/egg": "Ellipsoids3D:half_sizes",
        f"/{body('hidden_only')}/hidden_box": "Boxes3D:half_sizes",
    }
    for entity, component in expected.items():
        assert component in got.components_of(entity), (entity, got.components_of(entity))
        assert "Transform3D:translation" in got.components_of(entity)
        assert entity in got.static_paths
    # The collision duplicate (group 3) of a body with visual geoms is not drawn.
    assert not any("link_col" in p for p in got.entity_paths)
    # plant0/stem is one entity, not a child of a "plant0" entity.
    assert f"/{body('plant0/stem')}" in got.entity_paths
    assert "/world/bodies/plant0" not in got.entity_paths
    # Shapes and colours come from the model: sphere radius, material colour.
    ball = got.component(f"/{body('ball')}/ball", "Ellipsoids3D:half_sizes")[0].value
    assert ball == [pytest.approx([0.05, 0.05, 0.05])]
    box_colour = got.component(f"/{body('arm/tool')}/box", "Boxes3D:colors")[0].value
    rgba = [(box_colour[0] >> shift) & 255 for shift in (24, 16, 8, 0)]
    assert rgba == pytest.approx([0.9 * 255, 0.1 * 255, 0.1 * 255, 255], abs=1)  # material
    mesh = got.component(f"/{body('arm/tool')}/mesh", "Mesh3D:vertex_positions")[0].value
    assert len(mesh) == 4


def test_layout_splits_moving_and_static_bodies(small):
    model, _ = small
    layout = model_layout(model)
    names = {model.body(int(b)).name for b in layout.moving}
    assert names == {"arm", "arm/tool", "ball"}
    assert {model.body(int(b)).name for b in layout.static} == {
        "world",
        "plant0/stem",
        "hidden_only",
    }
    drawn = {model.geom(g).name for g in drawn_geoms(model)}
    assert "arm/link_col" not in drawn and "hidden_box" in drawn


def test_body_poses_follow_physics_at_the_pose_rate(small, tmp_path):
    model, data = small
    path = tmp_path / "poses.rrd"
    rec = Recorder.create(rrd=path, pose_rate_hz=25.0)
    rec.log_model(model, data)
    data.ctrl[0] = 1.0
    logged = 0
    for _ in range(500):  # 1 s of simulated time
        mujoco.mj_step(model, data)
        logged += rec.log_body_poses(model, data)
    rec.close()
    assert logged == 25
    got = read_recording(path)
    tool = got.component(f"/{ep.body_path('arm/tool')}", "Transform3D:translation")
    # One pose at start, then about 25 per simulated second, on the sim_time timeline.
    assert 20 <= len(tool) <= 27
    assert all(r.sim_time is not None for r in tool)
    assert tool[-1].value[0] == pytest.approx(data.xpos[model.body("arm/tool").id], abs=2e-4)
    # Static bodies are posed once, statically; never on a timeline.
    stem = got.component(f"/{ep.body_path('plant0/stem')}", "Transform3D:translation")
    assert len(stem) == 1 and stem[0].sim_time is None
    joints = got.scalars("metrics/joint_positions")
    assert len(joints) == len(tool)
    assert joints[-1].value == pytest.approx([data.qpos[0]], abs=1e-9)


def test_pose_rows_do_not_depend_on_how_often_they_are_flushed(small, tmp_path):
    """Poses are kept as one array row per instant and split per body at flush.

    Flushing after every row or once at close gives the same rows per body; a body that
    comes to rest (the ball on the floor) gets no more rows.
    """
    model, _ = small
    got = {}
    for period in (1e-9, 3600.0):
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        path = tmp_path / f"poses_{period}.rrd"
        rec = Recorder.create(rrd=path, flush_period_s=period)
        rec.log_model(model, data)
        data.ctrl[0] = 1.0
        for step in range(1500):  # 3 s: the ball falls and rests
            mujoco.mj_step(model, data)
            rec.set_time(tick=step // 5)
            rec.log_body_poses(model, data)
        rec.close()
        read = read_recording(path)
        got[period] = {
            key: [(r.tick, r.sim_time, r.value) for r in rows]
            for key, rows in read.rows.items()
            if key[0].startswith("/world/bodies/") and key[0] not in read.static_paths
        }
    assert got[1e-9] == got[3600.0]
    tool = got[3600.0][(f"/{ep.body_path('arm/tool')}", "Transform3D:translation")]
    ball = got[3600.0][(f"/{ep.body_path('ball')}", "Transform3D:translation")]
    assert 70 <= len(tool) <= 76  # 25 Hz for 3 s, and the first pose
    assert 5 < len(ball) < len(tool)  # no rows once at rest
    assert [t for t, _, _ in tool] == sorted(t for t, _, _ in tool)
    with pytest.raises(RecordingError, match="flush_period_s must be > 0"):
        Recorder.create(rrd=tmp_path / "bad.rrd", flush_period_s=0.0)


# --- primitives ------------------------------------------------------------------------
def test_every_primitive_appears_verbatim_per_arm(tmp_path):
    path = tmp_path / "prims.rrd"
    rec = Recorder.create(rrd=path)
    sent = [
        (
            "right",
            {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03},
        ),
        ("left", {"arm": "left", "action": "cut_and_grip", "target": [0.5, 0.1, 1.2]}),
        ("right", {"arm": "right", "action": "lift", "height": 0.05}),
    ]
    results = [
        Result(status=Status.SUCCEEDED, final_error_mm=0.4, arm="right", action="grasp"),
        Result(status=Status.FAILED, reason=Reason.CUT_BLOCKED, arm="left", action="cut_and_grip"),
        {"status": "succeeded", "reason": "ok", "final_error_mm": 1.5},
    ]
    for tick, ((arm, prim), result) in enumerate(zip(sent, results, strict=True)):
        rec.set_time(tick=tick, sim_time=0.5 * tick)
        text = rec.log_primitive(arm, prim)
        assert text == json.dumps(prim, sort_keys=True)
        rec.log_result(arm, result)
    rec.close()
    got = read_recording(path)
    for arm in ep.ARMS:
        logged = [r.value for r in got.texts(f"primitives/{arm}")]
        assert logged == [json.dumps(p, sort_keys=True) for a, p in sent if a == arm]
    right_results = [json.loads(r.value) for r in got.texts("primitives/right/result")]
    assert [r["status"] for r in right_results] == ["succeeded", "succeeded"]
    left_levels = got.component("primitives/left/result", "TextLog:level")
    assert [r.value for r in left_levels] == ["WARN"]
    assert [r.value for r in got.scalars("metrics/tool_error_mm/right")] == [[0.4], [1.5]]
    # Primitives are logged on the tick timeline at the tick they were sent.
    assert [r.tick for r in got.texts("primitives/right")] == [0, 2]


def test_bad_arm_and_bad_values_are_rejected_with_choices(tmp_path):
    rec = Recorder.create(rrd=tmp_path / "bad.rrd")
    with pytest.raises(RecordingError, match="valid arms: left, right"):
        rec.log_primitive("middle", {"arm": "middle"})
    with pytest.raises(RecordingError, match="3 finite numbers"):
        rec.log_marker("cut_point/estimated", [0.1, math.nan, 0.2])
    with pytest.raises(RecordingError, match="must be numeric"):
        rec.log_scalar("tool_error", "far")
    with pytest.raises(RecordingError, match="cannot turn a object into JSON"):
        rec.log_primitive("left", object())
    with pytest.raises(RecordingError, match="jpeg_quality"):
        Recorder(rec.stream, jpeg_quality=0)
    rec.close()
    assert issubclass(RecordingError, HarvestBTError)
    with pytest.raises(RecordingError, match="closed"):
        rec.log_scalar("x", 1.0)


# --- tree ------------------------------------------------------------------------------
class FakeScripted(py_trees.behaviour.Behaviour):
    """Returns the statuses of its script in turn (the last one forever)."""

    def __init__(self, name: str, script: list[py_trees.common.Status]) -> None:
        super().__init__(name)
        self._script = list(script)

    def update(self) -> py_trees.common.Status:
        return self._script.pop(0) if len(self._script) > 1 else self._script[0]


def _scripted_tree() -> py_trees.behaviour.Behaviour:
    S = py_trees.common.Status
    leaf = py_trees.composites.Sequence(
        "GraspLeaf",
        memory=True,
        children=[
            FakeScripted("Approach", [S.RUNNING, S.RUNNING, S.SUCCESS]),
            FakeScripted("Grasp", [S.RUNNING, S.FAILURE, S.RUNNING, S.SUCCESS]),
        ],
    )
    cut = py_trees.composites.Sequence(
        "Cut",
        memory=False,
        children=[FakeScripted("Approach", [S.SUCCESS]), FakeScripted("Snip", [S.RUNNING])],
    )
    return py_trees.composites.Selector(
        "Harvest",
        memory=False,
        children=[FakeScripted("Clear", [S.FAILURE, S.FAILURE, S.FAILURE, S.SUCCESS]), leaf, cut],
    )


def test_tree_statuses_in_the_log_match_the_tree_at_every_tick(tmp_path):
    path = tmp_path / "tree.rrd"
    rec = Recorder.create(rrd=path)
    root = _scripted_tree()
    tree = py_trees.trees.BehaviourTree(root)
    tree.add_post_tick_handler(rec.tree_post_tick_handler(sim_time=lambda: 0.1 * tree.count))
    snap = TreeSnapshot.of(root)
    expected: list[dict[str, int]] = []
    for _ in range(9):
        tree.tick()
        codes = [STATUS_CODES[s] for s in snap.statuses(root)]
        expected.append(dict(zip(snap.keys, codes, strict=True)))
    rec.close()
    # The script makes statuses change over the run (the test is not trivially constant).
    assert len({tuple(e.values()) for e in expected}) >= 3
    assert snap.keys.count("Approach") == 1 and "Approach #2" in snap.keys
    got = read_recording(path)
    for tick, want in enumerate(expected):
        for key, code in want.items():
            lane = got.latest_at(ep.status_path(key), "Scalars:scalars", tick=tick)
            assert lane == [float(code)], (tick, key)
        colours = got.latest_at(ep.TREE_GRAPH, "GraphNodes:colors", tick=tick)
        from harvest_bt.recording.tree_graph import STATUS_COLORS

        by_code = {STATUS_CODES[s]: c for s, c in STATUS_COLORS.items()}
        want_rgba = [by_code[want[k]] for k in snap.keys]
        assert [
            ((c >> 24) & 255, (c >> 16) & 255, (c >> 8) & 255, c & 255) for c in colours
        ] == want_rgba
    edges = got.component(ep.TREE_GRAPH, "GraphEdges:edges")[0].value
    assert len(edges) == len(snap.keys) - 1


def test_snapshot_matches_only_the_same_shape():
    """A child added, removed, reordered or moved to another parent is a new shape."""

    def tree():
        a, b, c = (py_trees.behaviours.Success(n) for n in "abc")
        left = py_trees.composites.Sequence("left", memory=False, children=[a, b])
        right = py_trees.composites.Sequence("right", memory=False, children=[c])
        root = py_trees.composites.Selector("root", memory=False, children=[left, right])
        return root, left, right, (a, b, c)

    root, left, right, (a, b, c) = tree()
    snap = TreeSnapshot.of(root)
    assert snap.matches(root)
    assert not snap.matches(tree()[0])  # another tree of the same names
    left.remove_child(b)
    right.insert_child(b, 0)  # the same nodes in the same pre-order, b under another parent
    assert not snap.matches(root)
    right.remove_child(b)
    left.add_child(b)
    assert snap.matches(root)
    left.children.reverse()
    assert not snap.matches(root)
    left.children.reverse()
    left.add_child(py_trees.behaviours.Success("d"))
    assert not snap.matches(root)


def test_tidy_layout_has_no_overlaps_and_parents_above_children():
    snap = TreeSnapshot.of(_scripted_tree())
    pos = dict(zip(snap.keys, snap.positions, strict=True))
    assert len(set(snap.positions)) == len(snap.positions)
    for parent, child in snap.edges:
        assert pos[parent][1] < pos[child][1]
    xs_children = [pos[c][0] for p, c in snap.edges if p == "Harvest"]
    assert pos["Harvest"][0] == pytest.approx(0.5 * (xs_children[0] + xs_children[-1]))


def test_blackboard_changes_are_logged_once(tmp_path):
    path = tmp_path / "bb.rrd"
    rec = Recorder.create(rrd=path)
    py_trees.blackboard.Blackboard.enable_activity_stream()
    bb = py_trees.blackboard.Client(name="test")
    bb.register_key("occluded", access=py_trees.common.Access.WRITE)
    root = FakeScripted("Only", [py_trees.common.Status.SUCCESS])
    tree = py_trees.trees.BehaviourTree(root)
    tree.add_post_tick_handler(rec.tree_post_tick_handler())
    try:
        bb.occluded = True
        tree.tick()
        tree.tick()  # no change: nothing logged
        bb.occluded = False
        tree.tick()
    finally:
        py_trees.blackboard.Blackboard.clear()
        py_trees.blackboard.Blackboard.disable_activity_stream()
    rec.close()
    rows = read_recording(path).texts(ep.TREE_BLACKBOARD)
    assert [(r.tick, r.value) for r in rows] == [(0, "/occluded = True"), (2, "/occluded = False")]
    prev: dict[str, object] = {}
    arr = np.zeros(3)
    assert blackboard_changes(prev, {"a": arr}) == {"a": arr}
    assert blackboard_changes(prev, {"a": arr}) == {}
    assert blackboard_changes(prev, {}) == {"a": "<removed>"}


# --- camera, perception, markers ---------------------------------------------------------
def _render(model: mujoco.MjModel, data: mujoco.MjData, w: int = 160, h: int = 120) -> Observation:
    with mujoco.Renderer(model, height=h, width=w) as renderer:
        renderer.update_scene(data, camera="head")
        rgb = renderer.render().copy()
        renderer.enable_depth_rendering()
        renderer.update_scene(data, camera="head")
        depth = renderer.render().astype(np.float32)
    cam = model.camera("head").id
    fy = 0.5 * h / math.tan(math.radians(model.cam_fovy[cam]) / 2)
    pose = np.eye(4)
    pose[:3, :3] = data.cam_xmat[cam].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    pose[:3, 3] = data.cam_xpos[cam]
    k = Intrinsics(fx=fy, fy=fy, cx=w / 2, cy=h / 2, width=w, height=h)
    return Observation(rgb=rgb, depth=depth, intrinsics=k, cam_to_world=pose, sim_time=data.time)


class FakeAnswer:
    """Shape of a perceiver answer: to_json, evidence, latency and images."""

    latency_ms = 3.5
    evidence = {"prompt": "Is the cut point hidden?", "raw_reply": "yes", "pixels": 120}

    def __init__(self, mask: np.ndarray, composite: np.ndarray) -> None:
        self.images = {"leaf_mask": mask, "composite": composite}

    def to_json(self) -> dict[str, object]:
        return {"occluded": True, "ratio": 0.8, "latency_ms": self.latency_ms}


def test_camera_frame_perception_and_markers(small, tmp_path):
    model, data = small
    obs = _render(model, data)
    assert obs.rgb.std() > 5  # a real rendered frame, not a blank one
    path = tmp_path / "camera.rrd"
    rec = Recorder.create(rrd=path)
    mask = obs.depth < np.median(obs.depth)
    rec.set_time(tick=4)
    rec.log_camera(obs, leaf_mask=mask, detections={"truss0": (10, 20, 60, 80)})
    rec.log_camera(obs, detections=[])  # same frame again: images not re-sent
    rec.log_perception("occlusion", FakeAnswer(mask, obs.rgb), truss="plant0/truss0")
    rec.log_marker("cut_point/true", [0.5, 0.0, 1.1], label="ground truth (scoring only)")
    rec.log_line("ik/right", [0.4, -0.1, 1.1], [0.41, -0.1, 1.1], label="IK error")
    rec.close()
    got = read_recording(path)
    blobs = got.component(ep.CAMERA_RGB, "EncodedImage:blob")
    assert len(blobs) == 1
    jpeg = bytes(blobs[0].value[0])
    assert jpeg[:2] == b"\xff\xd8" and len(jpeg) < obs.rgb.nbytes / 4
    assert "Pinhole:image_from_camera" in got.components_of(ep.CAMERA_IMAGE)
    assert "Transform3D:mat3x3" in got.components_of(ep.CAMERA)
    assert "DepthImage:buffer" in got.components_of(ep.CAMERA_DEPTH_IMAGE)
    assert "SegmentationImage:buffer" in got.components_of(ep.CAMERA_LEAF_MASK)
    assert got.component(ep.CAMERA_DETECTIONS, "Boxes2D:labels")[0].value == ["truss0"]
    record = json.loads(got.texts("perception/occlusion")[0].value)
    assert record == {
        "question": "occlusion",
        "truss": "plant0/truss0",
        "answer": {"occluded": True, "ratio": 0.8, "latency_ms": 3.5},
    }
    evidence = got.component("perception/occlusion/evidence", "TextDocument:text")[0].value
    assert json.loads(evidence)["raw_reply"] == "yes"
    assert "/perception/occlusion/images/composite" in got.entity_paths
    # The answer's mask is the very array logged as the camera's leaf mask: not twice.
    assert "/perception/occlusion/images/leaf_mask" not in got.entity_paths
    assert got.scalars("metrics/perception_latency_ms/occlusion")[0].value == [3.5]
    label = got.component("world/markers/cut_point/true", "Points3D:labels")[0].value
    assert label == ["ground truth (scoring only)"]
    assert "/world/markers/ik/right" in got.entity_paths
    assert got.blueprints >= 1


def test_buffered_markers_hold_the_same_rows_as_immediate_ones(tmp_path):
    """A marker logged every few ticks may be buffered: the file holds the same rows."""
    got = {}
    for buffered in (False, True):
        rrd = tmp_path / f"markers_{buffered}.rrd"
        rec = Recorder.create(application_id="test", rrd=rrd)
        for i in range(6):
            rec.set_time(tick=i, sim_time=0.05 * i)
            rec.log_marker(
                "ik_target/left", [0.1 * i, 0.2, 0.3], label="left IK target", buffered=buffered
            )
            rec.log_marker("tool/left", [0.0, 0.1 * i, 1.0], color=(255, 0, 0), buffered=buffered)
        rec.close(serve_for_s=0.0)
        read = read_recording(rrd)
        got[buffered] = {
            (path, c): [(r.tick, r.sim_time, np.asarray(r.value).tolist()) for r in read.rows[key]]
            for key in read.rows
            for path, c in [key]
            if "markers" in path
        }
    assert got[True] == got[False]
    assert len(got[True][("/world/markers/ik_target/left", "Points3D:positions")]) == 6
    assert got[True][("/world/markers/ik_target/left", "Points3D:labels")][-1][2] == [
        "left IK target"
    ]


# --- null recorder, JSON, CLI --------------------------------------------------------------
def test_null_recorder_has_the_same_methods_and_records_nothing(tmp_path):
    assert isinstance(Recorder.create(), NullRecorder)
    public = {n for n in dir(BaseRecorder) if not n.startswith("_")}
    for name in public:
        a, b = getattr(Recorder, name), getattr(NullRecorder, name)
        if callable(a):
            assert inspect.signature(a) == inspect.signature(b), name
    null = NullRecorder()
    assert not null.enabled
    assert null.log_primitive("left", {"b": 1, "a": 2}) == '{"a": 2, "b": 1}'
    handler = null.tree_post_tick_handler()
    tree = py_trees.trees.BehaviourTree(FakeScripted("x", [py_trees.common.Status.SUCCESS]))
    tree.add_post_tick_handler(handler)
    tree.tick()
    assert list(tmp_path.iterdir()) == []


def test_json_text_is_sorted_strict_and_keeps_strings():
    assert json_text({"b": np.float32(1.5), "a": [np.int64(2), math.nan]}) == (
        '{"a": [2, null], "b": 1.5}'
    )
    assert json_text('{"z": 1, "a": 2}') == '{"z": 1, "a": 2}'
    assert json.loads(json_text(Result(status=Status.SUCCEEDED)))["final_error_mm"] is None


@pytest.mark.skipif(shutil.which("rerun") is None, reason="the rerun CLI is not on PATH")
def test_rerun_cli_verifies_the_file(small, tmp_path):
    model, data = small
    path = tmp_path / "cli.rrd"
    with Recorder.create(rrd=path) as rec:
        rec.log_model(model, data)
        rec.log_primitive("left", {"arm": "left", "action": "home"})
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "cfg"), XDG_DATA_HOME=str(tmp_path))
    proc = subprocess.Popen(
        ["rerun", "rrd", "verify", str(path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        env=env,
        start_new_session=True,  # the wrapper starts a second binary: end the group
    )
    try:
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 0, out.decode(errors="replace")
    assert b"verified without error" in out
