"""Rigid bodies as implicit surfaces: signed distance, penalty contact, Coulomb friction.

Fixed rigid bodies (floors, walls, the cutting tool; project key ``rigidSurfaces``) act on the
free solid particles through the signed distance ``phi(x)`` of their CSG shape
(``chipsim.geometry.shapes``) instead of through their particles (seed 7.5.2: tool particles
snag and lose energy). The body moves rigidly with the prescribed velocity of its (fixed)
particles, ``x_body(t) = x_body(0) + offset(t)``, ``offset += v_body dt`` in every drift
(``state.rigid["offset"]``, saved with the state).

Signed distance, compiled
    ``compile_shape(shape, d)`` turns a CSG tree into flat arrays: primitives (box, sphere,
    cylinder, half space, wedge with an edge radius), each with the affine map from world to its
    own frame (``q = A p + b``, translations, rotations and scalings folded in) and a distance
    factor, and a postfix program over them (``min`` for a union, ``max`` for an intersection,
    ``max(a, -b)`` for a difference, ``max(s, -s - t)`` for a shell). One numba routine
    evaluates value and gradient of a point with a small stack. The values are exactly those of
    ``Shape.sdf`` (exact for primitives and rigid transforms, the usual bounds for set
    operations), and every compiled distance is 1-Lipschitz. ``Ripple`` is not supported.

Candidates (Verlet-style)
    Only particles near a body are evaluated: the list of (particle, body) pairs with
    ``phi < r_i + skin`` (skin = one sample distance) within the body's bounding box grown by
    ``r_max + skin`` is rebuilt when the largest displacement of a free solid particle plus the
    largest displacement of a body since the last build exceeds the skin; as ``phi`` and the
    distance to a box are 1-Lipschitz, no contact can start unseen (a particle touches where
    ``phi < r_i`` inside the box grown by ``r_i``), and the forces do not depend on when the
    lists were built. The build checks the box before evaluating the program.

Contact law (particle ``i`` of radius ``r_i``, mass ``m_i``, Young's modulus ``E_i``)
    The surface of a body resting on the rigid surface sits ``r_i`` from the particle centres,
    so a particle touches when ``phi_i = phi(x_i) < r_i``:

        delta = r_i - phi_i,   n = grad phi / |grad phi|                       [m], [-]
        k_i = contactStiffness * E_i * s_i^(d-2),   s_i = 2 r_i                [N/m]
        f_n = max(k_i delta - c_i (v_rel . n), 0),   c_i = 2 contactDamping sqrt(k_i m_i)
        f_stick = -m_i (v_t / dt + a_t),   v_t = v_rel - (v_rel . n) n,  a_t = a_i - (a_i . n) n
        f_max = min(mu f_n, k_i s_i^(d-1))     (Coulomb, limited by the shear flow stress)
        f_t = f_stick                          if |f_stick| <= f_max    (stick)
        f_t = f_max f_stick / |f_stick|        otherwise                (slip)
        f_i = f_n n + f_t,     v_rel = v_i - v_body                             [N]

    (2D plane strain: forces and stiffnesses per unit depth.) Stiffness: a layer of particles
    pressed by ``delta`` into the surface carries the stress ``k delta / s^(d-1) =
    contactStiffness E delta / s``, the stress of the material compressed by ``delta`` over one
    spacing, the same choice as the particle contact (``chipsim.solvers.sph.contact``). The
    contact is a mass-spring oscillator of angular frequency ``sqrt(k/m)``; leapfrog is stable
    for ``sqrt(k/m) dt < 2`` (with the damping ratio <= 1: ``< 2 (sqrt(1 + zeta^2) - zeta)``,
    at least 0.83), and ``stable_dt`` returns ``C sqrt(m_min / k_max)`` (``C`` the
    courantNumber, at most 1) over all free solid particles, which the SPH time step takes into
    its minimum: whatever contactStiffness, the contact can shorten the step but cannot make a
    run explode. (A stiffness from ``m / dt^2`` would be circular with the automatic step.)
    ``k`` does not depend on the rigid material: the body is rigid, the particle's own
    material sets the spring. Coulomb friction (``mu`` from ``dryFrictionTable``, material1 =
    the solid, material2 = the rigid body; default ``dryFriction``) with a stick-slip
    treatment on the predicted relative velocity: ``a_i`` holds every other force on the
    particle in this step (gravity, the SPH stresses, particle contact), so the leapfrog's next
    half-step velocity is ``v_t + dt (a_t + f_t / m_i)``. ``f_stick`` is the friction that makes
    it zero (the particle moves on with the body); when that needs more than ``mu f_n`` the
    particle slides and the friction is ``mu f_n`` against the predicted sliding. So the
    friction is ``mu f_n`` whenever the particle slides, however hard its neighbours push it
    (the earlier cap ``m_i |v_t| / dt`` on the current velocity alone held the friction far
    below ``mu f_n`` in cutting, where the chip pushes the contact particles along the rake
    face at GPa pressures), and it sticks with static friction up to ``mu f_n``. Without a
    step (``dt <= 0``: the energy evaluation) the friction is the kinetic ``mu f_n`` against
    ``v_t``. Shear limit (Zorev 1963's sticking-sliding law as FE cutting codes use it,
    ``tau = min(mu p, k)``): the friction stress ``f_t / s^(d-1)`` never exceeds the shear flow
    stress ``k_i = sigma_y / sqrt(3)`` of the particle's material at its plastic strain, strain
    rate and temperature (``shear_limit``, set by the updated-Lagrangian solid with
    ``frictionShearLimit``, off by default): where ``mu p > k`` the chip shears within itself,
    not along the tool, and a layer softened by its heat cannot carry ``mu p`` (under Coulomb
    alone a stagnant particle at the cutting edge of the AISI 1045 case reached 1,716 K, near
    the melting point of 1,733 K, its von Mises stress down to 141 MPa). With the rigid,
    adiabatic tool the limit runs away: all frictional heat stays in the one layer of contact
    particles, which softens, slides at its falling ``k`` and heats further (the same case:
    thrust 104-113 instead of 184-202 N/mm over 0.2-0.3 mm of cut); it wants a tool that takes
    heat. Frictional heating: the
    friction's dissipation over the step, ``q_i = -dt f_t . (v_t + v_t') / 2`` [J] (its power at the leapfrog's full step, ``v_t'``
    the predicted sliding velocity; zero for a sticking particle), goes into the particle's
    internal energy and temperature (``frictional_heat``; the updated-Lagrangian solid adds
    ``q_i / m_i`` and ``q_i / (m_i c_p)``). The rigid tool takes no heat (an adiabatic tool,
    as in a tool without a thermal model, e.g. mfree_iwf's GPU cutting code with its
    frictional heat generation): all of it goes into the chip, so kinetic plus internal energy
    plus the work of the driven bodies is conserved with friction too.

Reaction on the body
    Each body receives ``F_b = -sum_i f_i`` (Newton's third law, exact: the same ``f_i`` is
    added to the particle as ``f_i / m_i``) and the moment ``M_b = sum_i (p_i - x_ref) x
    (-f_i)`` about its reference point ``x_ref`` (the centre of its bounds, moving with it;
    where the bounds are infinite, the centre of its particles), with ``p_i = x_i - phi_i n``
    the contact point on the surface. Stored per step in ``state.rigid``: ``force`` (nb, 3)
    [N], ``moment`` (nb, 3) [N m] (2D: per unit depth, only ``Mz``), ``offset`` (nb, 3) [m],
    ``reference`` (nb, 3) [m], ``body`` (nb,) (state body index) and ``tool_force`` (3,) [N]
    for the body with role "tool". The stored contact energy is ``sum_i k_i delta_i^2 / 2``.
    ``work`` (nb,) [J] is the work each body did on the particles since t = 0,
    ``W_b = sum_steps -dt F_b . v_b`` (a driven tool feeds energy in; the energy balance of
    the solver subtracts it, so a cut is not taken for a blow-up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from chipsim.errors import ProjectError
from chipsim.geometry import shapes as G
from chipsim.solvers.sph.parallel import twin

# program op codes
OP_PRIM, OP_MIN, OP_MAX, OP_NEG, OP_SHELL = 0, 1, 2, 3, 4
# primitive codes
P_BOX, P_SPHERE, P_CYLINDER, P_HALFSPACE, P_WEDGE = 0, 1, 2, 3, 4
NPAR = 8
_NCHUNK = 64
#: the candidate skin in sample distances of the finest free solid material
SKIN = 1.0

PRIMITIVE_NAMES = {P_BOX: "box", P_SPHERE: "sphere", P_CYLINDER: "cylinder",
                   P_HALFSPACE: "halfSpace", P_WEDGE: "wedge"}


# ----------------------------------------------------------------------------------------------
# compiling a CSG tree
# ----------------------------------------------------------------------------------------------

@dataclass
class CompiledSDF:
    """A CSG tree as flat arrays (see the module docstring).

    ``code, arg: (nops,) int64``, ``fval: (nops,) float64`` (the shell thickness); primitives
    ``ptype: (np,) int64``, ``pA: (np, 3, 3)``, ``pb: (np, 3)`` (world -> primitive frame,
    ``q = A p + b``; the leading d x d / d part is used), ``pmul: (np,)`` distance factor,
    ``ppar: (np, NPAR)`` parameters; ``depth`` the stack depth the program needs.
    """

    dim: int
    code: np.ndarray
    arg: np.ndarray
    fval: np.ndarray
    ptype: np.ndarray
    pA: np.ndarray
    pb: np.ndarray
    pmul: np.ndarray
    ppar: np.ndarray
    depth: int

    def evaluate(self, p) -> tuple[np.ndarray, np.ndarray]:
        """``(phi, grad)``: signed distance ``(n,)`` [m] and its gradient ``(n, d)`` of points
        ``p: (n, d)`` [m] in the frame the shape was built in."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(p, np.float64)))
        if p.shape[1] != self.dim:
            raise ValueError(f"points must be (n, {self.dim}), got {p.shape}")
        phi = np.empty(p.shape[0])
        grad = np.empty((p.shape[0], self.dim))
        stack = np.empty((self.depth, 4))
        _evaluate_points(p, self.code, self.arg, self.fval, self.ptype, self.pA, self.pb,
                         self.pmul, self.ppar, 0, self.code.shape[0], stack, phi, grad)
        return phi, grad


