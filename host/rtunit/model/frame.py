"""Bit-exact golden model of the frame unit: rays, shading and pixels made on the chip.

docs/frame.md is the contract: every floating-point operation, its operands and its order.
The shading is a set of *programs*, lists of three-address operations over a context's
registers, that the unit's micro-sequencer runs on the shared FP units; this module is an
interpreter of the same lists (:data:`PROGRAMS`), vectorized over all the pixels of a
sample, so the model is the program. Traversal is :func:`rtunit.model.golden.trace`, the
core's own, for the camera rays (closest hit) and the shadow rays (any hit).

Functions
---------
pcg(v) -> uint32
    The integer hash of the jitter (PCG-RXS-M-XS of one LCG step).
sample_hash(pixel, sample, seed) -> uint32
jitter(h, fmt) -> (jx, jy) bit patterns
raygen(camera, width, height, sample, seed, flags, fmt) -> (H*W, 3) direction bit patterns
render_frame(node_words, tri_words, req, camera, lights, materials, tri_mat, fmt, ...)
    A whole frame -> :class:`FrameResult` (codes (H, W, 3) uint8, counters).
rgb565(codes) -> uint16
line_pixels(codes, flags) -> list of bytes, one per row

Program syntax (:data:`PROGRAMS`): one operation per line, ``dst op a [b]``; ``{k}`` repeats a
line for x, y, z and ``{c}`` for r, g, b; ``#name`` is a constant; ``dot`` expands to
``add(add(mul(a_x, b_x), mul(a_y, b_y)), mul(a_z, b_z))``. FP-unit operations: ``add sub mul
div sqrt``; sequencer logic (no FP unit): ``mov neg abs lt sel max min ulp`` (``max``/``min``
NaN-safe with the running value first, ``sel c a b`` = ``c ? a : b``, ``ulp a`` =
``2^(exponent(a) + ulp_shift - man_w)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import protocol as P
from . import golden, srgb
from .softfloat import FP32, FloatFormat

U64 = np.uint64
_M32 = 0xFFFFFFFF

# ------------------------------------------------------------------------------ the hash


def pcg(v) -> np.ndarray:
    """PCG-RXS-M-XS of one LCG step of 32-bit ``v`` (Jarzynski and Olano, JCGT 2020).

    Parameters
    ----------
    v : integer array_like, any shape (taken mod 2^32)

    Returns
    -------
    uint32 array, same shape.
    """
    s = (np.asarray(v).astype(np.uint64) * U64(747796405) + U64(2891336453)) & U64(_M32)
    w = (((s >> ((s >> U64(28)) + U64(4))) ^ s) * U64(277803737)) & U64(_M32)
    return ((w >> U64(22)) ^ w).astype(np.uint32)


def sample_hash(pixel, sample, seed) -> np.ndarray:
    """``pcg(pixel + pcg(sample + pcg(seed)))`` (mod 2^32), broadcast; uint32."""
    inner = pcg((np.asarray(sample).astype(np.uint64) + pcg(seed).astype(np.uint64)) & U64(_M32))
    return pcg((np.asarray(pixel).astype(np.uint64) + inner.astype(np.uint64)) & U64(_M32))


def jitter_bits(fmt: FloatFormat) -> int:
    """J = min(16, man_w): hash bits per jitter coordinate (J + 1 significant bits, exact)."""
    return min(16, fmt.man_w)


def jitter(h, fmt: FloatFormat = FP32) -> tuple[np.ndarray, np.ndarray]:
    """The jitter in the pixel of hash values ``h``: ``(2 m + 1) 2^-(J+1)`` with ``m`` the top J
    bits of the high (x) and low (y) half, exact in ``fmt``.

    Returns
    -------
    jx, jy : uint64 bit patterns of ``fmt``, the shape of ``h``, in (0, 1)
    """
    h = np.asarray(h).astype(np.int64)
    J = jitter_bits(fmt)
    mx = (h >> 16) >> (16 - J)
    my = (h & 0xFFFF) >> (16 - J)
    return (_odd_fraction(2 * mx + 1, J + 1, fmt), _odd_fraction(2 * my + 1, J + 1, fmt))


def _odd_fraction(q: np.ndarray, bits: int, fmt: FloatFormat) -> np.ndarray:
    """The float ``q * 2^-bits`` for odd ``0 < q < 2^bits`` (a leading-one detector; exact)."""
    nb = np.floor(np.log2(q.astype(np.float64))).astype(np.int64) + 1   # q < 2^17: exact
    frac = (q << (fmt.man_w + 1 - nb)) & ((1 << fmt.man_w) - 1)
    e = fmt.bias + nb - 1 - bits
    return ((e << fmt.man_w) | frac).astype(U64)


def int_to_float(n, fmt: FloatFormat) -> np.ndarray:
    """Non-negative integers below ``2^(man_w+1)`` as exact floats of ``fmt`` (bit patterns)."""
    n = np.asarray(n, dtype=np.int64)
    if (n >= 1 << (fmt.man_w + 1)).any():
        raise ValueError(f"{int(n.max())} is not exact in {fmt}")
    return fmt.from_float(n.astype(np.float64))


# ------------------------------------------------------------------------------ programs

_HIT_COMMON = """
    dn dot d n
    front lt dn #0
    m{k} neg n{k}
    nf{k} sel front n{k} m{k}
    nn dot n n
    rn sqrt nn
    irn div #1 rn
    h{k} mul nf{k} irn
    ap{k} abs p{k}
    lo{k} max offlo ap{k}
    mg{k} min lo{k} offhi
    ep{k} ulp mg{k}
    w{k} mul h{k} ep{k}
    q{k} add p{k} w{k}
    kd{c} mul base{c} #inv_pi
    am{c} mul base{c} amb{c}
    L{c} add am{c} emis{c}
