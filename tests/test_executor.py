"""Executor on the project's robot: reaches, limits, failures, cuts (real MuJoCo + mink)."""

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
from executor_scenes import plant_scene, robot_only, truss

from harvest_bt.episode import CRUSH_FORCE_N
from primitives.exceptions import InvalidPrimitiveError
from primitives.executor import ArmBusyError, Executor, Reason, Status
from primitives.executor.actions import GRASP_TOLERANCE_M, GRIP_WIDTH_TOLERANCE_M, _fingers_touch
from primitives.executor.arm import quat_from_matrix


def _run(ex, h, max_steps=3000, check=None):
    for _ in range(max_steps):
        if ex.poll(h).done:
            break
        ex.step()
        if check:
            check(ex)
    return ex.poll(h)


def _fk_target(ex, arm, q):
    fk = ex._fk
    fk.qpos[:] = ex.data.qpos
    fk.qpos[ex.ik.arms[arm].qadr] = q
    import mujoco

    mujoco.mj_kinematics(ex.model, fk)
    s = ex.ik.arms[arm].site
    return fk.site_xpos[s].copy(), quat_from_matrix(fk.site_xmat[s].reshape(3, 3))


def _limits_ok(ex):
    m, d = ex.model, ex.data
    for arm in ("left", "right"):
        idx = ex.ik.arms[arm]
        q = d.qpos[idx.qadr]
        # MuJoCo joint limits are soft constraints: allow 0.01 rad of overshoot.
        assert np.all(q >= idx.lower - 0.01) and np.all(q <= idx.upper + 0.01)
    del m


class _ToolSpeed:
    """Largest per-period speed of an arm's tool site [m/s] (a ``check`` for ``_run``)."""

    def __init__(self, ex, arm):
        self.site = ex.ik.arms[arm].site
        self.last = ex.data.site_xpos[self.site].copy()
        self.worst = 0.0

    def __call__(self, ex):
        tool = ex.data.site_xpos[self.site]
        self.worst = max(self.worst, float(np.linalg.norm(tool - self.last)) / ex.control_dt)
        self.last = tool.copy()


@pytest.mark.parametrize("arm", ["left", "right"])
def test_reaches_50_random_reachable_targets_within_2mm(arm):
    """The benchmark's first reaches, within 2 mm, joint limits and the tool speed cap.

    The tool speed over every 10 ms period stays under the arm's cap (1 m/s, issue 4):
    the right arm's 41st reach here ran at 1.33 m/s before the executor's tool speed
    governor (``compliance.tool_speed_governor``), the servos overshooting a command
    that turned within a period.
    """
    model, data = robot_only()
    ex = Executor(model, data)

    def check(ex):
        _limits_ok(ex)
        speed(ex)

    rng = np.random.default_rng(7 if arm == "left" else 8)
    h = ex.submit(
        {
            "arm": arm,
            "action": "move",
            "target": [0.45, 0.2 if arm == "left" else -0.2, 1.0],
            "approach": [1.0, 0.0, 0.0],
        }
    )
    assert _run(ex, h).ok
    speed = _ToolSpeed(ex, arm)
    errors = []
    while len(errors) < 50:
        idx = ex.ik.arms[arm]
        q = np.clip(ex.q_cmd[arm] + rng.uniform(-0.25, 0.25, 6), idx.lower + 0.1, idx.upper - 0.1)
        pos, quat = _fk_target(ex, arm, q)
        lo, hi = ex.profile.arm(arm).workspace_at(0.0)
        if not (np.all(pos > lo) and np.all(pos < hi)):
            continue
        h = ex.submit(
            {"arm": arm, "action": "move", "target": pos.tolist(), "orientation": quat.tolist()}
        )
        r = _run(ex, h, check=check)
        if r.reason is Reason.COLLISION:  # the random pose brushes the torso: skip it
            continue
        assert r.ok, r
        errors.append(r.final_error_mm)
    assert max(errors) <= 2.0, errors
    assert np.median(errors) <= 1.0
    assert 0.5 < speed.worst <= ex.profile.arm(arm).max_tool_speed_m_s, speed.worst


def test_unreachable_target_ends_calmly_within_timeout():
    model, data = robot_only()
    ex = Executor(model, data)
    speed_max = []
    h = ex.submit(
        {"arm": "right", "action": "move", "target": [0.85, -0.70, 1.60], "timeout_s": 15.0}
    )
    r = _run(ex, h, check=lambda e: speed_max.append(np.max(np.abs(e.v_cmd["right"]))))
    assert r.status is Status.FAILED
    assert r.reason is Reason.UNREACHABLE
    assert r.sim_duration_s < 15.0
    assert max(speed_max) <= 3.14 + 1e-6  # the model's joint speed limit


def test_200_random_concurrent_primitive_pairs_keep_the_arms_apart():
    """Both arms move at once to random targets (cancelled mid-way half the time)."""
    model, data = robot_only()
    ex = Executor(model, data)
    rng = np.random.default_rng(3)
    left, right = ex.ik.arms["left"].geoms, ex.ik.arms["right"].geoms
    ft = np.empty(6)
    closest = 1.0
    pairs = 0
    while pairs < 200:
        hs = []
        for arm in ("left", "right"):
            side = 1.0 if arm == "left" else -1.0
            target = [rng.uniform(0.3, 0.6), side * rng.uniform(-0.15, 0.25), rng.uniform(0.8, 1.3)]
            hs.append(
                ex.submit(
                    {"arm": arm, "action": "move", "target": target, "approach": [1.0, 0.0, 0.0]}
                )
            )
        pairs += 1
        for _ in range(int(rng.integers(30, 90))):
            ex.step()
            _limits_ok(ex)
            d = min(mujoco.mj_geomDistance(model, data, a, b, 0.1, ft) for a in left for b in right)
            closest = min(closest, d)
        for h in hs:
            if not ex.poll(h).done:
                ex.cancel(h)
        while ex.busy("left") or ex.busy("right"):
            ex.step()
    assert closest >= ex.ik.min_distances["arm_arm"], closest