class _Compiler:
    def __init__(self, d: int):
        self.d = d
        self.code: list[int] = []
        self.arg: list[int] = []
        self.fval: list[float] = []
        self.prims: list[tuple] = []
        self.depth = 0
        self.max_depth = 0

    def _push(self, code, arg=0, fval=0.0, delta=0):
        self.code.append(code)
        self.arg.append(arg)
        self.fval.append(fval)
        self.depth += delta
        self.max_depth = max(self.max_depth, self.depth)

    def prim(self, ptype, A, b, mul, par):
        A3 = np.zeros((3, 3))
        A3[:self.d, :self.d] = A
        b3 = np.zeros(3)
        b3[:self.d] = b
        p = np.zeros(NPAR)
        p[:len(par)] = par
        self.prims.append((ptype, A3, b3, float(mul), p))
        self._push(OP_PRIM, len(self.prims) - 1, delta=1)

    def emit(self, s, A, b, mul):
        d = self.d
        if isinstance(s, G.Box):
            self.prim(P_BOX, A, b - s.center[:d], mul, 0.5 * s.size[:d])
        elif isinstance(s, G.Sphere):
            self.prim(P_SPHERE, A, b - s.center[:d], mul, [s.radius])
        elif isinstance(s, G.Cylinder):
            bb = b - s.center[:d]
            if d == 2:
                if s._a == 2:
                    self.prim(P_SPHERE, A, bb, mul, [s.radius])
                else:
                    self.prim(P_BOX, A, bb, mul, s._half(2))
            else:
                self.prim(P_CYLINDER, A, bb, mul, [float(s._a), s.radius, 0.5 * s.height])
        elif isinstance(s, G.HalfSpace):
            n = s._n(d)
            self.prim(P_HALFSPACE, A, b - s.point[:d], mul, list(n))
        elif isinstance(s, G.Wedge):
            bb = b.copy()
            bb[:2] -= s._apex2
            self.prim(P_WEDGE, A, bb, mul, [s._r1[0], s._r1[1], s._r2[0], s._r2[1],
                                            s.edge_radius])
        elif isinstance(s, G.Union):
            self._fold(s.shapes, A, b, mul, OP_MIN)
        elif isinstance(s, G.Intersection):
            self._fold(s.shapes, A, b, mul, OP_MAX)
        elif isinstance(s, G.Difference):
            self.emit(s.shapes[0], A, b, mul)
            for c in s.shapes[1:]:
                self.emit(c, A, b, mul)
                self._push(OP_NEG)
                self._push(OP_MAX, delta=-1)
        elif isinstance(s, G.Translate):
            self.emit(s.shape, A, b - s.offset[:d], mul)
        elif isinstance(s, G.Rotate):
            M = s._m(d)
            c = s._c(d)
            # q' = M^T (q - c) + c with q = A p + b
            self.emit(s.shape, M.T @ A, M.T @ (b - c) + c, mul)
        elif isinstance(s, G.Scale):
            f = s._f(d)
            c = s._c(d)
            self.emit(s.shape, A / f[:, None], (b - c) / f + c, mul * float(f.min()))
        elif isinstance(s, G.Shell):
            self.emit(s.shape, A, b, mul)
            self._push(OP_SHELL, fval=mul * s.thickness)
        else:
            raise ValueError(f"{type(s).__name__} cannot be a rigid surface (supported: box, "
                             "sphere, cylinder, halfSpace, wedge, union, intersection, "
                             "difference, translate, rotate, scale, shell)")

    def _fold(self, shapes, A, b, mul, op):
        self.emit(shapes[0], A, b, mul)
        for c in shapes[1:]:
            self.emit(c, A, b, mul)
            self._push(op, delta=-1)


