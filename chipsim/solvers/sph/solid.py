"""Elastic SPH solids, selected per project with ``sphSolidModel`` (registry ``SOLID_MODELS``).

Both models are total-Lagrangian: each solid particle keeps its reference neighbours (bonds,
``bonds.py``) and measures deformation against the reference positions ``X = state.x0``.
Particle volumes are ``V_i = m_i / rho0`` [m^d], Lame parameters from Young's modulus and
Poisson's ratio (seed eqs. 3.35, 3.36):

    lambda = E nu / ((1 + nu)(1 - 2 nu)),   mu = E / (2 (1 + nu))          [Pa]

In 2D the same formulas give plane strain.

``"corotated"`` (default; Becker, Ihmsen & Teschner 2009, "Corotated SPH for deformable
solids", Eurographics Workshop on Natural Phenomena): deformation gradient from the corrected
kernel gradient (Bonet & Lok 1999),

    F_i = sum_j V_j (x_j - x_i) (x) g_ij                                      [-]

its polar decomposition ``F_i = R_i S_i``, the corotated small strain ``eps_i = S_i - I``, the
stress ``sigma_i = 2 mu eps_i + lambda tr(eps_i) I`` (seed eq. 3.37) and the first Piola-
Kirchhoff stress ``P_i = R_i sigma_i``. This is the exact derivative of the corotated energy

    U = sum_i V_i psi(F_i),   psi = mu |S - I|^2 + lambda/2 tr(S - I)^2        [J]

so the forces ``f_k = -dU/dx_k = sum_j V_k V_j (P_k g_kj - P_j g_jk)`` conserve energy, linear and
angular momentum (``P F^T`` is symmetric) and vanish for any rigid motion: a rotation produces no
ghost forces (seed 3.3.5).

Hourglass control (key ``hourglassControl`` = alpha_HG): total-Lagrangian SPH has zero-energy
modes (a checkerboard displacement leaves every ``F_i`` unchanged). Because ``F_i`` is the
weighted least-squares fit of the neighbour motion with weights ``w_ij = V_j c_ij``
(``correction.py``), the potential

    U_HG = sum_i kappa_i / 2 sum_j w_ij |x_j - x_i - F_i (X_j - X_i)|^2,   kappa_i = alpha_HG mu V_i

has ``dU_HG/dF_i = 0`` at the fit, so its forces are pairwise, equal and opposite,
``f_i += kappa_i w_ij e_ij``, ``f_j -= kappa_i w_ij e_ij`` with ``e_ij = x_j - x_i - F_i X_ji``,
conserve energy and angular momentum, and vanish for every affine deformation. (A potential form
of the hourglass penalty of Ganzenmueller 2015, CMAME 286.)

``"seed"``: the seed's Solenthaler formulation (seed 3.3.4), see ``seed_solid.py``.
``"updated-lagrangian"``: current neighbours, Jaumann stress rate, plasticity; see ``ul_solid.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from chipsim.errors import ProjectError
from chipsim.solvers.sph import kernels as K
from chipsim.solvers.sph import solid_kernels as SK
from chipsim.solvers.sph.bonds import PAIR_NAME, build_bonds
from chipsim.solvers.sph.linalg import matmul, polar_rotation


def reverse_pairs(table) -> np.ndarray:
    """Index of the reverse bond ``(j, i)`` of every bond ``(i, j)`` of a symmetric table."""
    n = table.start.shape[0] - 1
    rows = table.rows().astype(np.int64)
    key = rows * n + table.j
    rkey = table.j.astype(np.int64) * n + rows
    rev = np.searchsorted(key, rkey)
    if table.nnz and not np.array_equal(key[np.minimum(rev, table.nnz - 1)], rkey):
        raise AssertionError("bond table is not symmetric")
    return np.ascontiguousarray(rev, np.int64)


def lame(E: float, nu: float) -> tuple[float, float]:
    """Lame's first parameter and the shear modulus [Pa] (seed eqs. 3.35, 3.36)."""
    return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))