"""
_BARY = """
    a{k} mul u e1{k}
    b{k} add p0{k} a{k}
    c{k} mul v e2{k}
    p{k} add b{k} c{k}
"""
_LIGHT_DIST = """
    ll dot l l
    rl sqrt ll
    irl div #1 rl
    nl dot h l
    cs mul nl irl
    r2 mul irl irl
    g0 mul cs r2
"""
_LIGHT_TERM = """
    gi mul g lint
    tk{c} mul kd{c} gi
    t{c} mul tk{c} lcol{c}
    cast lt #0 g
"""

_PROGRAM_TEXT = {
    # per sample: the camera ray through the (jittered) point of the pixel
    "RAYGEN": """
        tx sub jx #half
        sx add fx tx
        ty sub jy #half
        sy add fy ty
        a{k} mul sx du{k}
        b{k} add c00{k} a{k}
        c{k} mul sy dv{k}
        d{k} add b{k} c{k}
    """,
    # a primary hit on a Moller-Trumbore record (p0 e1 e2 n) / a watertight one (p0 p1 p2 n)
    "HIT_MT": _BARY + _HIT_COMMON,
    "HIT_WT": """
        e1{k} sub p1{k} p0{k}
        e2{k} sub p2{k} p0{k}
    """ + _BARY + _HIT_COMMON,
    "MISS": """
        L{c} mov bg{c}
    """,
    # one light, in table order: the term t it adds if its shadow ray (cast) misses
    "LIGHT_POINT": """
        l{k} sub lpos{k} p{k}
    """ + _LIGHT_DIST + """
        g mov g0
    """ + _LIGHT_TERM,
    "LIGHT_SPOT": """
        l{k} sub lpos{k} p{k}
    """ + _LIGHT_DIST + """
        sd dot l ldir
        sc mul sd irl
        ca neg sc
        xa sub ca lcoso
        xb mul xa linvc
        xc max #0 xb
        x min xc #1
        xx mul x x
        x2 add x x
        x3 sub #3 x2
        sm mul xx x3
        g mul g0 sm
    """ + _LIGHT_TERM,
    "LIGHT_DIR": """
        l{k} neg ldir{k}
        ll dot l l
        rl sqrt ll
        irl div #1 rl
        nl dot h l
        g mul nl irl
    """ + _LIGHT_TERM,
    "SHADOW_LIT": """
        L{c} add L{c} t{c}
    """,
    "ACCUM": """
        acc{c} add acc{c} L{c}
    """,
    "FINISH": """
        av{c} mul acc{c} invspp
        yc{c} max #0 av{c}
        y{c} min yc{c} #1
    """,
}

FP_OPS = ("add", "sub", "mul", "div", "sqrt")
LOGIC_OPS = ("mov", "neg", "abs", "lt", "sel", "max", "min", "ulp")
_ARITY = {"add": 2, "sub": 2, "mul": 2, "div": 2, "sqrt": 1, "mov": 1, "neg": 1, "abs": 1,
          "lt": 2, "sel": 3, "max": 2, "min": 2, "ulp": 1}


def _expand(text: str) -> list[tuple]:
    """Program text -> operations ``(dst, op, *operands)``: ``{k}``/``{c}`` lines repeated
    per component, ``dot`` split into its five operations."""
    ops = []
    for line in text.strip().splitlines():
        words = line.split()
        if not words:
            continue
        rep = next((r for r in ("{k}", "{c}") if r in line), None)
        for ch in ({"{k}": "xyz", "{c}": "rgb"}[rep] if rep else " "):
            dst, op, *args = [w.replace(rep, ch) if rep else w for w in words]
            if op == "dot":
                a, b = args
                ops += [(f"{dst}_{k}", "mul", a + k, b + k) for k in "xyz"]
                ops += [(dst + "_s", "add", dst + "_x", dst + "_y"),
                        (dst, "add", dst + "_s", dst + "_z")]
            elif op in _ARITY and len(args) == _ARITY[op]:
                ops.append((dst, op, *args))
            else:
                raise ValueError(f"bad operation {line.strip()!r}")
    return ops


#: program name -> list of (dst, op, *operands), in issue order (docs/frame.md "Arithmetic")
PROGRAMS: dict[str, list[tuple]] = {name: _expand(text) for name, text in _PROGRAM_TEXT.items()}

#: the registers a HIT program reads a triangle record's words 0..11 into, per intersector
#: (Moller-Trumbore p0 e1 e2 n, watertight p0 p1 p2 n); rt_frame takes them from the
#: generated header (rtunit.model.shade: SH_REC_REGS_MT / _WT)
RECORD_REGS: dict[str, tuple] = {
    isect: tuple(v + k for v in ("p0", second, third, "n") for k in "xyz")
    for isect, second, third in (("mt", "e1", "e2"), ("watertight", "p1", "p2"))}
#: (register, material field) of the material words a HIT program reads, in the order the
#: frame unit loads them (SH_MAT_REGS / SH_MAT_WORDS)
MATERIAL_REGS: tuple = tuple((f"{f}{c}", f"{f}_{c}") for f in ("base", "emis") for c in "rgb")
#: the registers the frame unit reads a shadow ray from, q x y z then l x y z (SH_SRAY_REGS)
SHADOW_REGS: tuple = ("qx", "qy", "qz", "lx", "ly", "lz")


def op_counts(name: str) -> dict[str, int]:
    """How many operations of each kind program ``name`` issues."""
    out: dict[str, int] = {}
    for op in PROGRAMS[name]:
        out[op[1]] = out.get(op[1], 0) + 1
    return out


def constants(fmt: FloatFormat) -> dict[str, np.ndarray]:
    """The ``#name`` constants of the programs as bit patterns of ``fmt``."""
    return {"#0": U64(0), "#1": U64(fmt.one), "#half": fmt.from_float(0.5),
            "#3": fmt.from_float(3.0), "#inv_pi": fmt.from_float(1.0 / np.pi)}