def test_collision_limit_keeps_the_pairs_mink_would_drop():
    """Pairs between an arm's first links and the torso or the world stay watched."""
    model, data = robot_only()
    ex = Executor(model, data)
    names = {
        (model.body(model.geom_bodyid[a]).name, model.body(model.geom_bodyid[b]).name)
        for a, b, _ in ex.ik.pairs
    }
    flat = {n for pair in names for n in pair}
    # Arm-arm: every collision geom of one arm against every one of the other.
    assert len(ex.ik.pair_groups["arm_arm"]) == len(ex.ik.arms["left"].geoms) * len(
        ex.ik.arms["right"].geoms
    )
    # The upper arm and the tools are watched against the torso (mink's parent-child
    # filter drops first links welded next to it).
    assert any("right/upper_arm_link" in p and "torso" in " ".join(p) for p in names), names
    assert {"left/cutter", "right/hand"} <= flat
    # Rigid parts: the bin is watched against both tools.
    bin_pairs = [p for p in names if "bin" in p]
    assert {"left/cutter", "right/hand"} <= {n for p in bin_pairs for n in p}, bin_pairs
    # Within one arm only the right hand against its own shoulder, upper arm and
    # forearm (tool_self) and the left cutter against its own forearm (cutter_self);
    # never an arm's mount/shoulder against the torso it sits on.
    tools = ("hand", "finger", "cutter", "blade", "claw")
    own = {"shoulder_link", "upper_arm_link", "forearm_link"}
    self_pairs = set()
    for a, b, _ in ex.ik.pairs:
        ba, bb = model.body(model.geom_bodyid[a]).name, model.body(model.geom_bodyid[b]).name
        if ba.split("/")[0] == bb.split("/")[0] and ba.split("/")[0] in ("left", "right"):
            parts = sorted([ba.split("/")[1], bb.split("/")[1]], key=lambda n: n in own)
            assert parts[0].startswith(tools) and parts[1] in own, (ba, bb)
            self_pairs.add((ba, bb))
        assert not ({ba, bb} & {"left/shoulder_link", "right/shoulder_link"} and "torso" in ba + bb)
    groups = ex.ik.pair_groups
    assert len(groups["tool_self"]) + len(groups["cutter_self"]) == len(self_pairs) > 0
    assert "right/forearm_link" in {n for p in self_pairs for n in p}
    cutter = {
        tuple(sorted(model.body(model.geom_bodyid[g]).name for g in p))
        for p in groups["cutter_self"]
    }
    assert cutter and all(p[1] == "left/forearm_link" for p in cutter), cutter
    assert ("left/cutter", "left/forearm_link") in cutter


def test_fast_ik_matches_mink_solve_ik():
    """The reduced QP gives mink.solve_ik's step (frozen dofs eliminated, not constrained)."""
    model, data = robot_only()
    ex = Executor(model, data)
    rng = np.random.default_rng(0)
    for k in range(30):
        targets = {}
        for arm in ("left", "right") if k % 3 else ("right",):
            s = ex.ik.arms[arm].site
            pos = data.site_xpos[s] + rng.uniform(-0.05, 0.05, 3)
            targets[arm] = (pos, quat_from_matrix(data.site_xmat[s].reshape(3, 3)))
        q = data.qpos.copy()
        fast = ex.ik.solve(q, targets)
        ref = ex.ik.solve_reference(q, targets)
        assert np.allclose(fast, ref, atol=1e-8), np.max(np.abs(fast - ref))
        assert np.any(np.abs(fast) > 1e-3)


def test_per_step_shortcuts_give_the_same_commands_bit_for_bit():
    """The per-period reuses change nothing: the moving arms' commands taken from the
    arrays the last period wrote (not concatenated again), and the tool-step bound's
    Jacobian taken from the frame task's (not computed again).

    A reference executor has both turned off (its commands copied every period, so
    they are never the views the cache recognises; its IK recomputes the Jacobian);
    both run the dual-arm reach and home, and every period's actuator commands match.
    """
    executors = [Executor(*robot_only()) for _ in range(2)]
    ref = executors[1]
    real_cap = ref.ik._cap_tool_steps

    def cap_recomputing(qp, x, tool_step_max):
        ref.ik._jac_current = {}
        return real_cap(qp, x, tool_step_max)

    ref.ik._cap_tool_steps = cap_recomputing
    targets = {"right": [0.45, -0.25, 1.0], "left": [0.45, 0.25, 1.0]}
    for action in ("move", "home"):
        handles = []
        for ex in executors:
            handles.append(
                [
                    ex.submit(
                        {"arm": a, "action": "move", "target": p, "approach": [1, 0, 0]}
                        if action == "move"
                        else {"arm": a, "action": "home"}
                    )
                    for a, p in targets.items()
                ]
            )
        for _ in range(2000):
            if all(ex.poll(h).done for ex, hs in zip(executors, handles, strict=True) for h in hs):
                break
            for ex in executors:
                ex.step()
            for a in ref.q_cmd:  # fresh arrays: never the last period's views
                ref.q_cmd[a] = ref.q_cmd[a].copy()
                ref.v_cmd[a] = ref.v_cmd[a].copy()
            assert executors[0].data.ctrl.tobytes() == ref.data.ctrl.tobytes()
        assert all(executors[0].poll(h).ok for h in handles[0])
        assert executors[0]._last_cmd is not None  # the reuse ran (both arms moved)
    assert executors[0].data.qpos.tobytes() == ref.data.qpos.tobytes()


def _arms_close(ex):
    """Right hand out in front, the left reached up to it: held at the minimum distance."""
    for arm, target in (("right", [0.45, -0.06, 1.0]), ("left", [0.45, 0.0, 1.0])):
        _run(ex, ex.submit({"arm": arm, "action": "move", "target": target, "approach": [1, 0, 0]}))


def _arm_arm_distance(ex, data):
    ft = np.empty(6)
    left, right = ex.ik.arms["left"].geoms, ex.ik.arms["right"].geoms
    return min(mujoco.mj_geomDistance(ex.model, data, a, b, 0.2, ft) for a in left for b in right)


