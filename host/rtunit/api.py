"""rtunit's Python API: open a device, upload a scene, trace rays, render images.

The same calls drive a board on a serial port, a simulated board (started, and stopped again,
for you when no port is given) and the bit-exact golden model (``golden=True``, no device at
all)::

    import rtunit, trimesh

    with rtunit.open() as dev:                     # no port: a simulated board
        dev.upload(trimesh.creation.icosphere())
        hits = dev.trace(rays)                     # rays (N, 8): ox oy oz dx dy dz tmin tmax
        hits["hit"], hits["t"], hits["prim"]       # numpy arrays, one entry per ray

    img, stats = rtunit.render("demo", size=(320, 240))   # (240, 320, 3) uint8

Everything here works in the caller's coordinates: a narrow float format (fp20, fp16) gets the
scene and rays moved into a device frame inside :meth:`Session.upload` / :meth:`Session.trace`
(:meth:`rtunit.scenes.mesh.Mesh.device_transform`), which leaves every ray's t, u, v and primitive
unchanged. See docs/api.md.
"""

from __future__ import annotations

import os
import time

import numpy as np

from . import config as cfg
from . import protocol as P
from .link.device import DeviceError
from .link.golden import GoldenDevice, golden_info  # noqa: F401  (golden_info: its old home)
from .renderer.tracers import SessionTracer

__all__ = ["open", "simulate", "Session", "trace", "render", "as_mesh", "check_rays",
           "load_rays", "resolve_precision", "info_dict", "ConfigurationError", "DEFAULT_TIMEOUT", "DEFAULT_BAUD"]

DEFAULT_TIMEOUT = 10.0
"""Seconds without an answer from a device before giving up."""
DEFAULT_BAUD = 3_000_000
"""Line rate for a serial port (a ``socket://`` URL ignores it)."""
HIT_KEYS = ("hit", "t", "u", "v", "prim", "flags", "nodes", "tris", "overflow", "invalid",
            "budget")
"""The arrays :meth:`Session.trace` returns, in this order."""


class ConfigurationError(DeviceError):
    """The device runs another arithmetic configuration than asked for, or one this host
    does not know."""


# ------------------------------------------------------------------------------ configuration

_ISECT_NAMES = {v: k for k, v in cfg.INTERSECTORS.items()}


def _reported_precision(info) -> cfg.Precision | None:
    """The precision named in the device's INFO name (``q16-mt`` -> q16), if this host knows it."""
    return cfg.PRECISIONS.get(info.name.partition("-")[0])


def board_of(board) -> cfg.Board:
    """``board`` as a :class:`rtunit.config.Board`: a :data:`rtunit.config.BOARDS` or
    :data:`rtunit.config.FRAME_BUILDS` name, or a Board itself (e.g.
    ``dataclasses.replace(config.BOARDS["ulx3s-85f"], core="seq")``, a board with another core
    or option, which a measurement compares against the board's own)."""
    if isinstance(board, cfg.Board):
        return board
    return cfg.board(board)


def resolve_precision(precision: str | None = None, intersector: str | None = None, info=None,
                      board="sim") -> cfg.Precision:
    """The arithmetic configuration to use.

    Parameters
    ----------
    precision : str, optional
        A :data:`rtunit.config.PRECISIONS` name (or a device name such as ``fp20-watertight``).
        Default: the device's own configuration (from ``info``), else ``board``'s.
    intersector : {"mt", "watertight"}, optional
        Default: the device's, else the one in ``precision``, else Moller-Trumbore.
    info : rtunit.link.device.DeviceInfo, optional
        The connected device's INFO record.
    board : str or rtunit.config.Board
        A :data:`rtunit.config.BOARDS` name (or a Board), for the default without ``info``.

    Returns
    -------
    rtunit.config.Precision

    Raises
    ------
    ConfigurationError
        ``info`` names a float format this host does not know.
    ValueError
        Unknown precision, intersector or board name.
    """
    if precision:
        return cfg.precision(precision, intersector)
    if info is not None:
        own = _reported_precision(info)
        isect = intersector or _ISECT_NAMES.get(info.intersector, "mt")
        if own is not None and (own.exp_w, own.man_w) == (info.exp_w, info.man_w):
            return own.with_intersector(isect)
        for p in cfg.PRECISIONS.values():
            if (p.exp_w, p.man_w) == (info.exp_w, info.man_w):
                return p.with_intersector(isect)
        raise ConfigurationError(f"device runs a {info.exp_w}-bit-exponent/{info.man_w}-bit-"
                                 f"fraction format ({info.name}) this host does not know")
    return cfg.precision(board_of(board).precision, intersector)


