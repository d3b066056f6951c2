"""Reference images for the VLM prompt, from generated scenes marked from ground truth.

Each question gets three solved examples (the paper's Eq. 3 composite puts them left of
the target): the head camera's view of a generated one-plant scene (noise off), the
target truss boxed, the answer taken from the scene's manifest by the oracle. They are
built once per process and question (a few hundred milliseconds) and cached.
"""

from __future__ import annotations

from functools import cache

from harvest_bt.perception.vlm_composite import Reference

#: (seed, difficulty) of the three references per question.
REFERENCE_SCENES: dict[str, tuple[tuple[int, str], ...]] = {
    "occlusion": ((9001, "easy"), (9002, "moderate"), (9003, "hard")),
    "leaf_grasp_point": ((9011, "moderate"), (9012, "hard"), (9013, "hard")),
    "cut_point": ((9021, "easy"), (9022, "easy"), (9023, "moderate")),
}


@cache
def scene_references(question: str) -> tuple[Reference, ...]:
    """The three references of a question (cached per process).

    Raises:
        ValueError: Unknown question; the message lists the valid ones.
    """
    if question not in REFERENCE_SCENES:
        raise ValueError(f"unknown VLM question '{question}'. Valid: {sorted(REFERENCE_SCENES)}")
    from harvest_bt.perception.oracle import OraclePerceiver
    from harvest_bt.scene import generate
    from harvest_bt.scene.sensors import render_observation

    refs = []
    for seed, difficulty in REFERENCE_SCENES[question]:
        scene = generate(seed, difficulty)
        data = scene.make_data()
        obs = render_observation(scene.model, data, noise=False)
        oracle = OraclePerceiver(scene.manifest)
        truss = oracle.find_trusses(obs).trusses[0]
        if question == "occlusion":
            a = oracle.occlusion(obs, truss)
            answer = {"occluded": a.occluded, "ratio": round(a.ratio, 2)}
        elif question == "leaf_grasp_point":
            p = oracle.leaf_grasp_point(obs, truss)
            answer = {"u": p.pixel[0], "v": p.pixel[1]}
        else:
            c = oracle.cut_point(obs, truss)
            answer = {"u": c.pixel[0], "v": c.pixel[1]}
        refs.append(Reference(obs.rgb, truss.box, answer, f"seed {seed}, {difficulty}, {truss.id}"))
    return tuple(refs)