def compile_shape(shape, d: int) -> CompiledSDF:
    """The ``CompiledSDF`` of ``shape`` evaluated on ``d``-dimensional points (2D: the x-y
    cross-section, as ``Shape.sdf``). Raises ``ValueError`` for an unsupported node."""
    shape._require(d)
    c = _Compiler(d)
    c.emit(shape, np.eye(d), np.zeros(d), 1.0)
    prims = c.prims
    return CompiledSDF(
        dim=d, code=np.array(c.code, np.int64), arg=np.array(c.arg, np.int64),
        fval=np.array(c.fval, np.float64),
        ptype=np.array([p[0] for p in prims], np.int64),
        pA=np.ascontiguousarray(np.array([p[1] for p in prims]).reshape(-1, 3, 3)),
        pb=np.ascontiguousarray(np.array([p[2] for p in prims]).reshape(-1, 3)),
        pmul=np.array([p[3] for p in prims], np.float64),
        ppar=np.ascontiguousarray(np.array([p[4] for p in prims]).reshape(-1, NPAR)),
        depth=max(c.max_depth, 1))


def concatenate(programs: list[CompiledSDF]):
    """One set of arrays for several bodies: body ``k``'s program is ops
    ``start[k]:start[k + 1]`` (primitive indices shifted)."""
    code, arg = [], []
    # the arrays of every program, concatenated as they are
    same = {k: [getattr(p, k) for p in programs]
            for k in ("fval", "ptype", "pA", "pb", "pmul", "ppar")}
    start = [0]
    nprim = 0
    for p in programs:
        code.append(p.code)
        arg.append(np.where(p.code == OP_PRIM, p.arg + nprim, p.arg))
        nprim += p.ptype.shape[0]
        start.append(start[-1] + p.code.shape[0])
    fval, ptype, pA, pb, pmul, ppar = same.values()
    cat = np.concatenate
    return (np.array(start, np.int64), cat(code).astype(np.int64), cat(arg).astype(np.int64),
            cat(fval), cat(ptype).astype(np.int64), np.ascontiguousarray(cat(pA)),
            np.ascontiguousarray(cat(pb)), cat(pmul), np.ascontiguousarray(cat(ppar)),
            max(p.depth for p in programs))


# ----------------------------------------------------------------------------------------------
# compiled evaluation
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def _box(q0, q1, q2, d, par, j):
    """Exact sdf and gradient of an origin-centred box of half extents ``par[j, 0:d]``."""
    s0 = 1.0 if q0 >= 0.0 else -1.0
    s1 = 1.0 if q1 >= 0.0 else -1.0
    s2 = 1.0 if q2 >= 0.0 else -1.0
    e0 = abs(q0) - par[j, 0]
    e1 = abs(q1) - par[j, 1]
    e2 = abs(q2) - par[j, 2] if d == 3 else -np.inf
    o0 = max(e0, 0.0)
    o1 = max(e1, 0.0)
    o2 = max(e2, 0.0)
    L = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
    if L > 0.0:
        return L, s0 * o0 / L, s1 * o1 / L, s2 * o2 / L
    if e0 >= e1 and e0 >= e2:
        return e0, s0, 0.0, 0.0
    if e1 >= e2:
        return e1, 0.0, s1, 0.0
    return e2, 0.0, 0.0, s2


@njit(cache=True, inline="always")
def _sphere(q0, q1, q2, d, par, j):
    L = math.sqrt(q0 * q0 + q1 * q1 + (q2 * q2 if d == 3 else 0.0))
    if L == 0.0:
        return -par[j, 0], 0.0, 1.0, 0.0
    return L - par[j, 0], q0 / L, q1 / L, (q2 / L if d == 3 else 0.0)


@njit(cache=True, inline="always")
def _cylinder(q0, q1, q2, par, j):
    """3D cylinder: axis ``int(par[j, 0])``, radius ``par[j, 1]``, half height ``par[j, 2]``."""
    a = int(par[j, 0])
    if a == 0:
        u, w, z = q1, q2, q0
    elif a == 1:
        u, w, z = q0, q2, q1
    else:
        u, w, z = q0, q1, q2
    rho = math.sqrt(u * u + w * w)
    ur, wr = (u / rho, w / rho) if rho > 0.0 else (1.0, 0.0)
    sz = 1.0 if z >= 0.0 else -1.0
    dr = rho - par[j, 1]
    da = abs(z) - par[j, 2]
    o0 = max(dr, 0.0)
    o1 = max(da, 0.0)
    L = math.sqrt(o0 * o0 + o1 * o1)
    if L > 0.0:
        v, gr, ga = L, o0 / L, sz * o1 / L
    elif dr >= da:
        v, gr, ga = dr, 1.0, 0.0
    else:
        v, gr, ga = da, 0.0, sz
    gu, gw = gr * ur, gr * wr
    if a == 0:
        return v, ga, gu, gw
    if a == 1:
        return v, gu, ga, gw
    return v, gu, gw, ga