def check_configuration(info, prec: cfg.Precision) -> None:
    """Raise :class:`ConfigurationError` (one line) unless the device reporting ``info``
    runs ``prec``: float format, quantized boxes and intersector."""
    if (info.exp_w, info.man_w) != (prec.exp_w, prec.man_w):
        raise ConfigurationError(
            f"device runs a {info.exp_w}-bit-exponent/{info.man_w}-bit-fraction format "
            f"({info.name}), not {prec.name}; pass the matching --precision")
    own = _reported_precision(info)
    if prec.quantized != bool(own is not None and own.quantized):
        raise ConfigurationError(
            f"device runs {info.name}, not {prec.device_name} (quantized boxes "
            f"{'off' if prec.quantized else 'on'} there); pass the matching --precision")
    if info.intersector != prec.intersector_id:
        theirs = _ISECT_NAMES.get(info.intersector, f"code {info.intersector}")
        raise ConfigurationError(f"device runs the {theirs} intersector ({info.name}), not "
                                 f"{prec.intersector}; pass the matching --intersector")


def sim_precision_name(prec: cfg.Precision) -> str:
    """The precision name a simulated board is built for: ``fp32`` for Moller-Trumbore (the
    board's usual build name), else ``fp32-watertight`` and so on."""
    return prec.name if prec.intersector == "mt" else prec.device_name


def info_dict(info) -> dict:
    """The INFO record as a JSON-ready dict: every field, the intersector by name (its code
    as ``intersector_code``) and ``precision``, the name of the host's configuration with
    that float format (None if this host knows none)."""
    d = {k: getattr(info, k) for k in ("name", "version", "exp_w", "man_w")}
    try:
        prec = resolve_precision(info=info).name
    except ConfigurationError:
        prec = None
    d.update(precision=prec, intersector=_ISECT_NAMES.get(info.intersector),
             intersector_code=info.intersector)
    d.update({k: getattr(info, k) for k in ("stack_depth", "node_capacity", "tri_capacity",
                                            "vtx_capacity", "clock_hz", "baud", "ray_queue",
                                            "hit_queue", "max_payload", "rays_per_frame")})
    d["tri_layout"] = {v: k for k, v in P.TRI_LAYOUT.items()}.get(info.tri_layout,
                                                                  info.tri_layout)
    return d


# ------------------------------------------------------------------------------ inputs


def as_mesh(scene):
    """A :class:`rtunit.scenes.mesh.Mesh` from what a user may hold.

    Parameters
    ----------
    scene : Mesh, str or path-like, object with ``vertices`` and ``faces``, or (V, F) pair
        A mesh file or built-in scene name (:func:`rtunit.scenes.mesh.resolve_scene`), a
        ``trimesh.Trimesh`` (or anything with ``vertices`` (V, 3) and ``faces`` (F, 3)),
        or a ``(vertices, faces)`` tuple. Face order is kept: hit ``prim`` indexes it.

    Returns
    -------
    rtunit.scenes.mesh.Mesh
        Validated (raises :class:`rtunit.scenes.mesh.MeshError` on no triangles, bad indices,
        non-finite vertices).
    """
    from .scenes.mesh import Mesh, MeshError, resolve_scene

    if isinstance(scene, Mesh):
        return scene.validate()
    if isinstance(getattr(scene, "mesh", None), Mesh):      # an rtunit.scenes.Scene
        return scene.mesh.validate()
    if isinstance(scene, (str, os.PathLike)):
        return resolve_scene(scene)
    if isinstance(scene, tuple) and len(scene) == 2:
        return Mesh(*scene).validate()
    if hasattr(scene, "vertices") and hasattr(scene, "faces"):
        name = getattr(scene, "metadata", {}).get("file_name") if hasattr(scene, "metadata") \
            else None
        return Mesh(np.asarray(scene.vertices), np.asarray(scene.faces),
                    name=str(name or type(scene).__name__)).validate()
    raise MeshError(f"cannot use a {type(scene).__name__} as a scene: pass a mesh file, a "
                    f"built-in scene name, a trimesh.Trimesh or (vertices, faces)")


def check_rays(rays, what: str = "rays") -> np.ndarray:
    """Check an (N, 8) float32/float64 ray array ``ox oy oz dx dy dz tmin tmax``.

    Returns
    -------
    (N, 8) float64

    Raises
    ------
    ValueError
        Another shape or dtype (one line, starting with ``what``).
    """
    arr = np.asarray(rays)
    if arr.ndim != 2 or arr.shape[1] != 8 or arr.dtype not in (np.float32, np.float64):
        raise ValueError(f"{what} must be an (N, 8) float32/float64 array "
                         f"(ox oy oz dx dy dz tmin tmax), got shape {arr.shape} {arr.dtype}")
    return arr.astype(np.float64)


def load_rays(path) -> np.ndarray:
    """The (N, 8) float64 rays of an ``.npy`` file, checked as :func:`check_rays` does.

    A ValueError (one line naming the file) says what is wrong: no such file, not one
    readable .npy array, another shape or dtype, or no rays at all.
    """
    from pathlib import Path

    from .files import npy_error

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"rays file not found: {path}")
    try:
        rays = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        raise ValueError(f"rays: {npy_error(path, e)}") from None
    if not isinstance(rays, np.ndarray):
        raise ValueError(f"{path}: expected one .npy array, not an .npz archive")
    try:
        rays = check_rays(rays)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
    if len(rays) == 0:
        raise ValueError(f"{path}: no rays")
    return rays


