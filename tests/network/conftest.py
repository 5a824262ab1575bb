"""Shared surfaces and networks for the network tests (built once per session)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from quadcore.builders import grid_network
from quadcore.surface import Surface

MESHES = Path(__file__).resolve().parents[2] / "tests" / "data"
# The analytic shapes of the generated meshes (tests/data/make_meshes.py).
sys.path.insert(0, str(MESHES))

# Grid placements (orthographic views) that hit each mesh everywhere.
GRIDS = {
    "bunny": dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06),
    "spot": dict(center=[0.013, 0.0, 0.2], view=[0, -1, 0], up=[0, 0, 1], width=0.5, height=0.9),
    "fandisk": dict(center=[3.2, 14.85, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=1.5, height=1.0),
}
FILES = {"bunny": "stanford-bunny.obj", "spot": "spot.obj", "fandisk": "fandisk.obj"}


@pytest.fixture(scope="session")
def surfaces():
    return {name: Surface.load(MESHES / file) for name, file in FILES.items()}


@pytest.fixture(scope="session")
def bunny(surfaces):
    return surfaces["bunny"]


def make_grid(surface, name, columns=3, rows=3, count=6, triangles=False):
    return grid_network(surface, columns=columns, rows=rows, count=count, triangles=triangles, **GRIDS[name])


def check_welded(network):
    """Assert the welded mesh is manifold, consistently oriented and conforming; return it."""
    mesh = network.welded_mesh()
    faces = mesh.faces
    assert mesh.n_faces == network.predicted_face_count()
    assert len(np.unique(faces)) == mesh.n_vertices  # every vertex used
    # No two vertices at one position: welded, not merely touching.
    assert len(np.unique(mesh.points, axis=0)) == mesh.n_vertices
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2)
    assert len(np.unique(directed, axis=0)) == len(directed), "an edge is used twice in one direction"
    undirected, uses = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert uses.max() <= 2
    # Conforming: the only open edges are those of network sides with one patch.
    border = sum(network.side(s).count for s in network.sides
                 if len([p for p in network.side_patches(s) if network.patch_mesh(p)]) == 1)
    assert int((uses == 1).sum()) == border
    # Manifold at vertices: the faces around each vertex form one fan.
    open_edges = undirected[uses == 1]
    assert np.bincount(open_edges.ravel(), minlength=mesh.n_vertices).max() <= 2
    return mesh


def check_on_surface_and_facing(network, patch):
    """Every vertex of a patch on the surface, every quad facing the way the surface does there, none folded."""
    mesh = network.patch_mesh(patch)
    surface = network.surface
    assert mesh is not None, network.problem(patch)
    assert surface.closest_points(mesh.points).distances.max() < 1e-6 * surface.diagonal
    quads = mesh.points[mesh.faces]
    normals = np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1])
    centres = surface.closest_points(quads.mean(axis=1))
    assert (np.einsum("ij,ij->i", normals, surface.face_normals[centres.triangles]) > 0).all()
    assert mesh.n_folded == 0 and mesh.min_scaled_jacobian > 0


ASSETS = Path(__file__).resolve().parents[2] / "assets"


@pytest.fixture
def demo_network_factory():
    """A function giving a fresh copy of the demo session's network."""
    from quadcore.session import load_session

    return lambda: load_session(ASSETS / "demo_session.json")