# ----------------------------------------------------------------------------------------------
# compiled kernels
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def quad_monomials(X, out):
    """``q(X)``: 2D (x^2, xy, y^2), 3D (x^2, xy, xz, y^2, yz, z^2) (``correction._monomials``
    without the scaling)."""
    d = X.shape[0]
    k = 0
    for a in range(d):
        for b in range(a, d):
            out[k] = X[a] * X[b]
            k += 1


@njit(cache=True, parallel=True)
def _corotated_stress(x, V, start, index, g, active, material, lam, mu, F, R, P, work,
                      hq, Cq, with_c):
    """Pass 1 (generic reference): ``F_i``, ``R_i``, ``P_i = R_i sigma_i`` of every active
    particle, (n, d, d); with ``with_c`` also the quadratic coefficients
    ``C_i = sum_j V_j (x_j - x_i) (x) h_ij``, (n, d, nq)."""
    n, d = x.shape
    nq = hq.shape[1]
    for i in prange(n):
        if not active[i]:
            continue
        Fi = F[i]
        for a in range(d):
            for b in range(d):
                Fi[a, b] = 0.0
            if with_c:
                for b in range(nq):
                    Cq[i, a, b] = 0.0
        for p in range(start[i], start[i + 1]):
            j = index[p]
            vj = V[j]
            for a in range(d):
                dxa = vj * (x[j, a] - x[i, a])
                for b in range(d):
                    Fi[a, b] += dxa * g[p, b]
                if with_c:
                    for b in range(nq):
                        Cq[i, a, b] += dxa * hq[p, b]
        Ri = R[i]
        polar_rotation(Fi, Ri, work[i])
        # S = R^T F (symmetrised), eps = S - I
        S = work[i]
        matmul(Ri.T, Fi, S)
        tr = 0.0
        for a in range(d):
            tr += S[a, a] - 1.0
        m = material[i]
        for a in range(d):
            for b in range(a, d):
                e = 0.5 * (S[a, b] + S[b, a]) - (1.0 if a == b else 0.0)
                sab = 2.0 * mu[m] * e + (lam[m] * tr if a == b else 0.0)
                S[a, b] = sab
                S[b, a] = sab
        matmul(Ri, S, P[i])


