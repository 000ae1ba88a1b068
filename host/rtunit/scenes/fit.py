"""Decimate a mesh to what a board's scene memories hold (``rtunit fit``).

A board holds ``tri_capacity`` triangle records and ``node_capacity`` node records in the
configuration it runs (:meth:`rtunit.config.Board.node_records`, ``Board.tri_cap``; the INFO
record reports the same two numbers), and on a board with indexed triangles
``vtx_capacity`` vertices as well. The triangle count of a decimated mesh is what the
decimator is asked for; its node count is not: it depends on the tree the builder makes. So
:func:`fit_mesh` builds and packs every candidate exactly as an upload does (a golden
upload's :func:`rtunit.scenes.mesh.device_scene`: the device frame of narrow formats, the
board's stack depth, q16 node layouts) and lowers the target until the packed scene fits both
memories.

Decimation is quadric edge collapse (Garland and Heckbert), through trimesh's
``simplify_quadric_decimation`` (the fast-simplification package).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..protocol import VTX_WORDS

__all__ = ["FitError", "FitResult", "fit_mesh", "decimate"]

MIN_TRIANGLES = 4          # a smaller target is refused: quadric decimation degenerates there
_MARGIN = 0.98             # each retry asks for 2 % below the proportional estimate


class FitError(ValueError):
    """The mesh cannot be brought within the board's capacity (one-line message)."""


@dataclass(frozen=True)
class FitResult:
    """What :func:`fit_mesh` made.

    Attributes
    ----------
    mesh : rtunit.scenes.mesh.Mesh
        The decimated mesh (the input itself when it already fits).
    tris_before, tris_after, nodes : int
        Triangles of the input and of the result; node records of the result's packed BVH.
    tri_capacity, node_capacity : int
        What the board holds in the configuration (``precision``).
    board, precision : str
    attempts : int
        BVH builds it took (one per candidate).
    """

    mesh: object
    tris_before: int
    tris_after: int
    nodes: int
    tri_capacity: int
    node_capacity: int
    board: str
    precision: str
    attempts: int

    def summary(self) -> str:
        """One line: triangles before/after, nodes, and the board's capacity."""
        return (f"{self.mesh.name}: {self.tris_before} -> {self.tris_after} triangles, "
                f"{self.nodes} node records; {self.board} ({self.precision}) holds "
                f"{self.tri_capacity} triangles / {self.node_capacity} nodes "
                f"({self.attempts} BVH build{'s' if self.attempts != 1 else ''})")


def decimate(mesh, target: int):
    """Quadric decimation of ``mesh`` to about ``target`` faces.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
        ``vertices (V, 3)``, ``faces (F, 3)``.
    target : int
        Faces wanted (the decimator may stop a little above or below).

    Returns
    -------
    rtunit.scenes.mesh.Mesh
        ``vertices (V', 3)``, ``faces (F', 3)``; same name.
    """
    import trimesh

    from .mesh import Mesh

    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    out = tm.simplify_quadric_decimation(face_count=int(target))
    faces = np.asarray(out.faces, dtype=np.int64)
    return Mesh(np.asarray(out.vertices, dtype=np.float64), faces, name=mesh.name)


def fit_mesh(mesh, board: str, precision: str | None = None, *, target: int | None = None,
             max_attempts: int = 16, max_leaf: int = 4, bins: int = 16) -> FitResult:
    """Decimate ``mesh`` until its packed scene fits ``board`` in ``precision``.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    board : str
        :data:`rtunit.config.BOARDS` name.
    precision : str, optional
        :data:`rtunit.config.PRECISIONS` name (default: the board's).
    target : int, optional
        At most this many triangles (default: the board's triangle capacity). A target above
        the capacity, or below ``MIN_TRIANGLES``, is refused.
    max_attempts : int
        BVH builds before giving up.
    max_leaf, bins : int
        BVH builder parameters, as for :meth:`rtunit.api.Session.upload`.

    Returns
    -------
    FitResult

    Raises
    ------
    FitError
        Impossible target, or no candidate fits within ``max_attempts`` (or the decimator
        stops making the mesh smaller).
    """
    from .. import config
    from .mesh import device_scene

    b = config.board(board)
    pr = config.precision(precision or b.precision)
    tri_cap, node_cap = b.tri_records(pr.device_name), b.node_records(pr.name)
    vtx_cap = b.vtx_records(pr.device_name)      # 0 unless the triangles are indexed
    prec = pr.name
    goal = tri_cap if target is None else int(target)
    if goal > tri_cap:
        raise FitError(f"target {goal} triangles exceeds {board} ({prec}) capacity of "
                       f"{tri_cap} triangles")
    if goal < MIN_TRIANGLES:
        raise FitError(f"target {goal} triangles: at least {MIN_TRIANGLES} needed")
    cand, last = mesh, None
    for attempt in range(1, max_attempts + 1):
        if cand.n_tris > goal:
            cand = decimate(mesh, goal)
        if last is not None and cand.n_tris >= last:
            raise FitError(f"{mesh.name}: decimation stops at {cand.n_tris} triangles; "
                           f"{board} ({prec}) holds {tri_cap} triangles / {node_cap} nodes")
        packed = device_scene(cand, pr, b.stack_depth, max_leaf=max_leaf, bins=bins)[0]
        vtx_ratio = 1.0
        if vtx_cap:                            # indexed triangles: the vertex memory too
            from ..model.bvh import index_triangles

            n_vtx = index_triangles(packed.tri_words)[1].size // VTX_WORDS
            vtx_ratio = vtx_cap / n_vtx
        if packed.n_tris <= tri_cap and packed.n_records <= node_cap and vtx_ratio >= 1:
            return FitResult(mesh=cand, tris_before=mesh.n_tris, tris_after=packed.n_tris,
                             nodes=packed.n_records, tri_capacity=tri_cap,
                             node_capacity=node_cap, board=board, precision=prec,
                             attempts=attempt)
        ratio = min(tri_cap / packed.n_tris, node_cap / packed.n_records, vtx_ratio)
        last = cand.n_tris
        goal = min(cand.n_tris - 1, int(cand.n_tris * ratio * _MARGIN))
        if goal < MIN_TRIANGLES:
            break
    raise FitError(f"{mesh.name}: no decimation of {mesh.n_tris} triangles fits {board} "
                   f"({prec}: {tri_cap} triangles / {node_cap} nodes) in {max_attempts} tries")
