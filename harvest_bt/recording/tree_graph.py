"""A py_trees tree as a graph: unique node keys, a tidy tree layout, status codes.

Node keys are the behaviours' names, made unique in pre-order by a ``#2``, ``#3``
suffix where names repeat, so a key names one node for the whole run (it becomes the
entity ``tree/status/<key>``). The layout is a tidy tree: leaves sit side by side in
pre-order, every parent centred over its first and last child, depth downwards; no two
nodes overlap and edges never cross.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass, field

import py_trees

#: Status lane values: what ``tree/status/<node>`` holds.
STATUS_CODES: dict[py_trees.common.Status, int] = {
    py_trees.common.Status.INVALID: 0,
    py_trees.common.Status.RUNNING: 1,
    py_trees.common.Status.SUCCESS: 2,
    py_trees.common.Status.FAILURE: 3,
}
#: Node colours in the graph view, by status (RGBA).
STATUS_COLORS: dict[py_trees.common.Status, tuple[int, int, int, int]] = {
    py_trees.common.Status.INVALID: (150, 150, 150, 255),
    py_trees.common.Status.RUNNING: (240, 180, 30, 255),
    py_trees.common.Status.SUCCESS: (60, 180, 75, 255),
    py_trees.common.Status.FAILURE: (220, 50, 50, 255),
}
#: Horizontal distance between neighbouring leaves in graph units.
X_SPACING = 140.0
#: Vertical distance between tree levels in graph units.
Y_SPACING = 110.0


@dataclass(frozen=True)
class TreeSnapshot:
    """The shape of a tree at one moment, with a position per node.

    Attributes:
        keys: Unique key per node, in pre-order (root first).
        ids: The behaviours' ``id`` (uuid) in the same order.
        labels: Display label per node (name and class, name over class, two lines).
        positions: (x, y) per node in graph units, y growing downwards.
        edges: (parent key, child key) pairs.
        nodes: The behaviours themselves, in the order of :attr:`keys`.
    """

    keys: tuple[str, ...]
    ids: tuple[uuid.UUID, ...]
    labels: tuple[str, ...]
    positions: tuple[tuple[float, float], ...]
    edges: tuple[tuple[str, str], ...]
    nodes: tuple[py_trees.behaviour.Behaviour, ...] = field(default=(), compare=False, repr=False)
    # The shape as two flat lists (see ``matches``): children per node, in pre-order,
    # and every node's children's ``id``, concatenated.
    _counts: list[int] = field(default_factory=list, compare=False, repr=False)
    _child_ids: list[int] = field(default_factory=list, compare=False, repr=False)

    @classmethod
    def of(cls, root: py_trees.behaviour.Behaviour) -> TreeSnapshot:
        """Take the snapshot of the tree under ``root``."""
        order: list[tuple[py_trees.behaviour.Behaviour, int]] = []

        def visit(node: py_trees.behaviour.Behaviour, depth: int) -> None:
            order.append((node, depth))
            for child in node.children:
                visit(child, depth + 1)

        visit(root, 0)
        seen: dict[str, int] = {}
        keys: list[str] = []
        for node, _ in order:
            n = seen.get(node.name, 0) + 1
            seen[node.name] = n
            keys.append(node.name if n == 1 else f"{node.name} #{n}")
        key_of = {node.id: key for (node, _), key in zip(order, keys, strict=True)}

        xs: dict[uuid.UUID, float] = {}
        next_leaf = [0.0]

        def place(node: py_trees.behaviour.Behaviour) -> float:
            if not node.children:
                xs[node.id] = next_leaf[0]
                next_leaf[0] += 1.0
            else:
                child_x = [place(c) for c in node.children]
                xs[node.id] = 0.5 * (child_x[0] + child_x[-1])
            return xs[node.id]

        place(root)
        edges = tuple(
            (key_of[node.id], key_of[child.id]) for node, _ in order for child in node.children
        )
        return cls(
            keys=tuple(keys),
            ids=tuple(node.id for node, _ in order),
            labels=tuple(f"{node.name}\n{type(node).__name__}" for node, _ in order),
            positions=tuple((xs[node.id] * X_SPACING, depth * Y_SPACING) for node, depth in order),
            edges=edges,
            nodes=tuple(node for node, _ in order),
            _counts=[len(node.children) for node, _ in order],
            _child_ids=[id(c) for node, _ in order for c in node.children],
        )

    def statuses(self, root: py_trees.behaviour.Behaviour) -> list[py_trees.common.Status]:
        """Current status of every node, in the order of :attr:`keys`."""
        if root is not (self.nodes[0] if self.nodes else None):
            by_id = {node.id: node.status for node in root.iterate()}
            return [by_id.get(i, py_trees.common.Status.INVALID) for i in self.ids]
        return [node.status for node in self.nodes]

    def matches(self, root: py_trees.behaviour.Behaviour) -> bool:
        """Whether ``root`` still has this shape (same nodes in the same order).

        Every node keeps its number of children and each child in its place: two flat
        list comparisons (the recorder asks every tick; a loop per node cost ~60 us).
        """
        if not self.nodes or root is not self.nodes[0]:
            return False
        nodes = self.nodes
        return [len(n.children) for n in nodes] == self._counts and [
            id(c) for n in nodes for c in n.children
        ] == self._child_ids