@njit(cache=True, parallel=True)
def _bond_forces(x, v, x0, m, V, start, index, g, gt, c, free, active, material, F, P,
                 kappa, av_alpha, av_beta, cs, rho0, visc, kg, kl, lap_mode, H, Cq, with_c,
                 a):
    """Pass 2 (generic reference): add the elastic, hourglass, artificial-viscosity and viscous
    accelerations of bonded pairs to ``a`` for the free active particles.

    Elastic: ``f_k = sum_j V_k V_j (P_k g_kj - P_j g_jk)``; hourglass: see the module
    docstring; artificial viscosity (Monaghan 1992): ``a_k -= sum_j m_j Pi_kj grad_k W_kj`` with
    ``Pi = (-alpha c mu_kj + beta mu_kj^2) / rho0`` for approaching pairs,
    ``mu_kj = h v_kj.x_kj / (r^2 + 0.01 h^2)``, ``h = H/2``; viscosity (seed eq. 3.22):
    ``a_k += 1/rho_k sum_j (mu_k + mu_j)/2 m_j/rho_j (v_j - v_k) L_kj``. Both in
    total-Lagrangian form: the kernel weights are those of the reference distance,
    ``grad_k W_kj = c_kj (x_j - x_k)`` and the Brookshaw Laplacian
    ``L_kj = 2 c_kj R^2 / (R^2 + 0.01 h^2)`` (``R = |X_k - X_j|``; or the kernel Laplacian at R).
    """
    n, d = x.shape
    nq = Cq.shape[2]
    h = 0.5 * H
    eps2 = 0.01 * h * h
    use_av = av_alpha > 0.0 or av_beta > 0.0
    for k in prange(n):
        if not (free[k] and active[k]):
            continue
        mk = material[k]
        Vk = V[k]
        kk = kappa[k]
        fscale = 1.0 / m[k]
        X = np.zeros(d)
        q = np.zeros(nq)
        for p in range(start[k], start[k + 1]):
            j = index[p]
            Vj = V[j]
            kj = kappa[j]
            for ax in range(d):
                s = 0.0
                for b in range(d):
                    s += P[k, ax, b] * g[p, b] - P[j, ax, b] * gt[p, b]
                a[k, ax] += Vk * Vj * s * fscale
            if kk > 0.0 or kj > 0.0:
                cp = c[p]
                for b in range(d):
                    X[b] = x0[j, b] - x0[k, b]
                quad_monomials(X, q)
                for ax in range(d):
                    fx = 0.0
                    fj = 0.0
                    for b in range(d):
                        fx += F[k, ax, b] * X[b]
                        fj += F[j, ax, b] * X[b]
                    if with_c:
                        for b in range(nq):
                            fx += Cq[k, ax, b] * q[b]
                            fj -= Cq[j, ax, b] * q[b]
                    xx = x[j, ax] - x[k, ax]
                    e_kj = xx - fx            # x_j - x_k - F_k X - C_k q(X),  X = X_j - X_k
                    e_jk = -xx + fj           # x_k - x_j + F_j X - C_j q(X)
                    a[k, ax] += cp * (kk * Vj * e_kj - kj * Vk * e_jk) * fscale
            if use_av or visc[mk] > 0.0:
                r2 = 0.0
                vr = 0.0
                R2 = 0.0
                for ax in range(d):
                    dx = x[k, ax] - x[j, ax]
                    r2 += dx * dx
                    vr += (v[k, ax] - v[j, ax]) * dx
                    dX = x0[k, ax] - x0[j, ax]
                    R2 += dX * dX
                cp = c[p]
                if use_av and vr < 0.0:
                    mu_kj = h * vr / (r2 + eps2)
                    pi = (-av_alpha * cs[mk] * mu_kj + av_beta * mu_kj * mu_kj) / rho0[mk]
                    for ax in range(d):
                        a[k, ax] -= m[j] * pi * cp * (x[j, ax] - x[k, ax])
                if visc[mk] > 0.0:
                    if lap_mode == 0:
                        lap = 2.0 * cp * R2 / (R2 + eps2)
                    else:
                        lap = K.laplacian(kl, math.sqrt(R2), H, d)
                    f = visc[mk] * Vj * lap / rho0[mk]
                    for ax in range(d):
                        a[k, ax] += f * (v[j, ax] - v[k, ax])


@njit(cache=True, parallel=True)
def _corotated_energy(x, x0, V, start, index, c, active, material, lam, mu, F, R, kappa, Cq,
                      with_c, out):
    """Per-particle elastic energy ``V_i psi(F_i)`` and hourglass energy [J], ``out: (n, 2)``."""
    n, d = x.shape
    nq = Cq.shape[2]
    for i in prange(n):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        if not active[i]:
            continue
        mt = material[i]
        tr = 0.0
        e2 = 0.0
        for a in range(d):
            for b in range(d):
                s = 0.0
                for k in range(d):
                    s += R[i, k, a] * F[i, k, b]
                st = 0.0
                for k in range(d):
                    st += R[i, k, b] * F[i, k, a]
                e = 0.5 * (s + st) - (1.0 if a == b else 0.0)
                e2 += e * e
                if a == b:
                    tr += e
        out[i, 0] = V[i] * (mu[mt] * e2 + 0.5 * lam[mt] * tr * tr)
        if kappa[i] > 0.0:
            X = np.zeros(d)
            q = np.zeros(nq)
            u = 0.0
            for p in range(start[i], start[i + 1]):
                j = index[p]
                for b in range(d):
                    X[b] = x0[j, b] - x0[i, b]
                quad_monomials(X, q)
                qq = 0.0
                for a in range(d):
                    fx = 0.0
                    for b in range(d):
                        fx += F[i, a, b] * X[b]
                    if with_c:
                        for b in range(nq):
                            fx += Cq[i, a, b] * q[b]
                    e = x[j, a] - x[i, a] - fx
                    qq += e * e
                u += V[j] * c[p] * qq
            out[i, 1] = 0.5 * kappa[i] * u