def test_collision_rows_open_an_arm_arm_pair_that_is_closer_as_measured():
    """An idle arm pushed off its command (a held leaf dragged by the other arm) towards
    the driven one: the rows count the measured distance and, under the minimum, ask the
    driven arm to open it (at most RECOVERY_SPEED_M_S); as commanded alone they do not.
    The pair is a candidate even where only the measured configuration is in range."""
    from primitives.executor.ik import RECOVERY_SPEED_M_S

    model, data = robot_only()
    ex = Executor(model, data)
    _arms_close(ex)
    dmin = ex.ik.min_distances["arm_arm"]
    assert dmin < _arm_arm_distance(ex, data) < dmin + 0.005
    # Measured: the idle right arm's shoulder turned towards the left arm, under the minimum.
    measured = mujoco.MjData(model)
    measured.qpos[:] = data.qpos
    mujoco.mj_kinematics(model, measured)
    pan = ex.ik.arms["right"].qadr[0]
    for _ in range(200):
        if _arm_arm_distance(ex, measured) < dmin - 0.008:
            break
        measured.qpos[pan] += 0.002
        mujoco.mj_kinematics(model, measured)
    assert 0.0 < _arm_arm_distance(ex, measured) < dmin - 0.008
    ik, limit = ex.ik, ex.ik.collision_limit
    cfg = ik.configuration.data
    dt = ex.control_dt
    for left_q in (ex.q_cmd["left"], ex.home_q["left"]):  # in range as commanded, or not
        cfg.qpos[:] = data.qpos
        cfg.qpos[ik.arms["left"].qadr] = left_q
        cfg.qpos[ik.arms["right"].qadr] = ex.q_cmd["right"]
        mujoco.mj_kinematics(model, cfg)
        mujoco.mj_comPos(model, cfg)
        limit.set_driven(frozenset({"left"}))
        _, h_cmd = limit.rows(cfg, dt, None)
        assert np.all(h_cmd >= 0.0)
        _, h = limit.rows(cfg, dt, None, measured)
        assert len(h) and float(np.min(h)) == pytest.approx(-RECOVERY_SPEED_M_S * dt)
    # The driven left arm's step (target: where it is) opens the measured pair.
    cfg.qpos[ik.arms["left"].qadr] = ex.q_cmd["left"]
    pos, quat = ex.commanded_tool_pose("left")
    v = ik.solve(cfg.qpos.copy(), {"left": (pos, quat)}, measured=measured)
    before = _arm_arm_distance(ex, measured)
    measured.qpos[ik.arms["left"].qadr] += v[ik.arms["left"].dofadr] * dt
    mujoco.mj_kinematics(model, measured)
    assert _arm_arm_distance(ex, measured) > before + 0.5 * RECOVERY_SPEED_M_S * dt


@pytest.mark.parametrize("scene", ["robot", "default"])
def test_collision_candidates_cover_every_pair_in_range(scene):
    """The mj_collision candidate search proposes every watched pair within its detection
    distance (measured with mj_geomDistance), on random arm configurations and rails."""
    if scene == "robot":
        model, data = robot_only()
        ex = Executor(model, data)
    else:
        _, ex = _default_scene_executor()
        model, data = ex.model, ex.data
    ik, limit = ex.ik, ex.ik.collision_limit
    d = ik.configuration.data
    rng = np.random.default_rng(5)
    ft = np.empty(6)
    in_range = 0
    for k in range(150):
        d.qpos[:] = data.qpos
        for arm in ("left", "right"):
            idx = ik.arms[arm]
            # Around home (most pairs near) or anywhere in range (arms crossing).
            spread = 0.6 if k % 2 else 3.0
            q = data.qpos[idx.qadr] + rng.uniform(-spread, spread, 6)
            d.qpos[idx.qadr] = np.clip(q, idx.lower, idx.upper)
        d.qpos[ex._rail_q] = rng.uniform(-0.3, 0.3)
        mujoco.mj_kinematics(model, d)
        for arms in ({"left", "right"}, {"left"}, {"right"}):
            limit.set_driven(frozenset(arms))
            sel = limit._sel
            found = set(limit.candidates(d))
            for i, (a, b) in enumerate(sel.pairs):
                dist = mujoco.mj_geomDistance(model, d, a, b, sel.detect_list[i], ft)
                if dist < sel.detect_list[i]:
                    in_range += 1
                    assert i in found, (k, arms, model.geom(a).name, model.geom(b).name, dist)
            # The bit encoding proposes watched pairs only (no pair to filter out).
            watched = {(a, b) for a, b, _ in ik.pairs}
            for g1, g2 in d.contact.geom[: d.ncon].tolist():
                assert (min(g1, g2), max(g1, g2)) in watched, (g1, g2)
    assert in_range > 500, in_range


def test_candidate_model_with_many_pair_classes_still_proposes_every_pair():
    """Past 32 pairs of geom classes the bits cannot encode the list: every listed geom
    collides with every other (a superset the caller filters), none is missed."""
    from primitives.executor.ik import candidate_model

    model, data = robot_only()
    ex = Executor(model, data)
    geoms = list(ex.ik.arms["left"].geoms) + list(ex.ik.arms["right"].geoms)[:5]
    pairs = [
        (a, b)
        for i, a in enumerate(geoms)
        for b in geoms[i + 1 :]
        if model.body_weldid[model.geom_bodyid[a]] != model.body_weldid[model.geom_bodyid[b]]
    ]
    cand = candidate_model(model, pairs, 0.05)
    assert set(cand.geom_contype[geoms]) == {1}  # the fallback, not the bit encoding
    d = mujoco.MjData(model)
    ft = np.empty(6)
    rng = np.random.default_rng(2)
    near = 0
    for _ in range(40):
        d.qpos[:] = data.qpos
        for arm in ("left", "right"):
            idx = ex.ik.arms[arm]
            q = d.qpos[idx.qadr] + rng.uniform(-1.0, 1.0, 6)
            d.qpos[idx.qadr] = np.clip(q, idx.lower, idx.upper)
        mujoco.mj_kinematics(model, d)
        mujoco.mj_collision(cand, d)
        found = {(min(g), max(g)) for g in d.contact.geom[: d.ncon].tolist()}
        for a, b in pairs:
            if mujoco.mj_geomDistance(model, d, a, b, 0.049, ft) < 0.049:
                near += 1
                assert (min(a, b), max(a, b)) in found, (a, b)
    assert near > 100, near


def test_busy_arm_and_invalid_primitive_raise():
    model, data = robot_only()
    ex = Executor(model, data)
    ex.submit({"arm": "right", "action": "move", "target": [0.4, -0.2, 1.0]})
    with pytest.raises(ArmBusyError, match="right arm is busy"):
        ex.submit({"arm": "right", "action": "home"})
    with pytest.raises(InvalidPrimitiveError):
        ex.submit({"arm": "left", "action": "grasp", "target": [0.4, 0.2, 1.0], "grip_width": 0.07})
    with pytest.raises(InvalidPrimitiveError, match="cutter"):
        ex.submit({"arm": "right", "action": "cut_and_grip", "target": [0.4, 0.2, 1.0]})