def _check_size(size) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in size)
    except (TypeError, ValueError):
        raise ValueError(f"size must be (width, height), got {size!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise ValueError(f"size {w}x{h}: width and height must be 1..8192")
    return w, h


def _bar(progress, total: int, desc: str):
    """A context manager giving the ``progress`` argument for Device.upload/trace."""
    import contextlib

    from .progress import progress_bar

    if progress is None or isinstance(progress, bool):
        return progress_bar(total, desc, enabled=progress)
    return contextlib.nullcontext(progress)


# ------------------------------------------------------------------------------ session


class Session:
    """An open device: a board, a simulated board, or the golden model. Context manager.

    Made by :func:`open`; closing it (``with`` or :meth:`close`) closes the port and stops a
    simulator :func:`open` started, on exceptions too.

    Attributes
    ----------
    info : rtunit.link.device.DeviceInfo
        The device's INFO record (capacities, float format, clock, baud, name). For the
        golden model: what the board it models reports.
    precision : rtunit.config.Precision
        The arithmetic configuration in use (the device's, unless :func:`open` was asked for
        another, in which case the device was checked to run it).
    device : rtunit.link.device.Device or rtunit.link.golden.GoldenDevice
        What traces: the protocol driver of a board or simulated board, or the golden
        device (the golden model of ``board``, with Device's interface).
    simulator : rtunit.link.simulator.Simulator or None
        The simulated board :func:`open` started, if any.
    board : rtunit.config.Board
        The board a simulator or the golden model models (for a port: the ``board`` given).
    mesh : rtunit.scenes.mesh.Mesh or None
        The uploaded scene, in the caller's coordinates.
    scene : rtunit.model.bvh.PackedScene or None
        The uploaded BVH and triangle records (``n_tris``, ``n_records``, ``build_seconds``).
    last_trace : dict or None
        Figures of the last :meth:`trace`: ``rays``, ``hits``, ``wall_s``; on a device also
        ``stats`` (the device counters that trace moved, see :meth:`stats`) and ``clock_hz``;
        with a simulator ``sim`` (the simulator's own stats, e.g. ``cycles_per_second``).
    """

    def __init__(self, device, *, precision: cfg.Precision, board: cfg.Board, info=None,
                 simulator=None) -> None:
        self.device = device
        self.info = info if info is not None else device.info()
        self._precision = precision
        self.board = board
        self.simulator = simulator
        self.mesh = None
        self.scene = None
        self.last_trace: dict | None = None
        self._frame = None
        self._closed = False

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("session is closed: open a new one (rtunit.open)")

    @property
    def precision(self) -> cfg.Precision:
        """The arithmetic configuration in use (raises :class:`ConfigurationError` for a
        device opened with ``check=False`` whose format this host does not know)."""
        if isinstance(self._precision, Exception):
            raise self._precision
        return self._precision

    @property
    def golden(self) -> bool:
        """True for the golden model (a :class:`rtunit.link.golden.GoldenDevice`)."""
        return isinstance(self.device, GoldenDevice)

    # ------------------------------------------------------------------ scene
    def upload(self, scene, *, progress=None, max_leaf: int = 4, bins: int = 16):
        """Build the scene's BVH for this device's configuration and upload it.

        Parameters
        ----------
        scene : mesh-like
            See :func:`as_mesh`: a ``trimesh.Trimesh``, an :class:`rtunit.scenes.mesh.Mesh`, a mesh
            file or built-in scene name, or ``(vertices (V, 3), faces (F, 3))``.
        progress : None, bool, callable or object with ``update(n)``
            None: a progress bar on stderr when it is a terminal or ``RTUNIT_PROGRESS=1``;
            True/False: always/never; else given the words each WRITE frame stored.
        max_leaf, bins : int
            BVH builder parameters (:func:`rtunit.model.bvh.build_bvh`).

        Returns
        -------
        rtunit.model.bvh.PackedScene
            ``n_tris``, ``n_records``, ``build_seconds``, the packed words.

        Raises
        ------
        rtunit.link.device.SceneTooBig
            The scene does not fit the device's memories (nothing is written).
        rtunit.scenes.mesh.MeshError, rtunit.model.bvh.BVHError
            The scene cannot be used or built.
        """
        from .model.bvh import validate_scene

        self._check_open()
        mesh, packed, frame = self._pack(scene, max_leaf, bins)
        validate_scene(packed.node_words, packed.n_records, packed.n_tris)   # structure
        self.mesh = self.scene = None
        images = self.device.scene_images(packed.node_words, packed.tri_words,
                                          packed.n_records, packed.n_tris)[0]
        total = sum(len(w) for _, w in images)
        with _bar(progress, total, "upload words") as bar:
            self.device.upload(packed.node_words, packed.tri_words, packed.n_records,
                               packed.n_tris, progress=bar)
        self.mesh, self.scene, self._frame = mesh, packed, frame
        return packed

    def pack(self, scene, *, max_leaf: int = 4, bins: int = 16):
        """Build and pack the scene exactly as :meth:`upload` would, without uploading it or
        checking it against the device's capacity (to see whether, and how well, it fits).

        Parameters
        ----------
        scene : mesh-like (see :func:`as_mesh`)
        max_leaf, bins : int
            BVH builder parameters (:func:`rtunit.model.bvh.build_bvh`).

        Returns
        -------
        rtunit.model.bvh.PackedScene
        """
        return self._pack(scene, max_leaf, bins)[1]

    def _pack(self, scene, max_leaf: int, bins: int):
        from .scenes.mesh import device_scene

        mesh = as_mesh(scene)
        packed, frame = device_scene(mesh, self.precision, self.info.stack_depth,
                                     max_leaf=max_leaf, bins=bins)
        return mesh, packed, frame

    # ------------------------------------------------------------------ rays
    def trace(self, rays, any_hit: bool = False, *, progress=None,
              desc: str = "trace rays", strict: bool = False) -> dict:
        """Trace rays against the uploaded scene.

        Parameters
        ----------
        rays : (N, 8) float32 or float64
            ``ox oy oz dx dy dz tmin tmax`` per ray, in the scene's coordinates.
        any_hit : bool
            Stop each ray at its first hit (shadow rays) instead of finding the closest.
        progress : None, bool, callable or object with ``update(n)``
            As for :meth:`upload`, counting results.
        desc : str
            Label of the progress bar.
        strict : bool
            Refuse invalid rays (NaN/inf components, zero direction, NaN bound, tmax <
            tmin: :func:`rtunit.renderer.rays.validate_rays`) with a ValueError naming them, before
            anything is sent. Default: trace them; the device answers each with a miss
            flagged ``invalid`` at no traversal cost, and ``last_trace["invalid_rays"]``
            names them in one line.

        Returns
        -------
        dict of (N,) numpy arrays
            ``hit`` bool; ``t``, ``u``, ``v`` float32 (t = inf on a miss; barycentrics of
            the hit); ``prim`` int64 face index into the uploaded mesh (-1 on a miss);
            ``flags`` uint8 raw hit flags (``protocol.SPEC["hit_flags"]``); ``nodes``,
            ``tris`` int64 node visits and triangle tests of the ray; ``overflow``,
            ``invalid``, ``budget`` bool (traversal stack overflowed; invalid ray; the
            per-ray step budget ended it). Entry i belongs to ray i.

        Raises
        ------
        ValueError
            ``rays`` is not an (N, 8) float array.
        RuntimeError
            No scene was uploaded.
        rtunit.link.device.DeviceError
            The device reported an error or stopped answering.
        """
        from .model import golden
        from .scenes.mesh import transform_rays
        from .renderer.rays import describe_invalid, validate_rays

        self._check_open()
        if not isinstance(any_hit, (bool, np.bool_)):
            raise TypeError(f"any_hit must be True or False, got {any_hit!r}")
        rays = check_rays(rays)
        if self.scene is None:
            raise RuntimeError("no scene uploaded: call upload() before trace()")

        prec = self.precision
        dev_rays, t_scale = transform_rays(rays, self._frame, unit_dirs=True)
        recs = golden.rays_to_words(dev_rays, prec.fmt, any_hit=any_hit)
        rep: dict = {"rays": len(rays)}
        bad = validate_rays(recs, prec.fmt)
        if bad.any():
            if strict:
                raise ValueError(describe_invalid(bad))
            rep["invalid_rays"] = describe_invalid(bad)
        t0 = time.perf_counter()
        before, sent0 = self.device.stats(), getattr(self.device, "rays_sent", 0)
        with _bar(progress, len(recs), desc) as bar:
            hits = self.device.trace(recs, progress=bar)
        after = self.device.stats()
        if not self.golden:                     # the golden model counts no cycles
            rep["stats"] = {k: (after[k] - before[k]) % (1 << 8 * P.STATS_DTYPE[k].itemsize)
                            for k in after}     # the counters wrap
            # rays the host put on the link, resends included (a damaged or overdue RAYS
            # frame is sent again: the device may trace a ray twice, STATS counting both)
            rep["stats"]["rays_sent"] = getattr(self.device, "rays_sent", 0) - sent0
            rep["clock_hz"] = self.info.clock_hz
        rep["wall_s"] = time.perf_counter() - t0
        res = golden.hits_from_words(hits, prec.fmt)
        if t_scale is not None:                   # device t -> the caller's (exact: 2**n)
            res["t"] = (res["t"] * t_scale).astype(np.float32)
        res["flags"] = hits["flags"].astype(np.uint8)
        res = {k: res[k] for k in HIT_KEYS}
        rep["hits"] = int(res["hit"].sum())
        rep["flags"] = {k: int(res[k].sum()) for k in ("invalid", "overflow", "budget")}
        if self.simulator is not None:
            rep["sim"] = self.simulator.poll_stats()
        self.last_trace = rep
        return res

    def stats(self, clear: bool = False) -> dict:
        """The device counters (``protocol.STATS_DTYPE`` fields: ``cycles``, ``busy_cycles``,
        ``node_visits``, ``tri_tests``, ``rays_in``, ``hits_out``) as a dict of ints.

        ``clear=True`` zeroes them after reading. The golden model counts only what it
        models (node visits, triangle tests, rays); its ``cycles`` stay 0.
        """
        self._check_open()
        return self.device.stats(clear=clear)

    def link_stats(self) -> dict:
        """What the link did so far, as a dict (readable after :meth:`close` too).

        From the host's driver: ``sent_bytes`` (bytes of every frame sent), ``retried``
        (frames or rays sent again), ``duplicates`` (results received twice), ``bad_frames``
        (frames received damaged) and ``frame_sizes`` (what the adaptive frame sizes settled
        on, :attr:`rtunit.link.device.Device.frame_sizes`). With a simulator :func:`open`
        started, also ``cycles`` (clock cycles simulated) and ``injected`` (the faults the
        simulated link put in, per kind and direction; empty without ``link_faults``), from
        the simulator's latest stats (it is asked now while it runs). The golden model has
        no link: every count is 0.
        """
        dev = self.device
        out = {"sent_bytes": getattr(dev, "tx_bytes", 0), "retried": getattr(dev, "retried", 0),
               "duplicates": getattr(dev, "duplicates", 0),
               "bad_frames": getattr(dev, "bad_frames", 0),
               "frame_sizes": getattr(dev, "frame_sizes", {})}
        sim = self.simulator
        if sim is not None:
            st = sim.poll_stats() if sim.running else sim.stats
            out["cycles"] = int(st["cycles"]) if st else 0
            out["injected"] = dict(st.get("faults", {})) if st else {}
        return out

    # ------------------------------------------------------------------ images
    def render(self, scene=None, size=(100, 100), *, camera=None, progress=None):
        """Render an image.

        A scene with lights and materials (an :class:`rtunit.scenes.Scene` that is not
        ``plain``, or a TOML/glTF file or effect built-in such as ``"cornell"``) is rendered
        with its effects as planned passes (rtunit.renderer, docs/effects.md): only the passes
        the scene calls for are traced. Anything else is a mesh, rendered normal-shaded:
        ``rgb = (n/|n| + 1)/2`` of the hit face on a black background.

        Parameters
        ----------
        scene : Scene, scene name/file or mesh-like, optional
            Uploaded first when given (see :meth:`upload`); default: the uploaded mesh.
        size : (width, height)
        camera : object with ``rays(width, height) -> (H*W, 8)``, optional
            Mesh rendering only: e.g. :class:`rtunit.scenes.camera.Camera`; default
            :func:`rtunit.scenes.camera.frame_mesh` of the scene (an effect scene has its own).
        progress : as for :meth:`trace`

        Returns
        -------
        img : (height, width, 3) uint8
        stats : dict
            ``width``, ``height``, ``n_tris``, ``n_records``, ``build_s`` (BVH build),
            ``wall_s`` and ``passes``: one dict per ray pass traced (``name``: ``primary``,
            ``shadow``, ``reflection``, ``refraction``, ``ao``, ``indirect``) with ``rays``
            and the device counters the pass moved (``stats``).
        """
        w, h = _check_size(size)
        t0 = time.perf_counter()
        effect = _effect_scene(scene)
        if effect is not None:
            from .renderer import Renderer, to_srgb8
            tracer = SessionTracer(self, effect.mesh, progress=progress)
            r = Renderer(effect, tracer, self.precision.device_name, w, h)
            img = to_srgb8(r.render())
            passes = [{"name": k, "rays": rec.rays, "stats": dict(rec.stats)}
                      for k, rec in r.records.items()]
        else:
            from .scenes.camera import Camera, frame_mesh
            from .renderer.shade import normal_image

            if scene is not None:
                self.upload(scene, progress=progress)
            if self.scene is None:
                raise RuntimeError("no scene: pass one or call upload() first")
            cam = camera if camera is not None else frame_mesh(self.mesh, aspect=w / h)
            img = np.zeros((h, w, 3), dtype=np.uint8)
            # a band of rows at a time: memory stays bounded at any size (our Camera makes
            # bands; another camera object is asked for the whole image at once)
            step = max(1, RENDER_BAND_RAYS // w) if isinstance(cam, Camera) else h
            total: dict = {}
            with _bar(progress, w * h, "render rays") as bar:
                for r0 in range(0, h, step):
                    r1 = min(h, r0 + step)
                    rays = cam.rays(w, h, (r0, r1)) if step < h else cam.rays(w, h)
                    res = self.trace(rays, progress=bar if bar is not None else False)
                    img[r0:r1] = normal_image(res["hit"], res["prim"], self.mesh, w, r1 - r0)
                    _accumulate(total, self.last_trace)
            self.last_trace = total
            passes = [{"name": "primary", **total}]
        stats = {"width": w, "height": h, **self.scene_figures(),
                 "wall_s": time.perf_counter() - t0, "passes": passes}
        return img, stats

    def frame(self, scene, size=None, *, spp: int = 1, seed: int | None = None,
              jitter: bool | None = None, rgb565: bool = False, progress=None):
        """Render a frame on the device's frame unit: the board makes the camera and shadow
        rays, shades and sends pixels (docs/frame.md); only the scene, the tables and the
        image cross the link.

        Parameters
        ----------
        scene : rtunit.scenes.Scene, or a scene name/file with lights and materials
            Point, spot and directional lights; diffuse materials with emission (a mirror
            or glass material as its diffuse part) (:func:`rtunit.renderer.onchip.frame_inputs`).
        size : (width, height), optional
            Default: the scene's.
        spp : int
            Samples per pixel, 1..256 (box filter).
        seed : int, optional
            Of the jitter hash (default: the scene's).
        jitter : bool, optional
            Jitter the samples inside the pixel (default: ``spp > 1``).
        rgb565 : bool
            Pixels as RGB565 on the link (half the bytes); the image is widened back to
            RGB888.
        progress : as for :meth:`trace`, counting pixels

        Returns
        -------
        img : (height, width, 3) uint8
            sRGB codes, bit for bit :func:`rtunit.renderer.onchip.golden_frame`'s, whatever
            the link damaged (every row arrives once).
        stats : dict
            ``width``, ``height``, ``spp``, ``n_tris``, ``n_records``, ``build_s``,
            ``wall_s``, ``fstats`` (the FSTATS counters this frame moved: ``primary_rays``,
            ``shadow_rays``, ``pixels_out``, ``lines_resent``, ``frames``), ``link_bytes``
            (both ways, FRAME to the last LINE_ACK; ``link_rx_bytes`` of them from the
            device), ``link_rays`` (the device's STATS
            ``rays_in`` over the frame: rays that came over the link, 0 when every ray was
            made on the chip), ``board_s`` (the device's STATS cycles
            over the frame at its clock; None on the golden model) and ``link`` (the host's
            figures: LINE frames, duplicates, rows asked for again, ...).

        Raises
        ------
        ValueError
            A light kind the unit has no program for, or a size beyond ``[frame_caps]``.
        rtunit.link.device.DeviceError
            The device has no frame unit, refused the frame or stopped answering (one line).
        """
        from . import scenes
        from .renderer.onchip import frame_inputs

        self._check_open()
        effect = _effect_scene(scene)
        if effect is None:
            if isinstance(scene, scenes.Scene):
                effect = scene
            else:
                raise ValueError(f"frame needs a scene with lights and materials, not "
                                 f"{scene!r} (render a mesh with render())")
        w, h = _check_size(size) if size is not None else (effect.options.width,
                                                          effect.options.height)
        t0 = time.perf_counter()
        inp = frame_inputs(effect, self.precision, w, h, spp=spp, seed=seed, jitter=jitter,
                           rgb565=rgb565, stack_depth=self.info.stack_depth)
        dev = self.device
        if not self.golden and not dev.has_frame_unit():   # the golden model renders frames
            raise DeviceError(f"{dev.url} has no frame unit: render {effect.name} on the host "
                              f"(Session.render)")
        p = inp.packed
        self.mesh = self.scene = None
        dev.upload(p.node_words, p.tri_words, p.n_records, p.n_tris)
        self.mesh, self.scene, self._frame = effect.mesh, p, inp.frame
        dev.upload_tables(inp.lights, inp.materials, inp.tri_mat)
        before, st0 = dev.frame_stats(), dev.stats()
        tx0, rx0 = getattr(dev, "tx_bytes", 0), getattr(dev, "rx_bytes", 0)
        with _bar(progress, w * h, "frame pixels") as bar:
            img = dev.frame(inp.req, inp.camera, progress=bar)
        tx, rx = getattr(dev, "tx_bytes", 0) - tx0, getattr(dev, "rx_bytes", 0) - rx0
        st1 = dev.stats()
        cycles = (st1["cycles"] - st0["cycles"]) % (1 << 32)
        after = dev.frame_stats()
        fst = {k: (after[k] - before[k]) % (1 << 32) for k in after}
        return img, {"width": w, "height": h, "spp": spp, **self.scene_figures(),
                     "wall_s": time.perf_counter() - t0, "fstats": fst,
                     "link_bytes": tx + rx, "link_rx_bytes": rx,
                     "link_rays": (st1["rays_in"] - st0["rays_in"]) % (1 << 32),
                     "board_s": None if self.golden else cycles / self.info.clock_hz,
                     "link": dict(getattr(dev, "last_frame", None) or {})}

    def scene_figures(self) -> dict:
        """``n_tris``, ``n_records`` and ``build_s`` of the uploaded scene."""
        s = self.scene
        return {"n_tris": s.n_tris, "n_records": s.n_records, "build_s": s.build_seconds}

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Close the port and stop a simulator :func:`open` started (idempotent)."""
        self._closed = True
        try:
            self.device.close()
        finally:
            if self.simulator is not None:
                self.simulator.stop()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        what = ("golden model" if self.golden else
                f"simulated {self.board.name}" if self.simulator is not None else self.device.url)
        return f"<rtunit.Session {what} {self.info.name}>"


def open(port: str | None = None, board="sim", precision: str | None = None,
         intersector: str | None = None, timeout: float = DEFAULT_TIMEOUT,
         baud: int = DEFAULT_BAUD, *, golden: bool = False, check: bool = True,
         link_faults=None, device_options: dict | None = None,
         simulator_options: dict | None = None) -> Session:
    """Open a device session (use it as a context manager).

    Parameters
    ----------
    port : str, optional
        Device URL: ``/dev/ttyUSB1`` (a board), ``socket://127.0.0.1:PORT`` (``rtunit sim``).
        Default: start a simulated ``board`` (its Verilator build is cached; the first one
        takes a minute or two) and stop it when the session closes.
    board : str or rtunit.config.Board
        :data:`rtunit.config.BOARDS` (or :data:`rtunit.config.FRAME_BUILDS`) name the
        simulator or golden model models, or a Board (:func:`board_of`: a board with another
        core or option).
    precision, intersector : str, optional
        Arithmetic configuration (:func:`resolve_precision`). Default: the device's own, or
        ``board``'s. With a port, a device running another configuration is refused.
    link_faults : str or dict, optional
        A simulated board only (no port, not golden): the simulator damages the bytes of
        its link in both directions, seeded (:func:`rtunit.link.simulator.link_fault_spec`,
        e.g. ``"drop=1e-3,flip=1e-3,seed=5"``; ``rtunit sim --link-faults``); what it put in
        is in :meth:`Session.link_stats` (``injected``).
    timeout : float
        Seconds without an answer before a command gives up.
    baud : int
        Line rate of a serial port (ignored for ``socket://`` and the simulator).
    golden : bool
        No device: the bit-exact golden model of ``board`` traces in numpy (slow: use for
        checks and small jobs; results equal the hardware's bit for bit).
    device_options : dict, optional
        More keyword arguments for :class:`rtunit.link.device.Device` (``retries``,
        ``write_window``, ...).
    simulator_options : dict, optional
        More keyword arguments for the :class:`rtunit.link.simulator.Simulator` started without a
        port (``extra_args``, ``max_seconds``, ...).
    check : bool
        Refuse a device whose configuration is not the requested one (or unknown) now; with
        False the session opens anyway (to read ``info``) and the error is raised when the
        configuration is first needed.

    Returns
    -------
    Session

    Raises
    ------
    rtunit.link.device.DeviceError
        The port cannot be opened or the device does not answer.
    ConfigurationError
        The device does not run the requested configuration.
    rtunit.link.simulator.SimulatorError
        The simulator failed to build or start.
    """
    b = board_of(board)
    if link_faults and (golden or port is not None):
        raise ValueError("link_faults damage a simulated board's link: pass no port and not "
                         "golden=True")
    if golden:
        if port is not None:
            raise ValueError("golden=True runs the model on this host: it takes no port")
        prec = resolve_precision(precision, intersector, board=b)
        return Session(GoldenDevice(b, prec), precision=prec, board=b)
    from .link.device import Device

    sim = None
    if port is None:
        sim = simulate(b, precision, intersector, link_faults=link_faults,
                       **(simulator_options or {})).start()
        port, baud = sim.url, b.baud
    dev = None
    try:
        dev = Device(port, baud=baud, timeout=timeout, **(device_options or {}))
        info = dev.info()
        try:
            prec = resolve_precision(precision, intersector, info=info, board=b)
            check_configuration(info, prec)
        except ConfigurationError as e:
            if check:
                raise
            prec = e                          # raised when the precision is first needed
        return Session(dev, info=info, precision=prec, board=b, simulator=sim)
    except BaseException:
        if dev is not None:
            dev.close()
        if sim is not None:
            sim.stop()
        raise


def simulate(board="sim", precision: str | None = None, intersector: str | None = None, *,
             link_faults=None, **simulator_options):
    """A simulated ``board`` (its binary built if not cached), not started and not connected
    to: :func:`open` starts one like this when it is given no port.

    For what goes between the host and the simulated board (a proxy that damages bytes, a
    fuzzer of raw frames): ``with rtunit.api.simulate() as sim:`` starts it (and stops it
    again), then ``open(port=sim.url)`` (or a proxy's URL) talks to it like to a board.

    Parameters
    ----------
    board, precision, intersector, link_faults
        As for :func:`open`.
    **simulator_options
        More keyword arguments for :class:`rtunit.link.simulator.Simulator`.

    Returns
    -------
    rtunit.link.simulator.Simulator
        Not started (``start()`` or ``with``); once started its ``url`` is
        ``socket://127.0.0.1:PORT``.
    """
    from .link.simulator import Simulator

    b = board_of(board)
    prec = resolve_precision(precision, intersector, board=b)
    if link_faults:
        simulator_options = {**simulator_options, "link_faults": link_faults}
    return Simulator(board=b, precision=sim_precision_name(prec), **simulator_options)


# ------------------------------------------------------------------------------ one-shot calls


RENDER_BAND_RAYS = 1 << 16
"""Rays per band when :meth:`Session.render` traces a large image band by band."""


def _accumulate(total: dict, rep: dict) -> None:
    """Add one trace's figures (:attr:`Session.last_trace`) into ``total``: counts and
    times add up, the device counters too; the rest (clock, simulator stats) is the latest."""
    for k, v in rep.items():
        if k in ("rays", "hits", "wall_s"):
            total[k] = total.get(k, 0) + v
        elif k in ("stats", "flags"):
            st = total.setdefault(k, {})
            for name, x in v.items():
                st[name] = st.get(name, 0) + x
        else:
            total[k] = v


def _effect_scene(scene):
    """``scene`` as an :class:`rtunit.scenes.Scene` with lights and materials, or None for a
    mesh (or a plain scene, which is rendered as its mesh)."""
    from . import scenes

    if isinstance(scene, scenes.Scene):
        return None if scene.plain else scene
    if isinstance(scene, (str, os.PathLike)) and scenes.is_effect_scene(scene):
        return scenes.load_scene(scene)
    return None


def _open_kw(kw: dict) -> dict:
    names = ("port", "board", "precision", "intersector", "timeout", "baud", "golden",
             "link_faults", "device_options", "simulator_options")
    bad = set(kw) - set(names)
    if bad:
        raise TypeError(f"unexpected keyword arguments {sorted(bad)}; open() takes {names}")
    return kw


def trace(scene, rays, any_hit: bool = False, *, progress=None, **open_kw) -> tuple[dict, dict]:
    """Open a device, upload ``scene``, trace ``rays``, close.

    Parameters
    ----------
    scene : mesh-like (see :func:`as_mesh`)
    rays : (N, 8) float32/float64
    any_hit : bool
    progress : see :meth:`Session.trace`
    **open_kw
        ``port``, ``board``, ``precision``, ``intersector``, ``timeout``, ``baud``,
        ``golden``, ``device_options``, ``simulator_options`` of :func:`open`.

    Returns
    -------
    hits : dict of (N,) arrays (see :meth:`Session.trace`)
    report : dict
        :attr:`Session.last_trace` plus ``n_tris``, ``n_records``, ``build_s``.
    """
    rays = check_rays(rays)
    with open(**_open_kw(open_kw)) as s:
        s.upload(scene, progress=progress)
        hits = s.trace(rays, any_hit, progress=progress)
        return hits, {**s.last_trace, **s.scene_figures()}


def render(scene, size=(100, 100), *, camera=None, progress=None, **open_kw):
    """Open a device, render ``scene``, close.

    Parameters
    ----------
    scene : Scene, scene name/file or mesh-like
        A scene with lights and materials is rendered with its effects, a mesh normal-shaded
        (see :meth:`Session.render`).
    size : (width, height)
    camera : see :meth:`Session.render`
    progress : see :meth:`Session.trace`
    **open_kw
        ``port``, ``board``, ``precision``, ``intersector``, ``timeout``, ``baud``,
        ``golden``, ``device_options``, ``simulator_options`` of :func:`open`.

    Returns
    -------
    img : (height, width, 3) uint8
    stats : dict (see :meth:`Session.render`)
    """
    size = _check_size(size)
    effect = _effect_scene(scene)
    target = effect if effect is not None else as_mesh(scene)   # errors before a device opens
    with open(**_open_kw(open_kw)) as s:
        return s.render(target, size, camera=camera, progress=progress)


# ------------------------------------------------------------------------------ tracers


class GoldenTracer(SessionTracer):
    """The bit-exact golden model of the device (no board, no link): the device's results and
    its per-ray node and triangle counts, without cycles."""

    def __init__(self, mesh, precision: str | cfg.Precision = "fp32"):
        prec = cfg.precision(precision) if isinstance(precision, str) else precision
        super().__init__(open(golden=True, precision=prec.device_name), mesh,
                         progress=False)