def run(name: str, regs: dict, fmt: FloatFormat, ulp_shift: int = 8) -> dict:
    """Run program ``name`` on the lanes of ``regs`` (register -> (N,) array), in place.

    Operands are registers of ``regs`` (bit patterns, uint64; ``lt`` writes bool) or ``#``
    constants; every FP operation is one rounded op of ``fmt``.

    Returns
    -------
    ``regs`` with the program's destinations written.
    """
    c = constants(fmt)
    sign = U64(1 << (fmt.width - 1))
    for dst, op, *args in PROGRAMS[name]:
        a = [c[x] if x[0] == "#" else regs[x] for x in args]
        if op in ("add", "sub", "mul", "div"):
            r = getattr(fmt, op)(a[0], a[1])
        elif op == "sqrt":
            r = fmt.sqrt(a[0])
        elif op == "mov":
            r = a[0]
        elif op == "neg":
            r = np.asarray(a[0], dtype=U64) ^ sign
        elif op == "abs":
            r = np.asarray(a[0], dtype=U64) & ~sign
        elif op == "lt":
            r = fmt.lt(a[0], a[1])
        elif op == "sel":
            r = np.where(a[0], a[1], a[2]).astype(U64)
        elif op == "max":                   # running value first: (b > a) ? b : a
            r = np.where(fmt.lt(a[0], a[1]), a[1], a[0]).astype(U64)
        elif op == "min":                   # (b < a) ? b : a
            r = np.where(fmt.lt(a[1], a[0]), a[1], a[0]).astype(U64)
        elif op == "ulp":
            e = (np.asarray(a[0]).astype(np.int64) >> fmt.man_w) & ((1 << fmt.exp_w) - 1)
            f = e + ulp_shift - fmt.man_w
            r = np.where(e == 0, 0, np.clip(f, 0, (1 << fmt.exp_w) - 1) << fmt.man_w).astype(U64)
        else:  # pragma: no cover - _expand checked it
            raise AssertionError(op)
        regs[dst] = r
    return regs