# ----------------------------------------------------------------------------------------------
# models
# ----------------------------------------------------------------------------------------------

class SolidModel:
    """What the SPH solver asks of a solid model. ``solid: (n,) bool`` marks its particles."""

    name = "base"
    #: the model applies the materials' viscosity (seed eq. 3.22): the viscous time-step
    #: bound applies to its particles
    uses_viscosity = True

    def __init__(self, solver, state, spec, solid, resume):
        self.solver = solver
        self.notes: list[str] = []

    def forces(self, state) -> None:       # add accelerations to state.a
        raise NotImplementedError

    def post_step(self, state) -> None:
        pass

    def add_heat(self, state, index, heat) -> None:
        """Heat ``heat`` (k,) [J] from outside the model (the friction on rigid surfaces)
        into the particles ``index`` (k,). Models without a temperature drop it."""

    def energy(self, state) -> dict:
        return {}

    def stable_dt(self, state) -> float:
        """The model's own time-step bound [s] (inf: none beyond the solver's)."""
        return math.inf

    #: ``shear_strength(state, index) -> (k,)`` [Pa], the shear flow stress of particles
    #: ``index`` (the friction limit on rigid surfaces, ``frictionShearLimit``), where the
    #: model has a flow stress; None where it has none
    shear_strength = None
    #: ``thermal_columns() -> (temperature, internal energy)`` arrays of the particles, where
    #: the model carries a temperature (heat into a conducting tool); None where it does not
    thermal_columns = None


