"""Behaviour-tree nodes, idioms and tree builders."""