@njit(cache=True, inline="always")
def _wedge(q0, q1, par, j):
    """Sector from ``apex'`` (the frame origin) between the rays ``r1 = par[j, 0:2]`` and
    ``r2 = par[j, 2:4]`` (counter-clockwise), minus the edge radius ``par[j, 4]``."""
    r1x, r1y, r2x, r2y = par[j, 0], par[j, 1], par[j, 2], par[j, 3]
    inside = (r1x * q1 - r1y * q0 >= 0.0) and (q0 * r2y - q1 * r2x >= 0.0)
    t1 = max(q0 * r1x + q1 * r1y, 0.0)
    a0, a1 = q0 - t1 * r1x, q1 - t1 * r1y
    t2 = max(q0 * r2x + q1 * r2y, 0.0)
    b0, b1 = q0 - t2 * r2x, q1 - t2 * r2y
    d1 = math.sqrt(a0 * a0 + a1 * a1)
    d2 = math.sqrt(b0 * b0 + b1 * b1)
    if d1 <= d2:
        dist, g0, g1 = d1, a0, a1
        n0, n1 = r1y, -r1x                 # outward normal of face 1
    else:
        dist, g0, g1 = d2, b0, b1
        n0, n1 = -r2y, r2x                 # outward normal of face 2
    if dist > 0.0:
        g0 /= dist
        g1 /= dist
        if inside:
            g0, g1 = -g0, -g1
    else:
        g0, g1 = n0, n1
    return (-dist if inside else dist) - par[j, 4], g0, g1


@njit(cache=True, inline="always")
def _primitive(t, q0, q1, q2, d, par, j):
    if t == P_BOX:
        return _box(q0, q1, q2, d, par, j)
    if t == P_SPHERE:
        return _sphere(q0, q1, q2, d, par, j)
    if t == P_CYLINDER:
        return _cylinder(q0, q1, q2, par, j)
    if t == P_HALFSPACE:
        return (q0 * par[j, 0] + q1 * par[j, 1] + (q2 * par[j, 2] if d == 3 else 0.0),
                par[j, 0], par[j, 1], par[j, 2] if d == 3 else 0.0)
    v, g0, g1 = _wedge(q0, q1, par, j)
    return v, g0, g1, 0.0


@njit(cache=True, inline="always")
def sdf_grad(p0, p1, p2, d, code, arg, fval, ptype, pA, pb, pmul, ppar, lo, hi, stack):
    """Value and world gradient ``(phi, g0, g1, g2)`` of ops ``lo:hi`` at point ``p``
    (``p2`` ignored in 2D); ``stack: (depth, 4)`` work array."""
    top = 0
    for k in range(lo, hi):
        c = code[k]
        if c == OP_PRIM:
            j = arg[k]
            # (indexing the arrays directly: views would cost reference counting per point)
            if d == 3:
                q0 = pA[j, 0, 0] * p0 + pA[j, 0, 1] * p1 + pA[j, 0, 2] * p2 + pb[j, 0]
                q1 = pA[j, 1, 0] * p0 + pA[j, 1, 1] * p1 + pA[j, 1, 2] * p2 + pb[j, 1]
                q2 = pA[j, 2, 0] * p0 + pA[j, 2, 1] * p1 + pA[j, 2, 2] * p2 + pb[j, 2]
            else:
                q0 = pA[j, 0, 0] * p0 + pA[j, 0, 1] * p1 + pb[j, 0]
                q1 = pA[j, 1, 0] * p0 + pA[j, 1, 1] * p1 + pb[j, 1]
                q2 = 0.0
            v, h0, h1, h2 = _primitive(ptype[j], q0, q1, q2, d, ppar, j)
            m = pmul[j]
            stack[top, 0] = m * v
            # world gradient m A^T h
            stack[top, 1] = m * (pA[j, 0, 0] * h0 + pA[j, 1, 0] * h1 + pA[j, 2, 0] * h2)
            stack[top, 2] = m * (pA[j, 0, 1] * h0 + pA[j, 1, 1] * h1 + pA[j, 2, 1] * h2)
            stack[top, 3] = m * (pA[j, 0, 2] * h0 + pA[j, 1, 2] * h1 + pA[j, 2, 2] * h2)
            top += 1
        elif c == OP_MIN or c == OP_MAX:
            top -= 1
            take = stack[top, 0] < stack[top - 1, 0] if c == OP_MIN else \
                stack[top, 0] > stack[top - 1, 0]
            if take:
                for r in range(4):
                    stack[top - 1, r] = stack[top, r]
        elif c == OP_NEG:
            for r in range(4):
                stack[top - 1, r] = -stack[top - 1, r]
        else:                                  # OP_SHELL: max(s, -s - t)
            s = stack[top - 1, 0]
            alt = -s - fval[k]
            if alt > s:
                stack[top - 1, 0] = alt
                for r in range(1, 4):
                    stack[top - 1, r] = -stack[top - 1, r]
    return stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3]


@njit(cache=True)
def _evaluate_points(p, code, arg, fval, ptype, pA, pb, pmul, ppar, lo, hi, stack, phi, grad):
    n, d = p.shape
    for i in range(n):
        v, g0, g1, g2 = sdf_grad(p[i, 0], p[i, 1], p[i, 2] if d == 3 else 0.0, d, code, arg,
                                 fval, ptype, pA, pb, pmul, ppar, lo, hi, stack)
        phi[i] = v
        grad[i, 0] = g0
        grad[i, 1] = g1
        if d == 3:
            grad[i, 2] = g2


# ----------------------------------------------------------------------------------------------
# candidate lists and contact forces
# ----------------------------------------------------------------------------------------------

@njit(cache=True, nogil=True)
def _max_displacement2(x, x_ref, weight):
    """max_i weight_i |x_i - x_ref_i|^2 [m^2], ``weight`` 1.0 for the eligible particles and
    0.0 for the others (a branch-free loop: one serial pass costs about 1 ns per particle,
    less than starting a parallel region; a non-finite position is left to the step loop's
    check)."""
    n, d = x.shape
    m = 0.0
    if d == 2:
        for i in range(n):
            a = x[i, 0] - x_ref[i, 0]
            b = x[i, 1] - x_ref[i, 1]
            m = max(m, (a * a + b * b) * weight[i])
    else:
        for i in range(n):
            a = x[i, 0] - x_ref[i, 0]
            b = x[i, 1] - x_ref[i, 1]
            c = x[i, 2] - x_ref[i, 2]
            m = max(m, (a * a + b * b + c * c) * weight[i])
    return m


@njit(cache=True)
def _body_state(v, body, rep, bodies, vbody, offset, off_ref):
    """Velocities of the bodies from their representative particles; the largest body
    displacement since the last candidate build [m]; -1 when a representative particle is no
    longer of its body (the particles were re-sorted)."""
    nb = rep.shape[0]
    d = v.shape[1]
    best = 0.0
    for b in range(nb):
        if body[rep[b]] != bodies[b]:
            return -1.0
        s = 0.0
        for k in range(3):
            vbody[b, k] = v[rep[b], k] if k < d else 0.0
            t = offset[b, k] - off_ref[b, k]
            s += t * t
        best = max(best, s)
    return math.sqrt(best)