class CorotatedSolid(SolidModel):
    """Corotated total-Lagrangian SPH (Becker, Ihmsen & Teschner 2009), see the module docstring."""

    name = "corotated"
    gradient_order = "quadratic"

    def __init__(self, solver, state, spec, solid, resume):
        super().__init__(solver, state, spec, solid, resume)
        n, d = state.n, state.dim
        self.H = solver.H
        mats = [spec.materials[name] for name in state.material_names]
        self.lam = np.array([lame(m.youngsModulus, m.poissonRatio)[0] if m.youngsModulus > 0
                             else 0.0 for m in mats])
        self.mu = np.array([lame(m.youngsModulus, m.poissonRatio)[1] if m.youngsModulus > 0
                            else 0.0 for m in mats])
        self.rho0 = np.array([m.density for m in mats])
        self.cs = solver.signal_speed_by_material
        self.visc = np.array([m.viscosity for m in mats])
        self.V = solver.V
        if resume and PAIR_NAME in state.pairs and "sph_bond_order" in state.extra:
            table = state.pairs[PAIR_NAME]
            order = state.extra["sph_bond_order"]
        else:
            table, order = build_bonds(state, solid, self.V, self.H, solver.kernel_names[1],
                                       solver.kernel_names[0], order=self.gradient_order)
            state.pairs[PAIR_NAME] = table
            state.extra["sph_bond_order"] = order
        self.table = table
        ok = order > 0
        counts = np.diff(table.start)
        free = ~state.fixed
        has_free_nb = np.zeros(n, np.bool_)
        if table.nnz:
            np.logical_or.at(has_free_nb, table.rows(), free[table.j])
        self.active = np.ascontiguousarray(solid & ok & (counts > 0) & (free | has_free_nb))
        self.free = np.ascontiguousarray(free)
        hg = spec["hourglassControl"]
        self.kappa = np.ascontiguousarray(hg * self.mu[state.material] * self.V)
        self.with_c = bool(hg > 0 and np.any(table.fields["h"] != 0.0))
        nq = d * (d + 1) // 2
        self.F = np.zeros((n, d, d))
        self.R = np.zeros((n, d, d))
        self.P = np.zeros((n, d, d))
        self.Cq = np.zeros((n, d, nq))
        self.work = np.zeros((n, d, d))
        self.damp = np.zeros((n, d))
        self.z = np.zeros((table.nnz, d))
        self.rev = reverse_pairs(table)
        for i in range(d):
            self.F[:, i, i] = 1.0
            self.R[:, i, i] = 1.0
        self.av = (float(spec["artificialViscosityAlpha"]), float(spec["artificialViscosityBeta"]))
        self.lap_mode = 0 if spec["viscosityLaplacian"] == "brookshaw" else 1
        lonely = int((solid & ~ok).sum())
        if lonely:
            self.notes.append(f"{lonely} solid particles have fewer than {d} independent "
                              "reference neighbours and no elastic forces")
        quad = int((order[solid] == 2).sum())
        self.notes.append(f"{self.name} solid: {int(self.active.sum())} active particles, "
                          f"{table.nnz // 2} bonds, {quad} with second-order gradients; no "
                          "neighbour search for bonded pairs")

    def stress(self, state, generic: bool = False) -> None:
        """Pass 1: ``F``, ``R``, ``P`` (and ``C`` for the hourglass control) of every active
        particle, and the per-bond forces ``z`` (``generic``: the reference loops of this module
        instead of the unrolled ``solid_kernels``, without ``z``)."""
        t = self.table
        if generic:
            _corotated_stress(state.x, self.V, t.start, t.j, t.fields["g"], self.active,
                              state.material, self.lam, self.mu, self.F, self.R, self.P,
                              self.work, t.fields["h"], self.Cq, self.with_c)
            return
        args = (state.x, state.x0, self.V, t.start, t.j, t.fields["g"], t.fields["c"],
                self.active, state.material, self.lam, self.mu, self.kappa, self.F, self.R,
                self.P)
        if state.dim == 2:
            SK.stress2(*args, t.fields["h"], self.Cq, self.with_c, self.z)
        else:
            SK.stress3(*args, self.work, t.fields["h"], self.Cq, self.with_c, self.z)

    def forces(self, state, generic: bool = False) -> None:
        """Add the bonded-pair accelerations to ``state.a`` (pass 1 and pass 2)."""
        self.stress(state, generic)
        t = self.table
        kl = self.solver.kernel_codes[2]
        if generic:
            _bond_forces(state.x, state.v, state.x0, state.m, self.V, t.start, t.j,
                         t.fields["g"], t.fields["gt"], t.fields["c"], self.free, self.active,
                         state.material, self.F, self.P, self.kappa, self.av[0], self.av[1],
                         self.cs, self.rho0, self.visc, self.solver.kernel_codes[1], kl,
                         self.lap_mode, self.H, self.Cq, self.with_c, state.a)
            return
        SK.gather(state.x, state.v, state.x0, state.m, self.V, t.start, t.j, self.rev, self.z,
                  t.fields["c"], self.free, self.active, state.material, self.av[0],
                  self.av[1], self.cs, self.rho0, self.visc, kl, self.lap_mode, self.H,
                  self.damp, state.a)

    def energy(self, state) -> dict:
        self.stress(state)
        t = self.table
        out = np.zeros((state.n, 2))
        _corotated_energy(state.x, state.x0, self.V, t.start, t.j, t.fields["c"], self.active,
                          state.material, self.lam, self.mu, self.F, self.R, self.kappa,
                          self.Cq, self.with_c, out)
        return {"elastic": float(out[:, 0].sum()), "hourglass": float(out[:, 1].sum())}


def _updated_lagrangian(*args, **kwargs):
    from chipsim.solvers.sph.ul_solid import UpdatedLagrangianSolid
    return UpdatedLagrangianSolid(*args, **kwargs)


def _seed(*args, **kwargs):
    from chipsim.solvers.sph.seed_solid import SeedSolid
    return SeedSolid(*args, **kwargs)


#: sphSolidModel value -> model class (or factory)
SOLID_MODELS = {
    "corotated": CorotatedSolid,
    "seed": _seed,
    "updated-lagrangian": _updated_lagrangian,
}


def make_solid_model(name, solver, state, spec, solid, resume) -> SolidModel:
    try:
        factory = SOLID_MODELS[name]
    except KeyError:
        raise ProjectError(f"unknown solid model '{name}'; known: {', '.join(SOLID_MODELS)}",
                           key="sphSolidModel") from None
    return factory(solver, state, spec, solid, resume)
