"""The golden device: the bit-exact golden model behind :class:`rtunit.link.device.Device`'s
interface (``info``, ``upload``, ``trace``, ``stats``, ``abort``, ``close``).

Built from a board and a precision, it holds what that board holds and answers what it
answers: the INFO record the board reports, the capacity checks of an upload (the indexed
triangle layout of an SDRAM board included), and each ray's result bit for bit as the RTL
computes it (:func:`rtunit.model.golden.trace` with the board's stack depth and step budget
and the precision's format, intersector and node layout). It counts what it models: rays,
results, node visits and triangle tests; its ``cycles`` and ``busy_cycles`` stay 0.

    from rtunit.link.golden import GoldenDevice

    dev = GoldenDevice("ulx3s-85f")
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
    hits = dev.trace(recs)          # protocol.HIT_DTYPE, as Device.trace returns
"""

from __future__ import annotations

import numpy as np

from .. import config as cfg
from .. import protocol as P
from ..model import golden
from ..model.bvh import expand_indexed
from .device import DeviceError, DeviceInfo, SceneTooBig, _make_progress, scene_images

__all__ = ["GoldenDevice", "golden_info", "golden_answers"]


def golden_info(board: cfg.Board, prec: cfg.Precision) -> DeviceInfo:
    """The INFO record a ``board`` built for ``prec`` reports (what the golden device models)."""
    return DeviceInfo(version=P.VERSION, exp_w=prec.exp_w, man_w=prec.man_w,
                      intersector=prec.intersector_id, stack_depth=board.stack_depth,
                      node_capacity=board.node_records(prec.name),
                      tri_capacity=board.tri_records(prec.device_name),
                      clock_hz=board.clock_hz, baud=board.baud, ray_queue=board.ray_queue,
                      hit_queue=board.hit_queue, max_payload=P.MAX_PAYLOAD,
                      name=prec.device_name, rays_per_frame=P.RAYS_PER_FRAME,
                      vtx_capacity=board.vtx_records(prec.device_name),
                      tri_layout=P.TRI_LAYOUT[board.tri_layout(prec.device_name)])


