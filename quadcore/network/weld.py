"""Welding a patch network's quads into one mesh, for export.

Vertices are shared by construction (the corners, then each side's inner
points, then each patch's interior), not by a distance tolerance, so the
welded mesh is conforming wherever the network is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .export import ExportError, write_mesh

__all__ = ["QuadMesh", "weld"]


@dataclass
class QuadMesh:
    """A welded quad mesh: one vertex per position shared by patches.

    Attributes
    ----------
    points : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, 4)
    face_patches : ndarray of shape (n_faces,)
        Patch id of every face.
    folded_faces : ndarray of int
        Faces that fold over or flip against the surface (scaled Jacobian
        <= 0 in their patch); an exporter should warn when there are any.
    overlapping_faces : ndarray of int
        Faces of patches that lie over other patches on the surface (see
        :mod:`quadcore.network.overlap`): quads on top of other quads.
    """

    points: np.ndarray
    faces: np.ndarray
    face_patches: np.ndarray
    folded_faces: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    overlapping_faces: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))

    @property
    def n_folded(self) -> int:
        return len(self.folded_faces)

    @property
    def n_overlapping(self) -> int:
        return len(self.overlapping_faces)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_vertices(self) -> int:
        return len(self.points)

    def save(self, path, **options) -> None:
        """Write the mesh as OBJ or PLY, chosen by the file suffix (see :mod:`quadcore.export`), atomically.

        Raises
        ------
        ExportError
            For another suffix, a folder that does not exist or a file that
            cannot be written; the message says what to change, and the
            file on disk is untouched.
        """
        path = Path(path)
        if not path.parent.is_dir():
            raise ExportError(f"cannot save the mesh to {str(path)!r}: the folder {str(path.parent)!r} does not "
                              "exist; create it or choose another folder")
        try:
            write_mesh(path, self.points, self.faces, **options)
        except OSError as error:
            raise ExportError(f"cannot write the mesh {str(path)!r}: {error.strerror or error}; "
                              "choose a file you can write") from error

    def to_polydata(self):
        """The mesh as a :class:`pyvista.PolyData` of quads, with a ``patch`` cell array."""
        import pyvista as pv

        cells = np.hstack([np.full((len(self.faces), 1), 4, dtype=np.int64), self.faces]).ravel()
        mesh = pv.PolyData(np.array(self.points), cells)
        mesh.cell_data["patch"] = self.face_patches
        return mesh


def weld(graph, mesher, patches=None) -> QuadMesh:
    """The up-to-date quads of every filled patch of ``mesher`` (or of those of ``patches``) as one welded mesh."""
    meshes = mesher.meshes if patches is None else {p: mesher.meshes[p] for p in patches if p in mesher.meshes}
    points = []
    corner_index = {}
    for c, corner in graph.corners.items():
        corner_index[c] = len(corner_index)
        points.append(corner.position[None])
    next_index = len(corner_index)
    side_offset = {}
    for s, side in graph.sides.items():
        if any(p in meshes for p in graph.side_patches[s]):
            side_points = mesher.side_samples(side)[0]
            side_offset[s] = next_index
            points.append(side_points[1:-1])
            next_index += side.count - 1
    faces, face_patches, folded, overlapping = [], [], [], []
    n_faces = 0
    for p in sorted(meshes):
        mesh, patch = meshes[p], graph.patches[p]
        topology = mesh.embedded.topology
        local_to_global = np.empty(topology.n_vertices, dtype=np.int64)
        for ids, s, f in zip(topology.side_vertices, patch.sides, patch.forward):
            side = graph.sides[s]
            inner = side_offset[s] + np.arange(side.count - 1)
            inner = inner if f else inner[::-1]
            local_to_global[ids[1:-1]] = inner
            start, end = side.corners if f else side.corners[::-1]
            local_to_global[ids[0]] = corner_index[start]
            local_to_global[ids[-1]] = corner_index[end]
        local_to_global[topology.interior] = next_index + np.arange(len(topology.interior))
        points.append(mesh.points[topology.interior])
        next_index += len(topology.interior)
        faces.append(local_to_global[mesh.faces])
        face_patches.append(np.full(mesh.n_faces, p, dtype=np.int64))
        folded.append(n_faces + mesh.folded_faces)
        overlapping.append(n_faces + mesher.overlaps.faces(p, mesh.embedded))
        n_faces += mesh.n_faces
    points = np.vstack(points) if points else np.empty((0, 3))
    faces = np.vstack(faces) if faces else np.empty((0, 4), dtype=np.int64)
    face_patches = np.concatenate(face_patches) if face_patches else np.empty(0, dtype=np.int64)
    # Corners and sides of no filled patch are left out of the mesh.
    used = np.zeros(len(points), dtype=bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    folded = np.concatenate(folded) if folded else np.empty(0, dtype=np.int64)
    overlapping = np.concatenate(overlapping) if overlapping else np.empty(0, dtype=np.int64)
    return QuadMesh(points[used], remap[faces], face_patches, folded, overlapping)