def test_cancel_decelerates_without_a_jump():
    model, data = robot_only()
    ex = Executor(model, data)
    h = ex.submit({"arm": "right", "action": "move", "target": [0.55, -0.3, 1.2]})
    for _ in range(60):
        ex.step()
    v_before = np.max(np.abs(ex.v_cmd["right"]))
    assert v_before > 0.1
    r = ex.cancel(h)
    assert r.status is Status.CANCELLED and r.reason is Reason.CANCELLED
    speeds = []
    for _ in range(60):
        ex.step()
        speeds.append(np.max(np.abs(ex.v_cmd["right"])))
    assert speeds[0] <= v_before + 1e-9
    assert np.all(np.abs(np.diff(speeds)) < 0.5 * v_before)  # smooth ramp down
    assert speeds[-1] == 0.0


def _default_scene_executor():
    from harvest_bt.scene import default_scene

    scene = default_scene(0)
    data = scene.make_data()
    return scene, Executor(scene.model, data)


def _example():
    path = Path(__file__).parents[1] / "examples" / "commands" / "lift_leaf_and_cut.json"
    return {
        p.get("id", f"#{i}"): p for i, p in enumerate(json.loads(path.read_text())["primitives"])
    }


def test_grasp_outside_tolerance_is_missed():
    """The example's leaf pinch, 60 mm above the leaf: the fingers close on air."""
    scene, ex = _default_scene_executor()
    steps = _example()
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    grasp = dict(steps["pinch_leaf"])
    grasp["target"] = (np.asarray(grasp["target"]) + [0.0, 0.0, 0.06]).tolist()
    r = _run(ex, ex.submit(grasp))
    assert r.reason is Reason.MISSED, r
    assert r.final_error_mm <= 2.0  # the reach itself succeeded: the gate refused
    assert r.held is None
    assert f"tolerance {GRASP_TOLERANCE_M * 1000:.0f} mm" in r.detail


def _grip_opening(ex, arm="right"):
    from primitives.executor.arm import GRIP_ACTUATOR

    return ex.ctx[arm].tool_width(GRIP_ACTUATOR[arm])


def test_home_closes_an_empty_open_hand_to_its_keyframe_opening_and_never_opens_it():
    """A grasp that stops on its way in leaves the fingers open 80 mm; home narrows them
    to the keyframe's 40 mm for the sweep. A hand closed by a missed grasp stays closed."""
    model, data = robot_only()
    ex = Executor(model, data)
    assert ex.home_tool_width == {"left": pytest.approx(0.06), "right": pytest.approx(0.04)}
    r = _run(
        ex,
        ex.submit(
            {
                "arm": "right",
                "action": "grasp",
                "target": [0.85, -0.70, 1.60],
                "grip_width": 0.005,
                "timeout_s": 8.0,
            }
        ),
    )
    assert not r.ok and r.reason in (Reason.UNREACHABLE, Reason.TIMEOUT), r
    assert _grip_opening(ex) > 0.075  # open for the grasp, never closed
    assert _run(ex, ex.submit({"arm": "right", "action": "home"})).ok
    assert _grip_opening(ex) == pytest.approx(0.04, abs=2e-3)
    # Closed by a grasp on air: home keeps it closed.
    scene, ex = _default_scene_executor()
    steps = _example()
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    grasp = dict(steps["pinch_leaf"])
    grasp["target"] = (np.asarray(grasp["target"]) + [0.0, 0.0, 0.06]).tolist()
    assert _run(ex, ex.submit(grasp)).reason is Reason.MISSED
    closed = _grip_opening(ex)
    assert closed < 0.02
    assert _run(ex, ex.submit({"arm": "right", "action": "home"})).ok
    assert _grip_opening(ex) <= closed + 1e-3


def test_home_held_fast_fails_calmly_and_says_how_far_it_stopped():
    """A hand holding a truss still welded to its stem cannot get home: after its
    detours (back out, sweep again) ``home`` fails within its timeout, names how far
    from home the arm stopped, and moves no joint faster than its limit; the truss
    stays on the stem (nothing teleports, nothing is torn off)."""
    from primitives.executor.actions import HOME_DETOURS, HOME_TOLERANCE_RAD

    g = truss((-1, 0, -0.15), attach=(0.60, -0.25, 1.05))
    model, data, g = plant_scene(g, None, stem_xy=(0.60, -0.25))
    ex = Executor(model, data)
    top = (g.rachis[0] + [-0.05, 0.0, 0.0]).tolist()
    move = {"arm": "right", "action": "move", "target": top, "approach": [1.0, 0.0, 0.0]}
    assert _run(ex, ex.submit(move)).ok
    ex.holds.attach(
        "right", model.body("plant0/truss0").id, data.site_xpos[ex.ik.arms["right"].site]
    )
    speeds = []
    r = _run(
        ex,
        ex.submit({"arm": "right", "action": "home", "timeout_s": 30.0}),
        max_steps=4000,
        check=lambda e: speeds.append(np.max(np.abs(e.v_cmd["right"]))),
    )
    assert r.status is Status.FAILED and r.reason in (Reason.IK_STALLED, Reason.COLLISION), r
    assert r.sim_duration_s < 30.0
    assert "rad from home" in r.detail and f"{HOME_DETOURS} detours" in r.detail
    off = np.max(np.abs(data.qpos[ex.ik.arms["right"].qadr] - ex.home_q["right"]))
    assert off > HOME_TOLERANCE_RAD
    assert max(speeds) <= 3.14 + 1e-6
    assert data.eq_active[model.equality("plant0/truss0/peduncle_weld").id]


def test_example_grasp_holds_the_leaf_and_lift_bends_it():
    scene, ex = _default_scene_executor()
    steps = _example()
    model, data = ex.model, ex.data
    hinge = model.joint("plant2/leaf1/hinge")
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    r = _run(ex, ex.submit(steps["pinch_leaf"]))
    assert r.ok and r.held == "plant2/leaf1", r
    q0 = float(data.qpos[hinge.qposadr[0]])
    assert _run(ex, ex.submit(steps["lift_leaf"])).ok
    assert float(data.qpos[hinge.qposadr[0]]) - q0 > 0.3  # the tip went up on the hinge


