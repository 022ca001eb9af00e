"""Regenerate the shipped mesh files (binary STL) with trimesh.

    python meshes/make_meshes.py

Every mesh is written beside this script. The output is deterministic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent


def sponge() -> trimesh.Trimesh:
    """The sponge of DESIGN §4: 0.10 × 0.07 × 0.04 m.

    The origin is the TCP, the centre of the contact face; the body lies at
    z <= 0, so TCP +z points out of the contact face.
    """
    mesh = trimesh.creation.box(extents=(0.10, 0.07, 0.04))
    mesh.apply_translation((0.0, 0.0, -0.02))
    return mesh


def bread_loaf() -> trimesh.Trimesh:
    """A bread loaf, 0.20 × 0.10 × 0.10 m, origin at the centre of its base.

    A box for the crumb and a half-cylinder crust on top, merged into one
    closed surface by their convex hull (a loaf is convex enough).
    """
    base = trimesh.creation.box(extents=(0.20, 0.10, 0.06))
    base.apply_translation((0.0, 0.0, 0.03))
    crust = trimesh.creation.cylinder(radius=0.05, height=0.20, sections=32)
    crust.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)))
    crust.apply_translation((0.0, 0.0, 0.05))
    return trimesh.util.concatenate([base, crust]).convex_hull


def brush() -> trimesh.Trimesh:
    """A crumb brush head, 0.12 × 0.05 × 0.05 m, origin at the centre of its bristle face."""
    mesh = trimesh.creation.box(extents=(0.12, 0.05, 0.05))
    mesh.apply_translation((0.0, 0.0, -0.025))
    return mesh


MESHES = {"sponge.stl": sponge, "bread.stl": bread_loaf, "brush.stl": brush}


def main() -> None:
    for name, make in MESHES.items():
        mesh = make()
        if not mesh.is_watertight:
            raise RuntimeError(f"{name} is not watertight")
        (HERE / name).write_bytes(trimesh.exchange.stl.export_stl(mesh))
        print(f"wrote {HERE / name}: {len(mesh.faces)} faces, extents {mesh.extents.round(3)}")


if __name__ == "__main__":
    main()