# ------------------------------------------------------------------------------ frames


def _f(rec, name) -> U64:
    return U64(int(np.asarray(rec[name]).reshape(-1)[0]))


def raygen(camera, width: int, height: int, sample: int, seed: int, flags: int,
           fmt: FloatFormat = FP32) -> np.ndarray:
    """The camera ray directions of one sample of every pixel (RAYGEN).

    Parameters
    ----------
    camera : CAMERA_DTYPE record (device-format bit patterns)
    width, height, sample, seed, flags : int
        As in FRAME (``flags`` & JITTER: jittered, else pixel centres).
    fmt : FloatFormat

    Returns
    -------
    (height * width, 3) uint64 bit patterns, row-major from the top-left pixel.
    """
    return _raygen(camera, width, np.arange(width * height, dtype=np.int64), sample, seed,
                   flags, fmt)


def _raygen(camera, width: int, pix: np.ndarray, sample, seed: int, flags: int,
            fmt: FloatFormat) -> np.ndarray:
    """RAYGEN on lanes (pixel ``pix``, sample ``sample``): (N, 3) direction bit patterns."""
    if flags & P.FRAME_FLAGS["JITTER"]:
        jx, jy = jitter(sample_hash(pix, sample, seed), fmt)
    else:
        jx = jy = np.full(len(pix), fmt.from_float(0.5), dtype=U64)
    regs = {"fx": int_to_float(pix % width, fmt), "fy": int_to_float(pix // width, fmt),
            "jx": jx, "jy": jy}
    for vec in ("c00", "du", "dv"):
        for k in "xyz":
            regs[vec + k] = _f(camera, f"{vec}_{k}")
    run("RAYGEN", regs, fmt)
    return np.stack([regs["dx"], regs["dy"], regs["dz"]], axis=1)


def _rays(o, d, tmin, tmax, any_hit: bool, ids) -> np.ndarray:
    r = np.zeros(len(d), P.RAY_DTYPE)
    for k, name in enumerate("xyz"):
        r["o" + name] = np.broadcast_to(o[..., k] if np.ndim(o) > 1 else o[k], len(d))
        r["d" + name] = d[:, k]
    r["tmin"], r["tmax"] = tmin, tmax
    r["id"] = ids
    r["flags"] = P.RAY_ANY_HIT if any_hit else 0
    return r


@dataclass
class FrameResult:
    """A frame as the unit renders it.

    Attributes
    ----------
    codes : (H, W, 3) uint8 sRGB codes
    linear : (H, W, 3) uint64 bit patterns of the clamped averages (FINISH's ``y``)
    stats : dict: ``primary_rays``, ``shadow_rays``, ``pixels_out``, ``node_visits``,
        ``tri_tests`` (the FSTATS counters the model knows, and the traversal's)
    """

    codes: np.ndarray
    linear: np.ndarray
    stats: dict = field(default_factory=dict)


def record_index(tri_words: np.ndarray, prim: np.ndarray) -> np.ndarray:
    """The triangle record of each ``prim`` (its stored face index; records are a
    permutation of the faces): what rt_core hands the frame unit beside the hit."""
    tw = np.asarray(tri_words).reshape(-1, P.TRI_WORDS)
    inv = np.full(int(tw[:, -1].max()) + 1 if len(tw) else 0, -1, dtype=np.int64)
    inv[tw[:, -1].astype(np.int64)] = np.arange(len(tw))
    return inv[np.asarray(prim, dtype=np.int64)]


def render_frame(node_words, tri_words, req, camera, lights, materials, tri_mat,
                 fmt: FloatFormat = FP32, intersector: str = "mt", stack_depth: int = 32,
                 quantized: bool = False) -> FrameResult:
    """Render one FRAME exactly as the frame unit does.

    Parameters
    ----------
    node_words, tri_words : uint32 arrays
        The scene memories (record layout; :func:`rtunit.model.bvh.scene_words`).
    req : FRAME_REQ_DTYPE record
        Size, spp, flags, seed, counts, ambient, background, offset range.
    camera : CAMERA_DTYPE record
    lights : (n_lights,) LIGHT_DTYPE
    materials : (n_materials,) MATERIAL_DTYPE
    tri_mat : (n_tris,) uint8
        Material index per triangle record (MEM_TMAT); an index >= n_materials reads
        material 0.
    fmt, intersector, stack_depth, quantized
        The core's configuration (as for :func:`rtunit.model.golden.trace`).

    Returns
    -------
    FrameResult
    """
    req = np.asarray(req).reshape(-1)[0]
    W, H, spp = int(req["width"]), int(req["height"]), int(req["spp"])
    caps = P.FRAME_CAPS
    nl, nm = int(req["n_lights"]), int(req["n_materials"])
    if not (1 <= W <= caps["max_width"] and 1 <= H <= caps["max_height"]
            and 1 <= spp <= caps["max_spp"] and nl <= caps["max_lights"]
            and 1 <= nm <= caps["max_materials"]):
        raise ValueError(f"FRAME {W}x{H} spp {spp}, {nl} lights, {nm} materials exceeds "
                         f"[frame_caps] (the device answers OUT_OF_RANGE)")
    lights = np.asarray(lights).reshape(-1)[:nl]
    materials = np.asarray(materials).reshape(-1)[:nm]
    tw = np.asarray(tri_words, dtype=np.uint32).reshape(-1, P.TRI_WORDS)
    tri_mat = np.asarray(tri_mat, dtype=np.int64).reshape(-1)
    hit_prog = {"mt": "HIT_MT", "watertight": "HIT_WT"}[intersector]
    light_prog = {P.LIGHT_KIND["point"]: "LIGHT_POINT", P.LIGHT_KIND["spot"]: "LIGHT_SPOT",
                  P.LIGHT_KIND["directional"]: "LIGHT_DIR"}
    ulp_shift = int(req["ulp_shift"])
    n = W * H
    eye = np.array([_f(camera, f"eye_{k}") for k in "xyz"], dtype=U64)
    frame_regs = {f"amb{c}": U64(int(req[f"ambient_{c}"])) for c in "rgb"}
    frame_regs.update({f"bg{c}": U64(int(req[f"bg_{c}"])) for c in "rgb"})
    frame_regs.update(offlo=U64(int(req["off_lo"])), offhi=U64(int(req["off_hi"])))
    acc = {f"acc{c}": np.zeros(n, dtype=U64) for c in "rgb"}
    stats = dict.fromkeys(("primary_rays", "shadow_rays", "node_visits", "tri_tests"), 0)
    zero, inf = U64(0), U64(fmt.pos_inf)
    trace = lambda rays: golden.trace(node_words, tri_words, rays, fmt,  # noqa: E731
                                      stack_depth=stack_depth, intersector=intersector,
                                      quantized=quantized)
    # Every sample of every pixel is an independent lane up to the accumulation (a context
    # runs its pixel's samples one after another, docs/frame.md), so the model traces and
    # shades all of them at once and then adds them up in sample order.
    lanes = spp * n
    pix = np.arange(lanes, dtype=np.int64) % n
    d = _raygen(camera, W, pix, np.arange(lanes, dtype=np.int64) // n, int(req["seed"]),
                int(req["flags"]), fmt)
    hits = trace(_rays(eye, d, zero, inf, False, np.arange(lanes)))
    stats["primary_rays"] += lanes
    stats["node_visits"] += int(hits["nodes"].sum())
    stats["tri_tests"] += int(hits["tris"].sum())
    hit = (hits["flags"] & P.HIT_FLAG) != 0
    L = {f"L{c}": np.zeros(lanes, dtype=U64) for c in "rgb"}
    miss = dict(frame_regs)
    run("MISS", miss, fmt)
    for c in "rgb":
        L[f"L{c}"][~hit] = miss[f"L{c}"]
    idx = np.flatnonzero(hit)
    if len(idx):
        regs = _hit_regs(tw, tri_mat, materials, hits, idx, d, intersector, frame_regs)
        run(hit_prog, regs, fmt, ulp_shift)
        for li in lights:
            kind = int(li["kind"])
            if kind not in light_prog:
                raise ValueError(f"light kind {kind} has no program yet (docs/frame.md)")
            for k in "xyz":
                regs[f"lpos{k}"] = U64(int(li[f"pos_{k}"]))
                regs[f"ldir{k}"] = U64(int(li[f"dir_{k}"]))
            for c in "rgb":
                regs[f"lcol{c}"] = U64(int(li[f"col_{c}"]))
            regs["lint"] = U64(int(li["intensity"]))
            regs["lcoso"], regs["linvc"] = U64(int(li["cos_outer"])), U64(int(li["inv_cone"]))
            run(light_prog[kind], regs, fmt, ulp_shift)
            cast = np.flatnonzero(regs["cast"])
            if not len(cast):
                continue
            q = _vec3(regs, "q", len(idx))[cast]
            lv = _vec3(regs, "l", len(idx))[cast]      # a directional light's is constant
            tmax = inf if kind == P.LIGHT_KIND["directional"] else U64(fmt.one)
            sh = trace(_rays(q, lv, zero, tmax, True, cast))
            stats["shadow_rays"] += len(cast)
            stats["node_visits"] += int(sh["nodes"].sum())
            stats["tri_tests"] += int(sh["tris"].sum())
            lit = cast[(sh["flags"] & P.HIT_FLAG) == 0]
            sub = {name: regs[name][lit] for c in "rgb" for name in (f"L{c}", f"t{c}")}
            run("SHADOW_LIT", sub, fmt)
            for c in "rgb":
                regs[f"L{c}"][lit] = sub[f"L{c}"]
        for c in "rgb":
            L[f"L{c}"][idx] = regs[f"L{c}"]
    for s in range(spp):
        acc.update({name: v[s * n:(s + 1) * n] for name, v in L.items()})
        run("ACCUM", acc, fmt)
    fin = dict(acc, invspp=fmt.div(fmt.one, int_to_float(spp, fmt)))
    run("FINISH", fin, fmt)
    y = np.stack([fin["yr"], fin["yg"], fin["yb"]], axis=1).reshape(H, W, 3)
    stats["pixels_out"] = n
    return FrameResult(srgb.lookup(y, fmt), y, stats)


def _vec3(regs: dict, name: str, n: int) -> np.ndarray:
    """(n, 3) uint64 of registers ``name`` x, y, z (a constant broadcast to every lane)."""
    return np.stack([np.broadcast_to(regs[name + k], (n,)) for k in "xyz"], axis=1)


def _hit_regs(tw, tri_mat, materials, hits, idx, d, intersector, frame_regs) -> dict:
    """The registers a HIT program starts from: ray, barycentrics, record, material."""
    rec = record_index(tw, hits["prim"][idx])
    words = tw[rec].astype(U64)
    regs = dict(frame_regs)
    regs["u"], regs["v"] = hits["u"][idx].astype(U64), hits["v"][idx].astype(U64)
    for j, k in enumerate("xyz"):
        regs["d" + k] = d[idx, j]
    for j, name in enumerate(RECORD_REGS[intersector]):
        regs[name] = words[:, j]
    m = tri_mat[rec]
    m = np.where(m < len(materials), m, 0)
    for name, fld in MATERIAL_REGS:
        regs[name] = materials[fld][m].astype(U64)
    return regs


# ------------------------------------------------------------------------------ pixels


def rgb565(codes) -> np.ndarray:
    """(..., 3) uint8 codes -> (...) uint16 ``(r >> 3) << 11 | (g >> 2) << 5 | b >> 3``."""
    c = np.asarray(codes).astype(np.uint16)
    return ((c[..., 0] >> 3) << 11) | ((c[..., 1] >> 2) << 5) | (c[..., 2] >> 3)


def line_pixels(codes, flags: int = 0) -> list[bytes]:
    """The pixel bytes of every row's LINE frames (RGB888, or RGB565 little-endian with the
    RGB565 flag), one ``bytes`` per row, before splitting at the payload size."""
    codes = np.asarray(codes, dtype=np.uint8)
    if flags & P.FRAME_FLAGS["RGB565"]:
        return [rgb565(row).astype("<u2").tobytes() for row in codes]
    return [row.tobytes() for row in codes]