def test_cut_with_a_leaf_between_the_blades_is_blocked():
    g = truss((-1, 0, -0.15))
    model, data, g = plant_scene(g, leaf_target=g.cut_point)
    ex = Executor(model, data)
    h = ex.submit(
        {
            "arm": "left",
            "action": "cut_and_grip",
            "target": g.cut_point.tolist(),
            "approach": [0.0, 0.0, -1.0],
        }
    )
    r = _run(ex, h)
    assert r.reason is Reason.CUT_BLOCKED, r
    assert "leaf" in r.detail and "between the blades" in r.detail
    assert data.eq_active[model.equality("plant0/truss0/peduncle_weld").id]


def test_truss_cut_without_the_claws_around_it_drops():
    """The blades cut, but the claws do not close on the peduncle: the truss falls."""
    scene, ex = _default_scene_executor()
    steps = _example()
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    cut = dict(steps["cut_truss"])
    cut["grip_width"] = 0.03  # they stop 30 mm apart, the peduncle is 8 mm thick
    body = ex.model.body("plant2/truss1").id
    z0 = float(ex.data.xipos[body][2])
    r = _run(ex, ex.submit(cut))
    assert r.reason is Reason.DROPPED, r
    assert r.held is None
    assert not ex.data.eq_active[ex.model.equality("plant2/truss1/peduncle_weld").id]
    for _ in range(100):
        ex.step()
    assert float(ex.data.xipos[body][2]) < z0 - 0.1  # it fell


def test_cut_aimed_past_the_peduncle_stops_at_the_top_fruit():
    """A cut 27 mm further along the peduncle, towards the truss (blades still within
    tolerance of its cuttable span, the claws past its end): the claws, kept off the
    fruit of the truss they cut, stop at its top fruit short of the target; nothing is
    cut and the fruit stays under the crush force. (Before the claws were watched this
    cut dropped the truss with its top fruit pressed.)"""
    scene, ex = _default_scene_executor()
    steps = _example()
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    cut = dict(steps["cut_truss"])
    axis = np.asarray(cut["cut_axis"], float)
    cut["target"] = (np.asarray(cut["target"]) + 0.027 * axis).tolist()
    r = _run(ex, ex.submit(cut))
    assert r.reason is Reason.COLLISION and r.final_error_mm > 5.0, r
    assert r.blocked_by[:1] == ("arm_target_fruit",), r.blocked_by  # held off by its fruit
    assert "held off by arm_target_fruit" in r.detail, r.detail
    assert r.to_json()["blocked_by"] == list(r.blocked_by)
    body = ex.model.body("plant2/truss1").id
    assert ex.data.eq_active[ex.model.equality("plant2/truss1/peduncle_weld").id]
    assert ex.fruit_press.peak(body) < CRUSH_FORCE_N


def test_move_base_slides_the_base_and_the_arms_hold():
    model, data = robot_only()
    ex = Executor(model, data)
    q0 = {a: data.qpos[ex.ik.arms[a].qadr].copy() for a in ("left", "right")}
    h = ex.move_base(-0.5)
    with pytest.raises(ArmBusyError, match="move_base"):
        ex.submit({"arm": "right", "action": "home"})
    r = _run(ex, h)
    assert r.ok and r.final_error_mm <= 2.0, r
    assert abs(ex.rail_position() + 0.5) <= 0.002
    for a in q0:
        assert np.max(np.abs(data.qpos[ex.ik.arms[a].qadr] - q0[a])) < 0.01
    # Target form: the point comes to the centre (in y) of the right arm's box.
    r = _run(ex, ex.submit({"arm": "right", "action": "move_base", "target": [0.5, -0.8, 1.0]}))
    assert r.ok, r
    assert abs(ex.rail_position() - (-0.8 - ex.profile.arm("right").centre_y)) <= 0.002
    # Semantic checks after it use the new rail position.
    lo, hi = ex.profile.arm("left").workspace_at(ex.rail_position())
    assert hi[1] < 0.2
    with pytest.raises(InvalidPrimitiveError, match="workspace"):
        ex.submit({"arm": "left", "action": "move", "target": [0.45, 0.2, 1.1]})


def test_home_error_follows_the_rail():
    """A home's reported error is against the home pose at the current rail (the cached
    home tool position is recomputed after the base moved)."""
    model, data = robot_only()
    ex = Executor(model, data)
    for rail in (0.0, -0.3):
        if rail:
            assert _run(ex, ex.move_base(rail)).ok
        move = {
            "arm": "right",
            "action": "move",
            "target": [0.45, rail - 0.25, 1.0],
            "approach": [1.0, 0.0, 0.0],
        }
        assert _run(ex, ex.submit(move)).ok
        r = _run(ex, ex.submit({"arm": "right", "action": "home"}))
        assert r.ok and r.final_error_mm <= 2.0, (rail, r)


def test_move_base_into_the_bin_is_refused_before_moving():
    model, data = robot_only()
    ex = Executor(model, data)
    r = _run(ex, ex.move_base(0.5))
    assert r.reason is Reason.COLLISION, r
    assert "bin" in r.detail
    assert abs(ex.rail_position()) < 1e-3


def test_execute_cli_harvests_the_example(tmp_path):
    from harvest_bt.cli.main import main

    example = Path(__file__).parents[1] / "examples" / "commands" / "lift_leaf_and_cut.json"
    report = tmp_path / "report.json"
    assert main(["execute", str(example), "--report", str(report)]) == 0
    rep = json.loads(report.read_text())
    from harvest_bt.report import Report

    Report.model_validate(rep)  # the published report schema's model
    outcome = {t["id"]: t["outcome"] for t in rep["trusses"]}
    assert outcome["plant2/truss1"] == "harvested"
    assert [p["status"] for p in rep["primitives"]] == ["succeeded"] * 8
    assert rep["primitives"][1]["json"]["action"] == "grasp"
    assert set(rep["totals"]["collisions"]) == {"arm_arm", "arm_plant", "arm_fruit"}
    assert rep["totals"]["collisions"]["arm_arm"] == 0