@twin
def _candidate_flags(x, radius, eligible, offset, blo, bhi, start, code, arg, fval, ptype, pA,
                     pb, pmul, ppar, depth, skin, margin, flags):
    """``flags[i, b] = 1`` where eligible particle ``i`` has ``phi_b(x_i) < r_i + skin``
    (bodies' boxes ``blo, bhi`` (nb, 3) in the body frame, grown by ``margin``, checked
    first)."""
    n, d = x.shape
    nb = flags.shape[1]
    nchunk = min(_NCHUNK, n)
    for c in prange(nchunk):
        stack = np.empty((depth, 4))
        for i in range(c * n // nchunk, (c + 1) * n // nchunk):
            for b in range(nb):
                flags[i, b] = 0
            if not eligible[i]:
                continue
            for b in range(nb):
                q0 = x[i, 0] - offset[b, 0]
                q1 = x[i, 1] - offset[b, 1]
                q2 = x[i, 2] - offset[b, 2] if d == 3 else 0.0
                if _outside_box(q0, q1, q2, blo, bhi, b, margin, d):
                    continue
                v, g0, g1, g2 = sdf_grad(q0, q1, q2, d, code, arg, fval, ptype, pA, pb, pmul,
                                         ppar, start[b], start[b + 1], stack)
                if v < radius[i] + skin:
                    flags[i, b] = 1


@njit(cache=True, inline="always")
def _outside_box(q0, q1, q2, blo, bhi, b, margin, d):
    """A point ``q`` [m] in body ``b``'s frame (q2 = 0 in 2D) lies outside the body's box
    ``blo_b .. bhi_b`` grown by ``margin`` [m]."""
    if q0 < blo[b, 0] - margin or q0 > bhi[b, 0] + margin or \
            q1 < blo[b, 1] - margin or q1 > bhi[b, 1] + margin:
        return True
    return d == 3 and (q2 < blo[b, 2] - margin or q2 > bhi[b, 2] + margin)


@twin
def _contact(x, v, m, radius, E, material, cp, cstart, cb, offset, vbody, blo, bhi, start, code,
             arg, fval, ptype, pA, pb, pmul, ppar, depth, kfac, zeta, mu, fcap, dt, a, pf, pc,
             pe, qc):
    """Contact of the candidate particles ``cp`` (each with the bodies
    ``cb[cstart[c]:cstart[c + 1]]``): adds ``f_i / m_i`` to ``a`` and stores per pair the force
    on the particle ``pf`` (npair, 3) [N], the contact point ``pc`` (npair, 3) [m] and the
    stored energy ``pe`` (npair,) [J] (zeros where the pair does not touch). A particle
    touches where ``phi < r_i`` and it lies within the body's box grown by ``r_i`` (outside
    it the true distance exceeds ``r_i``; the CSG bounds of unions and differences can be
    smaller than the true distance there). ``mu``: (nmat, nb); ``dt <= 0``: kinetic friction
    only (no stick). ``fcap`` (ncp,) [N]: the largest friction force of each candidate (its
    material's shear flow stress times its contact area; inf without a limit). ``qc`` (ncp,)
    [J]: the heat the friction dissipates at each candidate in this step, ``-dt f_t . (v_t + v_t') / 2`` (``v_t'`` the predicted tangential velocity after
    the step: the friction's power at the leapfrog's full step), zero where it would be
    negative (a sticking particle pulled back by the surface stores no heat).
    Each chunk writes only its own particles."""
    ncp = cp.shape[0]
    d = x.shape[1]
    nchunk = min(_NCHUNK, ncp)
    for ch in prange(nchunk):
        stack = np.empty((depth, 4))
        for c in range(ch * ncp // nchunk, (ch + 1) * ncp // nchunk):
            i = cp[c]
            ri = radius[i]
            mi = m[i]
            s = 2.0 * ri
            ki = kfac * E[material[i]] * (s if d == 3 else 1.0)
            ci = 2.0 * zeta * math.sqrt(ki * mi)
            qc[c] = 0.0
            for q in range(cstart[c], cstart[c + 1]):
                b = cb[q]
                for k in range(3):
                    pf[q, k] = 0.0
                    pc[q, k] = 0.0
                pe[q] = 0.0
                q0 = x[i, 0] - offset[b, 0]
                q1 = x[i, 1] - offset[b, 1]
                q2 = x[i, 2] - offset[b, 2] if d == 3 else 0.0
                if _outside_box(q0, q1, q2, blo, bhi, b, ri, d):
                    continue
                phi, g0, g1, g2 = sdf_grad(q0, q1, q2, d, code, arg, fval, ptype, pA, pb,
                                           pmul, ppar, start[b], start[b + 1], stack)
                delta = ri - phi
                if delta <= 0.0 or ki <= 0.0:
                    continue
                gl = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
                if gl == 0.0:
                    continue
                n0, n1, n2 = g0 / gl, g1 / gl, g2 / gl
                w0 = v[i, 0] - vbody[b, 0]
                w1 = v[i, 1] - vbody[b, 1]
                w2 = v[i, 2] - vbody[b, 2] if d == 3 else 0.0
                vn = w0 * n0 + w1 * n1 + w2 * n2
                fn = ki * delta - ci * vn
                if fn < 0.0:
                    fn = 0.0
                t0, t1, t2 = w0 - vn * n0, w1 - vn * n1, w2 - vn * n2
                f0, f1, f2 = fn * n0, fn * n1, fn * n2
                mub = mu[material[i], b]
                if mub > 0.0 and fn > 0.0:
                    if dt > 0.0:
                        # the friction that stops the predicted tangential motion
                        a0, a1 = a[i, 0], a[i, 1]
                        a2 = a[i, 2] if d == 3 else 0.0
                        an = a0 * n0 + a1 * n1 + a2 * n2
                        s0 = -mi * (t0 / dt + a0 - an * n0)
                        s1 = -mi * (t1 / dt + a1 - an * n1)
                        s2 = -mi * (t2 / dt + a2 - an * n2) if d == 3 else 0.0
                    else:
                        s0, s1, s2 = -t0, -t1, -t2
                    sl = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
                    if sl > 0.0:
                        ft = min(mub * fn, fcap[c])
                        scale = 1.0 if (dt > 0.0 and sl <= ft) else ft / sl
                        f0 += scale * s0
                        f1 += scale * s1
                        f2 += scale * s2
                        if dt > 0.0:
                            # predicted v_t' = v_t + dt (a_t + f_t / m) = dt (f_t - f_stick) / m
                            u0 = dt * (scale - 1.0) * s0 / mi
                            u1 = dt * (scale - 1.0) * s1 / mi
                            u2 = dt * (scale - 1.0) * s2 / mi
                            heat = -0.5 * dt * scale * (s0 * (t0 + u0) + s1 * (t1 + u1)
                                                        + s2 * (t2 + u2))
                            if heat > 0.0:
                                qc[c] += heat
                pf[q, 0] = f0
                pf[q, 1] = f1
                pf[q, 2] = f2
                # contact point on the surface, in the world frame
                pc[q, 0] = x[i, 0] - phi * n0
                pc[q, 1] = x[i, 1] - phi * n1
                pc[q, 2] = (x[i, 2] - phi * n2) if d == 3 else 0.0
                pe[q] = 0.5 * ki * delta * delta
                a[i, 0] += f0 / mi
                a[i, 1] += f1 / mi
                if d == 3:
                    a[i, 2] += f2 / mi


@njit(cache=True)
def _reduce(cb, pf, pc, ref, force, moment, row, hist, time):
    """Per body: ``force[b] = -sum f``, ``moment[b] = sum (p - ref_b) x (-f)`` (serial, in pair
    order); with ``row >= 0`` also the history row ``hist[row] = (time, F_b, M_b ...)``."""
    nb = force.shape[0]
    for b in range(nb):
        for k in range(3):
            force[b, k] = 0.0
            moment[b, k] = 0.0
    for q in range(cb.shape[0]):
        b = cb[q]
        f0, f1, f2 = -pf[q, 0], -pf[q, 1], -pf[q, 2]
        r0 = pc[q, 0] - ref[b, 0]
        r1 = pc[q, 1] - ref[b, 1]
        r2 = pc[q, 2] - ref[b, 2]
        force[b, 0] += f0
        force[b, 1] += f1
        force[b, 2] += f2
        moment[b, 0] += r1 * f2 - r2 * f1
        moment[b, 1] += r2 * f0 - r0 * f2
        moment[b, 2] += r0 * f1 - r1 * f0
    if row >= 0:
        hist[row, 0] = time
        for b in range(nb):
            for k in range(3):
                hist[row, 1 + 6 * b + k] = force[b, k]
                hist[row, 4 + 6 * b + k] = moment[b, k]


# ----------------------------------------------------------------------------------------------
# the rigid surfaces of a scene
# ----------------------------------------------------------------------------------------------

def _surface_shape(plan):
    """The shape whose surface touches: a hollow (boundary) body is its solid outline."""
    shape = plan.shape
    if plan.boundary and isinstance(shape, G.Shell):
        shape = shape.shape
    return shape


def wants_surfaces(spec) -> bool:
    """``rigidSurfaces`` resolved: "auto" is "surfaces" for the updated-Lagrangian solid."""
    mode = spec.values.get("rigidSurfaces", "auto")
    if mode == "auto":
        return spec["sphSolidModel"] == "updated-lagrangian"
    return mode == "surfaces"


class RigidSurfaces:
    """The fixed rigid bodies of a scene as implicit surfaces (module docstring).

    ``build(spec, state)`` makes one (or returns None); per step the solver calls
    ``drift(state, dt)``, ``forces(state, a, time)`` and ``record(state)``; ``stable_dt()``
    bounds the time step, ``energy(state)`` is the stored contact energy [J].
    """

    def __init__(self, spec, state, plans, bodies, eligible):
        d = state.dim
        self.dim = d
        self.spec = spec
        self.bodies = np.array(bodies, np.int64)          # state body index per surface
        self.names = [plans[k].name for k in bodies]
        self.roles = [plans[k].role for k in bodies]
        self.materials = [plans[k].material for k in bodies]
        self.nb = nb = len(bodies)
        self.eligible = np.ascontiguousarray(eligible)
        self.weight = self.eligible.astype(np.float64)
        progs = []
        for k in bodies:
            p = plans[k]
            try:
                progs.append(compile_shape(_surface_shape(p), d))
            except ValueError as err:
                raise ProjectError(f"body '{p.name}' cannot be a rigid surface: {err}; use "
                                   "\"particles\"", key="rigidSurfaces",
                                   source=spec.source) from None
        self.programs = progs
        (self.start, self.code, self.arg, self.fval, self.ptype, self.pA, self.pb, self.pmul,
         self.ppar, self.depth) = concatenate(progs)

        # one particle of each body: it carries the body's prescribed velocity
        self.rep = np.zeros(nb, np.int64)
        self._find_rep(state)
        # bounds in the body frame (t = 0) and the reference point
        self.blo = np.zeros((nb, 3))
        self.bhi = np.zeros((nb, 3))
        self.ref0 = np.zeros((nb, 3))
        for b, k in enumerate(bodies):
            lo, hi = _surface_shape(plans[k]).bounds(d)
            mine = state.body == k
            x0 = state.x0[mine]
            plo, phi_ = x0.min(axis=0), x0.max(axis=0)
            self.blo[b, :d], self.bhi[b, :d] = lo, hi
            self.blo[b, d:], self.bhi[b, d:] = -np.inf, np.inf
            c = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.5 * (plo + phi_))
            self.ref0[b, :d] = c
        # offsets: saved with the state; otherwise from the body's particles
        off = state.rigid.get("offset")
        if off is not None and np.shape(off) == (nb, 3) and \
                np.array_equal(state.rigid.get("body", self.bodies), self.bodies):
            self.offset = np.array(off, np.float64)
        else:
            self.offset = np.zeros((nb, 3))
            self.offset[:, :d] = state.x[self.rep] - state.x0[self.rep]
        self.vbody = np.zeros((nb, 3))

        # materials: stiffness inputs, friction per (solid material, body)
        mats = [spec.materials[n] for n in state.material_names]
        self.E = np.array([m.youngsModulus for m in mats], np.float64)
        self.kfac = float(spec["contactStiffness"])
        self.zeta = float(spec["contactDamping"])
        self.mu = np.zeros((len(mats), nb))
        for b, k in enumerate(bodies):
            rigid_mat = plans[k].material
            for j, name in enumerate(state.material_names):
                pair = spec.pairs.get((name, rigid_mat))
                self.mu[j, b] = float(pair["dryFriction"]) if pair else float(spec["dryFriction"])

        # time-step bound over all particles that may touch
        self.dt_bound = math.inf
        if eligible.any():
            r = state.radius[eligible]
            k = self.kfac * self.E[state.material[eligible]] * (2.0 * r) ** (d - 2)
            ok = k > 0
            if ok.any():
                self.dt_bound = float(spec["courantNumber"]
                                      * np.sqrt(state.m[eligible][ok] / k[ok]).min())
            s_min = 2.0 * float(r.min())
            self.skin = SKIN * s_min
            self.margin = float(state.radius[eligible].max()) + self.skin
        else:
            self.skin = self.margin = 0.0

        # candidates
        self.x_ref = None
        self.off_ref = self.offset.copy()
        self.flags = np.zeros((state.n, nb), np.uint8)
        self.cp = np.zeros(0, np.int64)
        self.cstart = np.zeros(1, np.int64)
        self.cb = np.zeros(0, np.int64)
        self.pf = np.zeros((0, 3))
        self.pc = np.zeros((0, 3))
        self.pe = np.zeros(0)
        self.qc = np.zeros(0)
        self._nocap = np.zeros(0)
        #: ``shear_limit(state, index) -> k (k,) [Pa]``: the shear flow stress of the particles
        #: (set by the solid model; None: Coulomb friction without a limit)
        self.shear_limit = None
        self.rebuilds = 0
        self.time = float(state.time)

        # outputs
        tools = [b for b, role in enumerate(self.roles) if role == "tool"]
        self.tool = tools[0] if tools else None
        self.force = np.zeros((nb, 3))
        self.moment = np.zeros((nb, 3))
        if "force" in state.rigid and np.shape(state.rigid["force"]) == (nb, 3):
            self.force[:] = state.rigid["force"]
            self.moment[:] = state.rigid.get("moment", self.moment)
        #: work the bodies did on the particles since t = 0 [J] (2D: per unit depth)
        self.work = np.zeros(nb)
        if "work" in state.rigid and np.shape(state.rigid["work"]) == (nb,):
            self.work[:] = state.rigid["work"]
        self.history = None
        self.rows = 0
        self._dummy = np.zeros((1, 1 + 6 * nb))
        self.record(state)
        self.notes = [
            f"rigid surfaces: {', '.join(self.names)} (implicit signed distance, "
            f"{int(self.ptype.shape[0])} primitives); their particles take no part in solid "
            f"contact; k = {self.kfac:g} E s^(d-2), damping ratio {self.zeta:g}, friction mu "
            + ", ".join(f"{self.names[b]}: " + "/".join(f"{m:g}" for m in np.unique(
                self.mu[np.unique(state.material[eligible]), b])) for b in range(nb))
            + (f"; contact dt bound {self.dt_bound:.3g} s" if math.isfinite(self.dt_bound)
               else "")]
        self.notes += self.overlap_warnings(state)

    def overlap_warnings(self, state) -> list[str]:
        """Warnings for particles that start closer to a rigid surface than their radius: the
        penalty contact pushes them out at the first steps, a kick that is no physics (in the
        Taylor bar a lattice sticking out 0.2 mm doubled the peak plastic strain)."""
        if state.time > 0.0 or not self.eligible.any():
            return []
        d = self.dim
        idx = np.flatnonzero(self.eligible)
        out = []
        for b in range(self.nb):
            phi, _ = self.programs[b].evaluate(state.x[idx] - self.offset[b, :d])
            gap = phi - state.radius[idx]
            bad = gap < -1e-6 * state.radius[idx]
            if bad.any():
                worst = int(np.argmin(gap))
                out.append(
                    f"warning: {int(bad.sum())} particles start closer to rigid surface "
                    f"'{self.names[b]}' than their radius (overlap up to {-gap[worst]:.3g} m, "
                    f"{-gap[worst] / state.radius[idx][worst]:.2g} radii); the contact pushes "
                    "them out at the first steps: move the body away or choose a sample "
                    "distance that fits its size")
        return out

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def build(cls, spec, state, bodies, eligible=None) -> "RigidSurfaces | None":
        """The rigid surfaces of the scene when ``rigidSurfaces`` asks for them, else None.

        ``bodies``: the scene's bodies by state body index (``Scene.bodies``, passed on by
        ``Simulation``; anything with ``name``, ``material``, ``role``, ``fixed``, ``boundary``
        and ``shape``, a ``chipsim.geometry.shapes.Shape``). Surfaces are the fixed (or
        boundary) bodies whose material kind is "rigid". ``eligible``: the particles they act
        on (default: free particles of materials that are not fluids, with E > 0, outside the
        surface bodies).
        """
        if not wants_surfaces(spec):
            return None
        plans = list(bodies or ())
        nbody = int(state.body.max()) + 1 if state.n else 0
        if nbody > len(plans):
            raise ProjectError(f"the state has {nbody} bodies, the scene {len(plans)}: rigid "
                               "surfaces need the scene's bodies", key="rigidSurfaces",
                               source=spec.source)
        bodies = [k for k, p in enumerate(plans)
                  if (p.fixed or p.boundary) and spec.materials[p.material].kind == "rigid"
                  and np.any(state.body == k)]
        if not bodies:
            return None
        shapeless = [plans[k].name for k in bodies if getattr(plans[k], "shape", None) is None]
        if shapeless:
            raise ProjectError(f"body '{shapeless[0]}' has no shape: rigid surfaces need the "
                               "scene's bodies with their geometry", key="rigidSurfaces",
                               source=spec.source)
        if eligible is None:
            mats = [spec.materials[n] for n in state.material_names]
            ok_mat = np.array([m.kind != "fluid" and m.youngsModulus > 0 for m in mats])
            eligible = ~state.fixed & ~state.boundary & ok_mat[state.material]
            eligible &= ~np.isin(state.body, bodies)
        return cls(spec, state, plans, bodies, np.asarray(eligible, np.bool_))

    def particle_mask(self, state) -> np.ndarray:
        """The particles of the surface bodies (display and fluids only)."""
        return np.isin(state.body, self.bodies)

    def _find_rep(self, state) -> None:
        for b, k in enumerate(self.bodies):
            self.rep[b] = int(np.flatnonzero(state.body == k)[0])

    # --- per step -----------------------------------------------------------------------------

    def _body_velocity(self, state) -> float:
        """Body velocities into ``vbody``; returns the largest body displacement since the
        last candidate build [m]."""
        moved = _body_state(state.v, state.body, self.rep, self.bodies, self.vbody,
                            self.offset, self.off_ref)
        if moved < 0.0:
            self._find_rep(state)                      # the particles were re-sorted
            moved = _body_state(state.v, state.body, self.rep, self.bodies, self.vbody,
                                self.offset, self.off_ref)
        return moved

    def drift(self, state, dt: float) -> None:
        """The bodies move with their particles' prescribed velocity: offset += v dt."""
        self._body_velocity(state)
        self.offset += self.vbody * dt

    def update(self, state, moved: float | None = None) -> bool:
        """Rebuild the candidate pairs when particles and bodies together moved more than
        the skin since the last build; True when rebuilt. ``moved``: the largest body
        displacement since the build, if known."""
        x = state.x
        if self.x_ref is not None and self.x_ref.shape == x.shape:
            if moved is None:
                moved = self._body_velocity(state)
            m2 = _max_displacement2(x, self.x_ref, self.weight)
            if math.sqrt(m2) + moved <= self.skin:
                return False
            if not math.isfinite(m2):
                return False                            # the step loop reports the blow-up
        self._rebuild(state)
        return True

    def _rebuild(self, state) -> None:
        n = state.n
        if self.flags.shape[0] != n:
            self.flags = np.zeros((n, self.nb), np.uint8)
        _candidate_flags(state.x, state.radius, self.eligible, self.offset, self.blo, self.bhi,
                         self.start, self.code, self.arg, self.fval, self.ptype, self.pA,
                         self.pb, self.pmul, self.ppar, self.depth, self.skin, self.margin,
                         self.flags)
        ii, bb = np.nonzero(self.flags)                 # sorted by particle
        cp, first = np.unique(ii, return_index=True)
        self.cp = cp.astype(np.int64)
        self.cstart = np.append(first, ii.size).astype(np.int64)
        self.cb = bb.astype(np.int64)
        self.pf = np.zeros((ii.size, 3))
        self.pc = np.zeros((ii.size, 3))
        self.pe = np.zeros(ii.size)
        self.qc = np.zeros(cp.size)
        self.x_ref = state.x.copy()
        self.off_ref = self.offset.copy()
        self.rebuilds += 1

    def _friction_cap(self, state) -> np.ndarray:
        """The largest friction force of each candidate [N] (2D: per unit depth):
        ``k_i s_i^(d-1)``, ``k_i`` from ``shear_limit`` (inf without one)."""
        if self.shear_limit is None or self.cp.size == 0:
            if self._nocap.shape[0] != self.cp.shape[0]:
                self._nocap = np.full(self.cp.shape[0], np.inf)
            return self._nocap
        k = self.shear_limit(state, self.cp)
        return k * (2.0 * state.radius[self.cp]) ** (self.dim - 1)

    def _run_contact(self, state, a, dt) -> None:
        self.update(state, self._body_velocity(state))
        fcap = self._friction_cap(state)
        kernel = _contact.pick(self.cp.shape[0])
        kernel(state.x, state.v, state.m, state.radius, self.E, state.material, self.cp,
               self.cstart, self.cb, self.offset, self.vbody, self.blo, self.bhi, self.start,
               self.code, self.arg,
               self.fval, self.ptype, self.pA, self.pb, self.pmul, self.ppar, self.depth,
               self.kfac, self.zeta, self.mu, fcap, dt, a, self.pf, self.pc, self.pe, self.qc)

    def forces(self, state, a, time: float | None = None, dt: float | None = None) -> None:
        """Add the contact accelerations of the eligible particles to ``a`` (n, d) and
        compute the force and moment on each body. ``time``: the time of the positions [s]
        (default ``state.time + state.dt``, right inside a step and at the start of a run);
        ``dt``: the step the forces act over (default ``state.dt``; 0: kinetic friction, no
        stick)."""
        self.time = float(state.time + state.dt) if time is None else float(time)
        step = float(state.dt if dt is None else dt)
        self._run_contact(state, a, step)
        row = -1
        hist = self._dummy
        if self.history is not None:
            if self.rows == self.history.shape[0]:
                self.history = np.concatenate([self.history, np.zeros_like(self.history)])
            row, hist = self.rows, self.history
            self.rows += 1
        _reduce(self.cb, self.pf, self.pc, self.reference(), self.force, self.moment, row,
                hist, self.time)
        if step > 0.0:
            # power of a body on the particles: -F_b . v_b (F_b the force it receives)
            self.work -= step * np.einsum("ij,ij->i", self.force, self.vbody)

    def frictional_heat(self) -> tuple[np.ndarray, np.ndarray]:
        """The heat the friction dissipated in the last step: particle indices (k,) and heat
        per particle (k,) [J] (2D: per unit depth). The solid model adds it to the particles'
        internal energy and temperature (the tool is rigid and takes none: an adiabatic tool,
        all frictional heat goes into the workpiece)."""
        return self.cp, self.qc

    def record(self, state) -> None:
        """Write the last step's force, moment and body positions into ``state.rigid``."""
        r = state.rigid
        r["body"] = self.bodies
        r["force"] = self.force
        r["moment"] = self.moment
        r["offset"] = self.offset
        r["reference"] = self.reference()
        r["work"] = self.work
        if self.tool is not None:
            r["tool_force"] = self.force[self.tool]

    def reference(self) -> np.ndarray:
        """Reference points of the bodies now (nb, 3) [m]."""
        return self.ref0 + self.offset

    def stable_dt(self, state=None) -> float:
        """``C sqrt(m_min / k_max)`` over the particles that may touch [s]."""
        return self.dt_bound

    def energy(self, state) -> float:
        """Stored contact energy ``sum_i k_i delta_i^2 / 2`` [J] (2D: per unit depth)."""
        scratch = np.zeros_like(state.a)
        self._run_contact(state, scratch, 0.0)
        return float(self.pe.sum())

    def tool_force(self, state=None) -> np.ndarray:
        """Force the tool received in the last step [N], (3,)."""
        return self.force[self.tool].copy()

    # --- force history ------------------------------------------------------------------------

    def columns(self) -> list[str]:
        """CSV columns: time, then Fx Fy Fz Mx My Mz of every body."""
        cols = ["time"]
        seen = set()
        for name in self.names:
            base = name
            k = 1
            while name in seen:
                k += 1
                name = f"{base}{k}"
            seen.add(name)
            cols += [f"{name}_{c}" for c in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]
        return cols

    def start_history(self, include_current: bool = True, capacity: int = 4096) -> None:
        """Keep one row per force evaluation from now on (``drain`` hands them over);
        ``include_current``: begin with the last evaluation (the start of a run)."""
        self.history = np.zeros((capacity, 1 + 6 * self.nb))
        self.rows = 0
        if include_current:
            row = self.history[0]
            row[0] = self.time
            for b in range(self.nb):
                row[1 + 6 * b:4 + 6 * b] = self.force[b]
                row[4 + 6 * b:7 + 6 * b] = self.moment[b]
            self.rows = 1

    def drain(self) -> np.ndarray:
        """The rows kept since the last drain, (rows, 1 + 6 nb); the buffer starts over."""
        if self.history is None:
            return np.zeros((0, 1 + 6 * self.nb))
        out = self.history[:self.rows].copy()
        self.rows = 0
        return out