class GoldenDevice:
    """The golden model of ``board`` running ``precision``, as a device.

    Parameters
    ----------
    board : str or rtunit.config.Board
        A :data:`rtunit.config.BOARDS` name or a Board.
    precision : str or rtunit.config.Precision, optional
        A :data:`rtunit.config.PRECISIONS` name (or device name such as ``fp32-watertight``)
        or a Precision; default the board's.

    Attributes
    ----------
    board : rtunit.config.Board
    precision : rtunit.config.Precision
    url : str
        ``"golden"`` (a device has the URL it was opened with).
    last_info : rtunit.link.device.DeviceInfo
    prim_map : (n_tris,) int64 or None
        Record index -> primitive of an indexed scene (as Device's).
    """

    url = "golden"
    verified = True               # nothing to damage between host and model
    retried = duplicates = bad_frames = corrupt_blocks = 0

    def __init__(self, board="sim", precision=None):
        self.board = cfg.board(board) if isinstance(board, str) else board
        if precision is None:
            precision = self.board.precision
        self.precision = cfg.precision(precision) if isinstance(precision, str) else precision
        self.last_info = golden_info(self.board, self.precision)
        self.prim_map = None
        self._nodes = self._tris = None
        self._stats = dict.fromkeys(P.STATS_DTYPE.names, 0)
        self._fstats = dict.fromkeys(P.FRAME_STATS_DTYPE.names, 0)
        self._tables: dict = {}
        self.last_frame = None
        self._closed = False

    def _open(self) -> None:
        if self._closed:
            raise DeviceError("the golden device is closed")

    def info(self) -> DeviceInfo:
        """The INFO record ``board`` reports when built for ``precision``."""
        self._open()
        return self.last_info

    def scene_images(self, node_words, tri_words, n_records: int, n_tris: int):
        """The memory images an upload stores (see :func:`rtunit.link.device.scene_images`)."""
        return scene_images(self.last_info, node_words, tri_words, n_records, n_tris)

    def upload(self, node_words, tri_words, n_records: int, n_tris: int, progress=None) -> None:
        """Hold the scene as the board's memories would (Device.upload's parameters).

        Raises
        ------
        SceneTooBig
            The scene exceeds what the board holds (nothing is kept).
        ValueError
            The word counts do not match the record counts.
        """
        self._open()
        n_records, n_tris = int(n_records), int(n_tris)
        images, n_vtx, prim = self.scene_images(node_words, tri_words, n_records, n_tris)
        cap = self.last_info
        if n_tris > cap.tri_capacity or n_records > cap.node_capacity or n_vtx > cap.vtx_capacity:
            vx = f" / {n_vtx} vertices" if prim is not None else ""
            vc = f" / {cap.vtx_capacity} vertices" if prim is not None else ""
            raise SceneTooBig(f"scene needs {n_tris} triangles / {n_records} nodes{vx}; "
                              f"{self.board.name} holds {cap.tri_capacity} triangles / "
                              f"{cap.node_capacity} nodes{vc}")
        words = {mem: w for mem, w in images}
        self._nodes = words[P.MEM["NODE"]]
        self._tris = (words[P.MEM["TRI"]] if prim is None else
                      expand_indexed(words[P.MEM["TRI"]], words[P.MEM["VTX"]]))
        self.prim_map = prim
        _make_progress(progress)(sum(len(w) for w in words.values()))

    def trace(self, rays, progress=None) -> np.ndarray:
        """Trace ray records (``protocol.RAY_DTYPE``) with the golden model; returns
        ``protocol.HIT_DTYPE`` results in ray order, as :meth:`Device.trace` does."""
        self._open()
        rays = np.asarray(rays).reshape(-1)
        if rays.dtype.names is None or set(rays.dtype.names) != set(P.RAY_DTYPE.names):
            raise TypeError(f"rays must be a structured array with fields {P.RAY_DTYPE.names}")
        if self._nodes is None:
            raise DeviceError("no scene uploaded to the golden device")
        p = self.precision
        hits = (golden.trace(self._nodes, self._tris, rays, p.fmt,
                             stack_depth=self.board.stack_depth, intersector=p.intersector,
                             quantized=p.quantized,
                             step_budget=self.board.step_budget(p.device_name))
                if len(rays) else np.zeros(0, P.HIT_DTYPE))
        if self.prim_map is not None:                 # record index -> primitive
            hit = (hits["flags"] & P.HIT_FLAG) != 0
            hits["prim"][hit] = self.prim_map[hits["prim"][hit].astype(np.int64)]
        st = self._stats
        st["rays_in"] += len(hits)
        st["hits_out"] += len(hits)
        st["node_visits"] += int(hits["nodes"].sum())
        st["tri_tests"] += int(hits["tris"].sum())
        _make_progress(progress)(len(hits))
        return hits

    def stats(self, clear: bool = False) -> dict:
        """The counters it models (``rays_in``, ``hits_out``, ``node_visits``, ``tri_tests``;
        ``cycles`` and ``busy_cycles`` 0) as Device.stats returns them."""
        self._open()
        out = dict(self._stats)
        if clear:
            self._stats = dict.fromkeys(P.STATS_DTYPE.names, 0)
        return out

    # ------------------------------------------------------------------ the frame unit
    def has_frame_unit(self) -> bool:
        """False: the boards it models have no frame unit yet, so ``rtunit render`` plans
        host passes on it; :meth:`frame` renders a frame all the same (the golden frame)."""
        return False

    def upload_tables(self, lights=None, materials=None, tri_mat=None, progress=None) -> None:
        """Hold the frame unit's tables (Device.upload_tables' parameters)."""
        self._open()
        for name, v in (("lights", lights), ("materials", materials), ("tri_mat", tri_mat)):
            if v is not None:
                self._tables[name] = np.array(v)

    def frame(self, req, camera, lights=None, materials=None, tri_mat=None,
              progress=None) -> np.ndarray:
        """The frame the board's frame unit renders, bit for bit (Device.frame's parameters
        and result: (H, W, 3) uint8, RGB565 widened to RGB888)."""
        from ..model.frame import render_frame, rgb565
        from .frames import decode_pixels

        self._open()
        if self._nodes is None:
            raise DeviceError("no scene uploaded to the golden device")
        self.upload_tables(lights, materials, tri_mat)
        t = self._tables
        if any(k not in t for k in ("lights", "materials", "tri_mat")):
            raise DeviceError("the golden device has no light, material or triangle-material "
                              "table: pass them (or upload_tables) first")
        p = self.precision
        r = np.asarray(req).reshape(-1)[0]
        nl, nm = int(r["n_lights"]), int(r["n_materials"])
        try:
            res = render_frame(self._nodes, self._tris, req, camera, t["lights"][:nl],
                               t["materials"][:nm], t["tri_mat"], p.fmt,
                               intersector=p.intersector, stack_depth=self.board.stack_depth,
                               quantized=p.quantized)
        except ValueError as e:
            raise DeviceError(f"FRAME refused: {e}") from None
        fs = self._fstats
        fs["primary_rays"] += res.stats["primary_rays"]
        fs["shadow_rays"] += res.stats["shadow_rays"]
        fs["pixels_out"] += res.stats["pixels_out"]
        fs["frames"] += 1
        self.last_frame = {"lines": int(r["height"]), "duplicates": 0, "wants": 0}
        _make_progress(progress)(res.codes.shape[0] * res.codes.shape[1])
        flags = int(r["flags"])
        if flags & P.FRAME_FLAGS["RGB565"]:
            h, w = res.codes.shape[:2]
            raw = rgb565(res.codes).astype("<u2").view(np.uint8).reshape(h, 2 * w)
            return decode_pixels(raw, w, flags)
        return res.codes

    def frame_stats(self, clear: bool = False) -> dict:
        """The FSTATS counters it models (``lines_resent`` stays 0: no link)."""
        self._open()
        out = dict(self._fstats)
        if clear:
            self._fstats = dict.fromkeys(P.FRAME_STATS_DTYPE.names, 0)
        return out

    def abort(self, give_up: float | None = None) -> None:
        """Nothing runs between calls: nothing to abort."""
        self._open()

    def close(self) -> None:
        """Close (idempotent); a closed golden device refuses every command."""
        self._closed = True

    def __enter__(self) -> "GoldenDevice":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<rtunit GoldenDevice {self.board.name} {self.precision.device_name}>"


def golden_answers(board, precision, packed, recs) -> np.ndarray:
    """What ``board`` running ``precision`` answers to ray records ``recs`` on the packed
    scene ``packed`` (a :class:`rtunit.model.bvh.PackedScene`), bit for bit: the results a
    measurement checks its device against (``protocol.HIT_DTYPE``, in ray order)."""
    dev = GoldenDevice(board, precision)
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
    return dev.trace(recs)