def test_execute_cli_paper_grasp_runs_and_reports(tmp_path, capsys):
    from harvest_bt.cli.main import main

    example = Path(__file__).parents[1] / "examples" / "commands" / "paper_grasp.json"
    report = tmp_path / "report.json"
    rrd = tmp_path / "run.rrd"
    rc = main(["execute", str(example), "--report", str(report), "--rrd", str(rrd)])
    assert rc in (0, 3)
    rep = json.loads(report.read_text())
    (prim,) = rep["primitives"]
    from harvest_bt.recording.readback import read_recording

    logged = read_recording(rrd).texts("/primitives/right")
    assert json.loads(logged[0].value) == prim["json"]
    assert prim["json"] == json.loads(example.read_text()) | {
        "speed": 1.0,
        "timeout_s": prim["json"]["timeout_s"],
        "frame": "world",
    }
    assert prim["reason"] in {r.value for r in Reason}
    assert (rc == 0) == (prim["status"] == "succeeded")


def test_execute_cli_checks_the_whole_file_before_moving(tmp_path, capsys):
    from harvest_bt.cli.main import main

    bad = tmp_path / "bad.json"
    bad.write_text(
        json.dumps(
            [
                {"arm": "left", "action": "home"},
                {
                    "arm": "right",
                    "action": "grasp",
                    "target": [0.42, -0.1, 1.15],
                    "grip_width": 0.5,
                },
            ]
        )
    )
    report = tmp_path / "r.json"
    assert main(["execute", str(bad), "--report", str(report)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}: 1/grip_width:" in err
    assert not report.exists()  # nothing ran
    assert main(["execute", str(tmp_path / "missing.json")]) == 2


def test_cut_and_grip_detaches_and_holds_the_truss():
    g = truss((-1, 0, -0.15))
    model, data, g = plant_scene(g, None)
    ex = Executor(model, data)
    h = ex.submit(
        {
            "arm": "left",
            "action": "cut_and_grip",
            "target": g.cut_point.tolist(),
            "approach": [0.0, 0.0, -1.0],
        }
    )
    r = _run(ex, h)
    assert r.ok, r
    assert r.held == "plant0/truss0"
    weld = model.equality("plant0/truss0/peduncle_weld").id
    assert not data.eq_active[weld]
    before = data.xpos[model.body("plant0/truss0").id].copy()
    h = ex.submit({"arm": "left", "action": "lift", "offset": [0.0, 0.0, 0.05]})
    assert _run(ex, h).ok
    moved = data.xpos[model.body("plant0/truss0").id] - before
    assert moved[2] > 0.03  # the truss went up with the claws


def test_cut_far_from_the_peduncle_is_blocked():
    g = truss((-1, 0, -0.15))
    model, data, g = plant_scene(g, None)
    ex = Executor(model, data)
    target = g.cut_point + np.array([0.0, 0.015, 0.0])  # 15 mm beside the peduncle
    h = ex.submit(
        {
            "arm": "left",
            "action": "cut_and_grip",
            "target": target.tolist(),
            "approach": [0.0, 0.0, -1.0],
        }
    )
    r = _run(ex, h)
    assert r.reason is Reason.CUT_BLOCKED, r
    assert data.eq_active[model.equality("plant0/truss0/peduncle_weld").id]


@pytest.mark.parametrize("index", range(6))
def test_front_approach_cuts_the_default_scenes_trusses(index):
    """Base centred on the cut point for the cutter, approach +x, blades across the axis.

    Every truss of the default scene is cut and held, or the cut is refused because a
    leaf lies between the blades (its occluding leaf must be lifted first).
    """
    scene, ex = _default_scene_executor()
    t = scene.manifest.trusses[index]
    cut = [round(float(c), 3) for c in t.cut_point]
    r = _run(ex, ex.submit({"arm": "left", "action": "move_base", "target": cut}))
    assert r.ok, r
    r = _run(
        ex,
        ex.submit(
            {
                "arm": "left",
                "action": "cut_and_grip",
                "target": cut,
                "approach": [1.0, 0.0, 0.0],
                "cut_axis": [float(c) for c in t.cut_axis],
            }
        ),
    )
    if r.reason is Reason.CUT_BLOCKED:
        assert "leaf" in r.detail and "between the blades" in r.detail, r
    else:
        assert r.ok and r.held == t.id, r
        assert r.contacts["arm_arm"] == 0


def test_sloping_leaf_pinched_level_is_clamped():
    """A level pinch 7 cm in from plant0/leaf1's tip, along its midrib, without a
    closing axis: the 100 mm fingers close on plant0/leaf2 beside it, which slopes
    across them; the pads stop wider than asked but both touch it, so it is held.
    """
    scene, ex = _default_scene_executor()
    leaf = next(lf for lf in scene.manifest.leaves if lf.id == "plant0/leaf1")
    base, tip = np.asarray(leaf.base), np.asarray(leaf.tip)
    mid = (base - tip) / np.linalg.norm(base - tip)
    grasp = np.round(tip + 0.07 * mid, 3)
    approach = np.array([mid[0], mid[1], 0.0]) / np.linalg.norm(mid[:2])
    assert _run(ex, ex.submit({"arm": "right", "action": "move_base", "target": grasp.tolist()})).ok
    r = _run(
        ex,
        ex.submit(
            {
                "arm": "right",
                "action": "grasp",
                "target": grasp.tolist(),
                "grip_width": 0.005,
                "approach": np.round(approach, 3).tolist(),
            }
        ),
    )
    assert r.ok and r.held == "plant0/leaf2", r
    width = ex.data.actuator_length[ex.model.actuator("right/grip").id]
    assert width > 0.005 + GRIP_WIDTH_TOLERANCE_M  # stopped on the leaf, not closed
    assert _fingers_touch(ex.ctx["right"], ex.model.body(r.held).id)


def _held_example_leaf():
    scene, ex = _default_scene_executor()
    steps = _example()
    assert _run(ex, ex.submit(steps["to_plant2"])).ok
    assert _run(ex, ex.submit(steps["pinch_leaf"])).ok
    return ex, ex.model.joint("plant2/leaf1/hinge")


def test_lift_straight_up_turns_the_leaf_on_its_hinge():
    ex, hinge = _held_example_leaf()
    q0 = float(ex.data.qpos[hinge.qposadr[0]])
    r = _run(ex, ex.submit({"arm": "right", "action": "lift", "offset": [0.0, 0.0, 0.1]}))
    assert r.ok and r.held == "plant2/leaf1", r
    assert float(ex.data.qpos[hinge.qposadr[0]]) - q0 > 0.3
    assert ex.holds.weld_error("right") < 0.005  # the hand followed the leaf's arc


def test_pulling_a_leaf_past_its_hinge_range_tears_it():
    ex, hinge = _held_example_leaf()
    q = float(ex.data.qpos[hinge.qposadr[0]])
    turn = -(q - float(hinge.range[0]) + 0.3)  # pushed down, 0.3 rad past its range
    anchor, axis = ex.data.xanchor[hinge.id].copy(), ex.data.xaxis[hinge.id].copy()
    r0 = ex.data.site_xpos[ex.ik.arms["right"].site] - anchor
    sign = 1.0
    for s in (1.0, -1.0):  # the sense that raises the tip
        probe = r0 * np.cos(0.1) + s * np.cross(axis, r0) * np.sin(0.1)
        if probe[2] > r0[2]:
            sign = s
    end = anchor + r0 * np.cos(turn) + sign * np.cross(axis, r0) * np.sin(turn)
    end += axis * (axis @ r0) * (1 - np.cos(turn))
    r = _run(ex, ex.submit({"arm": "right", "action": "lift", "target": np.round(end, 3).tolist()}))
    assert r.reason is Reason.LEAF_OVERSTRETCHED, r
    assert r.held is None


class _JointSteps:
    """Largest per-period change of every arm joint's command, servo target and qpos.

    Each is a ratio to the joint's speed limit times the control period.
    """

    def __init__(self, ex):
        self.ex = ex
        arms = ("left", "right")
        self.qadr = np.concatenate([ex.ik.arms[a].qadr for a in arms])
        self.acts = np.concatenate([ex.ik.arms[a].actuators for a in arms])
        self.per_period = np.concatenate([ex.joint_speed_limit(a) for a in arms]) * ex.control_dt
        self.last = self._now()
        self.worst = dict.fromkeys(("command", "ctrl", "qpos"), 0.0)

    def _now(self):
        ex = self.ex
        return {
            "command": np.concatenate([ex.q_cmd["left"], ex.q_cmd["right"]]),
            "ctrl": ex.data.ctrl[self.acts].copy(),
            "qpos": ex.data.qpos[self.qadr].copy(),
        }

    def __call__(self, ex=None):
        now = self._now()
        for k, v in now.items():
            ratio = float(np.max(np.abs(v - self.last[k]) / self.per_period))
            self.worst[k] = max(self.worst[k], ratio)
        self.last = now


#: Measured joints may overshoot their commanded speed a little (servo dynamics).
QPOS_STEP_MARGIN = 1.15


def test_example_file_moves_no_arm_joint_faster_than_its_limit():
    """Commands, servo targets and joints stay within the speed limit each 10 ms.

    The leaf grasp of this file rubs the hand along its own forearm near wrist_1's
    limit: the joint used to fall 0.25 rad behind its command and snap after it at
    three times its limit (0.098 rad in one period) when freed.
    """
    from harvest_bt.scene import default_scene
    from primitives.validation import load_command_file

    scene = default_scene(0)
    ex = Executor(scene.model, scene.make_data())
    watch = _JointSteps(ex)
    path = Path(__file__).resolve().parents[1] / "examples" / "commands" / "lift_leaf_and_cut.json"
    for p in load_command_file(path).primitives:
        r = _run(ex, ex.submit(p), max_steps=2000, check=watch)
        assert r.ok, r
    assert watch.worst["command"] <= 1.0 + 1e-9, watch.worst
    assert watch.worst["ctrl"] <= 1.0 + 1e-9, watch.worst
    assert watch.worst["qpos"] <= QPOS_STEP_MARGIN, watch.worst


def test_random_fast_reaches_move_no_arm_joint_faster_than_its_limit():
    """Concurrent random reaches at the fastest allowed speed (1.25), cancels and homes."""
    model, data = robot_only()
    ex = Executor(model, data)
    watch = _JointSteps(ex)
    rng = np.random.default_rng(21)
    for trial in range(12):
        hs = []
        for arm in ("left", "right"):
            side = 1.0 if arm == "left" else -1.0
            target = [rng.uniform(0.3, 0.6), side * rng.uniform(-0.15, 0.3), rng.uniform(0.8, 1.3)]
            p = {"arm": arm, "action": "move", "target": target, "speed": 1.25}
            if trial % 2:
                p["approach"] = [1.0, 0.0, 0.0]
            hs.append(ex.submit(p))
        for _ in range(int(rng.integers(20, 120))):
            ex.step()
            watch()
        for h in hs:
            if not ex.poll(h).done:
                ex.cancel(h)
        while ex.busy("left") or ex.busy("right"):
            ex.step()
            watch()
        if trial % 4 == 3:
            hs = [ex.submit({"arm": a, "action": "home", "speed": 1.25}) for a in ("left", "right")]
            while not all(ex.poll(h).done for h in hs):
                ex.step()
                watch()
    assert watch.worst["command"] <= 1.0 + 1e-9, watch.worst
    assert watch.worst["ctrl"] <= 1.0 + 1e-9, watch.worst
    assert watch.worst["qpos"] <= QPOS_STEP_MARGIN, watch.worst


def test_grasp_closing_axis_sets_the_fingers_direction():
    """With ``closing_axis`` the hand's x (its fingers' closing direction) follows it."""
    model, data = robot_only()
    ex = Executor(model, data)
    axis = np.array([0.0, -0.5, 1.0]) / np.linalg.norm([0.0, -0.5, 1.0])
    r = _run(
        ex,
        ex.submit(
            {
                "arm": "right",
                "action": "grasp",
                "target": [0.5, -0.25, 1.1],
                "grip_width": 0.01,
                "approach": [1.0, 0.0, 0.0],
                "closing_axis": axis.tolist(),
            }
        ),
    )
    assert r.reason is Reason.MISSED, r  # nothing there to hold
    assert r.final_error_mm <= 2.0
    x = ex.data.site_xmat[ex.ik.arms["right"].site].reshape(3, 3)[:, 0]
    # Either sense of the axis pinches alike (the executor may roll the hand half a turn).
    assert abs(float(x @ axis)) > np.cos(np.radians(3.0)), x


@pytest.mark.parametrize(
    ("arm", "action", "transit", "planned"),
    [
        ("right", "grasp", None, True),  # the executor's default for the hand
        ("right", "grasp", "straight", False),
        ("left", "cut_and_grip", None, False),  # ... and for the cutter
        ("left", "cut_and_grip", "planned", True),
    ],
)
def test_transit_field_chooses_a_planned_or_straight_way_in(
    monkeypatch, arm, action, transit, planned
):
    """``transit`` picks the way to a far pre-grasp pose: ``planned`` asks the transit
    planner for a configuration there (and reaches straight when it finds none),
    ``straight`` follows a Cartesian line; either way the tool ends at the target."""
    from primitives.executor import arm as arm_module

    asked = []
    real = arm_module.plan_transit

    def spy(ex, which, *args, **kwargs):
        asked.append(which)
        return real(ex, which, *args, **kwargs)

    monkeypatch.setattr(arm_module, "plan_transit", spy)
    model, data = robot_only()
    ex = Executor(model, data)
    target = [0.5, -0.25, 1.1] if arm == "right" else [0.5, 0.25, 1.1]
    prim = {"arm": arm, "action": action, "target": target, "approach": [1.0, 0.0, 0.0]}
    if action == "grasp":
        prim["grip_width"] = 0.01
    if transit is not None:
        prim["transit"] = transit
    r = _run(ex, ex.submit(prim))
    # Nothing there to hold or to cut: the reach is what is measured.
    assert r.reason in (Reason.MISSED, Reason.CUT_BLOCKED), r
    assert r.final_error_mm <= 2.0, r
    assert bool(asked) == planned and set(asked) <= {arm}, asked


def test_transit_plan_reaches_the_pose_and_keeps_the_pairs_clear():
    """The planner's configuration puts the tool at the pose, clear of the watched pairs."""
    from primitives.executor.planner import _clear, plan_transit

    scene, ex = _default_scene_executor()
    from primitives.executor.arm import quat_from_approach

    target = np.array([0.45, -0.3, 1.0])
    quat = quat_from_approach(np.array([1.0, 0.0, 0.0]), "right")
    plan = plan_transit(ex, "right", target, quat)
    again = plan_transit(ex, "right", target, quat)
    assert plan is not None and plan.path_clear
    assert np.array_equal(plan.q, again.q)  # deterministic
    d = mujoco.MjData(ex.model)
    d.qpos[:] = ex.data.qpos
    d.qpos[ex.ik.arms["right"].qadr] = plan.q
    mujoco.mj_kinematics(ex.model, d)
    assert np.linalg.norm(d.site_xpos[ex.ik.arms["right"].site] - target) < 0.002
    assert _clear(ex, d, "right", 0.0)
    lo, hi = ex.ik.arms["right"].lower, ex.ik.arms["right"].upper
    assert np.all(plan.q >= lo) and np.all(plan.q <= hi)
    # The simulated state was only read.
    assert np.array_equal(ex.data.qpos[ex.ik.arms["right"].qadr], ex.home_q["right"])


def test_transit_planner_runs_a_repeated_start_once():
    """A start equal to an earlier one (here current = home) is not run through the IK again.

    The IK is a pure function of its start, so the repeat could only give the same plan
    (sorted after the first, never returned). On hard seed 0 at reset the current
    posture fails for this pose (the hand rolled half a turn), so the planner goes on to
    the home start, which is the same configuration: solved once, and the plan found
    comes from another start.
    """
    from harvest_bt.episode import MujocoWorld
    from primitives.executor.planner import plan_transit

    ex = MujocoWorld(0, "hard").executor
    qa = ex.ik.arms["right"].qadr
    home = ex.home_q["right"].tobytes()
    assert ex.q_cmd["right"].tobytes() == home  # the arm is at home: current = home
    solved: list[bytes] = []
    solve = ex.ik.driven_velocity

    def recording(q, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        solved.append(q[qa].tobytes())
        return solve(q, *args, **kwargs)

    ex.ik.driven_velocity = recording
    # (A leaf pre-grasp pose of that episode moved 3 cm aside and 6 cm down: the pose
    # itself has no plan from any start since the hand's arm keeps off the truss's
    # fruit, and 3 cm down none since it keeps off its rachis too.)
    pose = (
        np.array([0.2741, -0.1201, 1.1619]),
        np.array([0.7285, -0.2703, 0.5699, 0.2673]),
        np.array([0.3702, -0.0224, 1.1905]),
    )
    plan = plan_transit(ex, "right", *pose)
    ex.ik.driven_velocity = solve
    assert solved.count(home) == 1, solved.count(home)  # each IK run starts with a solve
    assert plan is not None and plan.start not in ("current", "home"), plan
    assert np.array_equal(plan.q, plan_transit(ex, "right", *pose).q)  # deterministic


def test_transit_planner_follows_a_failed_approach_once(monkeypatch):
    """Starts that converge to a posture whose straight approach failed skip the approach.

    On hard seed 1 at reset this leaf pre-grasp pose is reached by five starts at one
    posture (to within 1e-9 rad) whose straight approach then drifts off; the approach
    is followed once, and the plan (none) is the same as with every approach followed.
    """
    import primitives.executor.planner as planner
    from harvest_bt.episode import MujocoWorld

    pose = (
        np.array([0.4265, -0.117, 1.398]),
        np.array([0.3696, -0.4278, -0.5846, -0.5819]),
        np.array([0.4357, 0.0225, 1.3911]),
    )
    runs = {}
    converge = planner._converge
    for label, same in (("skip", planner.APPROACH_SAME_POSTURE_RAD), ("all", -1.0)):
        ex = MujocoWorld(1, "hard").executor
        monkeypatch.setattr(planner, "APPROACH_SAME_POSTURE_RAD", same)
        approaches: list[bytes] = []

        def counting(ex_, arm, q, target, quat, iterations, converge=converge, log=approaches):
            if iterations == planner.APPROACH_ITERATIONS:
                log.append(np.round(q[ex_.ik.arms[arm].qadr], 6).tobytes())
            return converge(ex_, arm, q, target, quat, iterations)

        monkeypatch.setattr(planner, "_converge", counting)
        runs[label] = (planner.plan_transit(ex, "right", *pose), approaches)
    (skip_plan, skip_runs), (all_plan, all_runs) = runs["skip"], runs["all"]
    assert skip_plan is None and all_plan is None
    n = planner.APPROACH_SAMPLES
    assert len(all_runs) >= 3 * n, len(all_runs)  # the same approach followed again and again
    assert len(skip_runs) < len(all_runs)
    firsts = skip_runs[::n]  # each followed approach's first sub-target starts at its posture
    assert len(firsts) == len(set(firsts)), "an approach followed twice from one posture"
