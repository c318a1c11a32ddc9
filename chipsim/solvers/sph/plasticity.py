"""Material models for SPH metal plasticity: flow stress, J2 radial return, equation of state,
Johnson-Cook damage and plastic heating. All point functions are numba ``@njit`` kernels on
float64 scalars and 3x3 arrays; SI units throughout (Pa, K, J/kg, m/s, 1/s).

Per-material parameters travel as one float64 row ``prm[k]`` of ``MaterialArrays.prm``
(columns below) with integer model codes ``flow[k]`` and ``eos[k]``, built once from the
project by ``material_model_arrays(spec, material_names)``.

Flow stress models (``flow_stress``), equivalent plastic strain eps_p [-], its rate
eps_dot_p [1/s], temperature T [K]:

    FLOW_ELASTIC   no yield                                       (sigma_y = inf)
    FLOW_PERFECT   sigma_y = A                                    (von Mises, perfectly plastic)
    FLOW_LINEAR    sigma_y = A + H eps_p                          (linear isotropic hardening)
    FLOW_JC        sigma_y = (A + B eps_p^n) (1 + C ln eps_dot*) (1 - T*^m)
                   eps_dot* = max(eps_dot_p / epsDot0, 1),  T* = (T - Troom)/(Tmelt - Troom)
                   clipped to [0, 1]   (Johnson & Cook 1983, Proc. 7th Int. Symp. Ballistics,
                   The Hague, 541-547; T* = 0 when Tmelt <= Troom: no thermal softening)

``H`` (column H_LIN) is the plastic hardening modulus d sigma_y / d eps_p [Pa] (not the tangent
modulus E_t of the uniaxial curve: H = E E_t / (E - E_t)). For FLOW_PERFECT and FLOW_LINEAR the
yield stress is in column J_A.

J2 radial return (``radial_return``; Wilkins 1964, "Calculation of elastic-plastic flow",
Methods Comput. Phys. 3; Simo & Hughes 1998, "Computational Inelasticity", box 3.2): with the
trial deviatoric stress s_tr and q_tr = sqrt(3/2 s_tr : s_tr) the plastic increment
d = Delta eps_p solves the consistency condition

    g(d) = q_tr - 3 G d - sigma_y(eps_p + d, d / dt, T) = 0

and the stress returns radially, s = (1 - 3 G d / q_tr) s_tr. For FLOW_PERFECT and FLOW_LINEAR
the solution is closed form, d = (q_tr - sigma_y(eps_p)) / (3 G + H), exact to round-off; for
FLOW_JC a bracketed Newton iteration in u = ln d on (0, (q_tr - sigma_y(eps_p, 0, T)) / (3 G)]:
g is decreasing and concave in u there, so Newton from the upper end converges monotonically,
also for n < 1, where d(eps^n)/d eps is infinite at eps = 0 (a root at d ~ 1e-50 is found in
~20 iterations), and for the rate term C ln(d / (dt epsDot0)).

Equation of state (``pressure``; p positive in compression, mu = rho / rho0 - 1):

    EOS_LINEAR          p = K mu
    EOS_MIE_GRUNEISEN   p = rho0 c0^2 mu [1 + (1 - gamma0 / 2) mu] / [1 - (s - 1) mu]^2
                            + gamma0 rho0 e                        (mu >= 0)
                        p = rho0 c0^2 mu + gamma0 rho0 e            (mu < 0)

the Mie-Grueneisen form with the linear Us-up shock Hugoniot (Us = c0 + s up) as reference curve
and gamma rho = gamma0 rho0: LS-DYNA Keyword User's Manual vol. II, *EOS_GRUNEISEN (EOS 4) with
a = S2 = S3 = 0; equivalently p = p_H(mu) + gamma0 rho0 (e - e_H(mu)) with the Hugoniot
p_H = rho0 c0^2 mu (1 + mu) / (1 - (s - 1) mu)^2 and e_H = p_H mu / (2 rho0 (1 + mu))
(Rankine-Hugoniot energy jump from p = e = 0). e is the specific internal energy [J/kg]. The
denominator is floored at MG_DENOMINATOR_MIN (compression beyond mu = 0.9 / (s - 1), far outside
the shock range the fit holds for).

Johnson-Cook damage (``failure_strain``; Johnson & Cook 1985, Eng. Fract. Mech. 21(1) 31-48):

    eps_f = (D1 + D2 exp(D3 eta)) (1 + D4 ln eps_dot*) (1 + D5 T*),   eta = sigma_m / sigma_eq

with damage D = sum Delta eps_p / eps_f, failure at D >= 1. D1 = D2 = 0 means no damage (inf).
Damage accumulates only where eta > damageCutoff (``damage_accumulates``): Bao & Wierzbicki
(2005, Eng. Fract. Mech. 72, 1049-1069, "On the cut-off value of negative triaxiality for
fracture") found no ductile fracture below eta = -1/3 in upsetting tests, where the exponential
of the Johnson-Cook fit still gives a finite eps_f; -1/3 is the default. Without it the
rake-face layer of a cut (eta -0.6 to -1.1 under the tool's pressure, eps_p above 10) fails and
carries no shear, and the thrust falls over the cut (README, orthogonal cutting).

Plastic heating (``plastic_heating``; Taylor & Quinney 1934): dT = chi sigma_y d eps_p / (rho cp).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from chipsim.errors import ProjectError

# ---- columns of a parameter row --------------------------------------------------------------
J_A = 0          # Johnson-Cook A, or the yield stress of FLOW_PERFECT / FLOW_LINEAR [Pa]
J_B = 1          # Johnson-Cook B [Pa]
J_N = 2          # Johnson-Cook n [-]
J_C = 3          # Johnson-Cook C [-]
J_M = 4          # Johnson-Cook m [-]
J_EPSDOT0 = 5    # reference strain rate [1/s]
J_TROOM = 6      # room (reference) temperature [K]
J_TMELT = 7      # melting temperature [K]
H_LIN = 8        # linear hardening modulus d sigma_y / d eps_p [Pa]
D_1 = 9          # Johnson-Cook damage D1..D5 [-]
D_2 = 10
D_3 = 11
D_4 = 12
D_5 = 13
T_CP = 14        # specific heat [J/(kg K)]
T_CHI = 15       # Taylor-Quinney factor [-]
T_COND = 16      # heat conductivity [W/(m K)]
T_INIT = 17      # initial temperature [K]
E_C0 = 18        # Mie-Grueneisen bulk sound speed c0 [m/s]
E_S = 19         # Hugoniot slope s [-]
E_GAMMA = 20     # Grueneisen gamma0 [-]
D_CUT = 21       # triaxiality cut-off of the damage [-]
NPRM = 22

# ---- model codes -----------------------------------------------------------------------------
FLOW_ELASTIC = 0
FLOW_PERFECT = 1
FLOW_LINEAR = 2
FLOW_JC = 3
EOS_LINEAR = 0
EOS_MIE_GRUNEISEN = 1

#: project-file model names -> codes
FLOW_MODELS = {"elastic": FLOW_ELASTIC, "perfectly-plastic": FLOW_PERFECT,
               "linear-hardening": FLOW_LINEAR, "johnson-cook": FLOW_JC}
EOS_MODELS = {"linear": EOS_LINEAR, "mie-gruneisen": EOS_MIE_GRUNEISEN}

#: floor of the Mie-Grueneisen denominator 1 - (s - 1) mu
MG_DENOMINATOR_MIN = 0.1
#: smallest failure strain returned (a JC fit can go negative at high triaxiality)
EPS_F_MIN = 1e-6
#: Newton iteration of the radial return: tolerance on |d ln d| and on the relative residual
RR_TOL = 1e-15
RR_MAXIT = 100


# ----------------------------------------------------------------------------------------------
# flow stress
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def homologous_temperature(prm, T):
    """T* = (T - Troom) / (Tmelt - Troom) clipped to [0, 1]; 0 when Tmelt <= Troom [-]."""
    tr = prm[J_TROOM]
    tm = prm[J_TMELT]
    if tm <= tr:
        return 0.0
    ts = (T - tr) / (tm - tr)
    if ts < 0.0:
        return 0.0
    if ts > 1.0:
        return 1.0
    return ts


@njit(cache=True, inline="always")
def _jc_rate_factor(prm, eps_dot_p):
    """1 + C ln(max(eps_dot_p / epsDot0, 1)) [-] (Johnson & Cook 1983)."""
    r = eps_dot_p / prm[J_EPSDOT0]
    if r <= 1.0:
        return 1.0
    return 1.0 + prm[J_C] * math.log(r)


@njit(cache=True, inline="always")
def _jc_thermal_factor(prm, T):
    """1 - T*^m [-] (Johnson & Cook 1983)."""
    ts = homologous_temperature(prm, T)
    if ts <= 0.0:
        return 1.0
    return 1.0 - ts ** prm[J_M]


@njit(cache=True, inline="always")
def _jc_strain_term(prm, eps_p):
    """A + B eps_p^n [Pa] (eps_p <= 0 gives A)."""
    if eps_p <= 0.0:
        return prm[J_A]
    return prm[J_A] + prm[J_B] * eps_p ** prm[J_N]


@njit(cache=True)
def flow_stress(model, prm, eps_p, eps_dot_p, T):
    """Yield stress sigma_y [Pa] of model ``model`` at equivalent plastic strain eps_p [-],
    plastic strain rate eps_dot_p [1/s] and temperature T [K] (module docstring for the laws).
    FLOW_ELASTIC returns inf."""
    if model == FLOW_PERFECT:
        return prm[J_A]
    if model == FLOW_LINEAR:
        return prm[J_A] + prm[H_LIN] * eps_p
    if model == FLOW_JC:
        return (_jc_strain_term(prm, eps_p) * _jc_rate_factor(prm, eps_dot_p)
                * _jc_thermal_factor(prm, T))
    return np.inf


# ----------------------------------------------------------------------------------------------
# radial return
# ----------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def von_mises(s):
    """Equivalent (von Mises) stress sqrt(3/2 s:s) [Pa] of a 3x3 deviator s."""
    acc = 0.0
    for a in range(3):
        for b in range(3):
            acc += s[a, b] * s[a, b]
    return math.sqrt(1.5 * acc)


@njit(cache=True, inline="always")
def _jc_residual(prm, q_tr, G3, eps_p, d, dt, ft):
    """g(d) = q_tr - 3 G d - sigma_y(eps_p + d, d/dt, T) and d * dg/dd = dg/du (u = ln d), for
    d > 0 (where every derivative is finite, also for n < 1 at eps_p = 0); ``ft`` the thermal
    factor ``1 - T*^m`` of the step (one power per iteration: ``e^(n-1) = e^n / e``)."""
    e = eps_p + d
    rate = d / dt if dt > 0.0 else 0.0
    en = e ** prm[J_N]
    fs = prm[J_A] + prm[J_B] * en
    fr = _jc_rate_factor(prm, rate)
    g = q_tr - G3 * d - fs * fr * ft
    d_dfs = prm[J_B] * prm[J_N] * (en / e) * d                       # d * d(fs)/dd
    d_dfr = prm[J_C] if (dt > 0.0 and rate > prm[J_EPSDOT0]) else 0.0   # d * d(fr)/dd
    dg_du = -G3 * d - (d_dfs * fr + fs * d_dfr) * ft
    return g, dg_du


@njit(cache=True)
def plastic_increment(q_tr, G, model, prm, eps_p, dt, T, guess=0.0):
    """The plastic strain increment d = Delta eps_p >= 0 of ``radial_return`` for a trial
    deviator of von Mises stress ``q_tr`` [Pa] (arguments as there): 0 when the trial state is
    elastic or the model is FLOW_ELASTIC; the returned deviator is ``s_tr`` times
    ``max(1 - 3 G d / q_tr, 0)``. Scalar arguments only, for compiled callers that keep the
    stress in registers. ``guess``: a start for the Johnson-Cook iteration (the particle's
    increment of the last step, ``eps_dot dt``; 0: none), used when it lies inside the bracket.
    A particle that keeps flowing converges from it in two or three iterations instead of six
    to ten from the bracket end, to the same tolerance."""
    if model == FLOW_ELASTIC:
        return 0.0
    sy0 = flow_stress(model, prm, eps_p, 0.0, T)
    f = q_tr - sy0
    if f <= 0.0 or q_tr <= 0.0:
        return 0.0
    G3 = 3.0 * G
    if model == FLOW_PERFECT:
        d = f / G3
    elif model == FLOW_LINEAR:
        d = f / (G3 + prm[H_LIN])
    else:
        # Newton on u = ln d in the bracket [lo, hi], hi = f / (3 G), where g(hi) =
        # sigma_y(eps_p) - sigma_y(eps_p + hi, hi/dt, T) <= 0. g(u) is decreasing and concave
        # (the JC strain, rate and their product terms are convex in u): from the upper end
        # the iterates decrease monotonically onto the root; from a start below the root the
        # first iterate lands above it and they decrease from there. Geometric bisection is
        # the safeguard against round-off.
        ft = _jc_thermal_factor(prm, T)
        lo = 0.0
        top = f / G3
        hi = top
        d = guess if (guess > 0.0 and guess < top) else top
        g, dg = _jc_residual(prm, q_tr, G3, eps_p, d, dt, ft)
        if d == top and g >= 0.0:
            return top          # no hardening over the bracket (T >= Tmelt): zero stress
        for _ in range(RR_MAXIT):
            if g == 0.0:
                break
            if g > 0.0:
                lo = d
            else:
                hi = d
            du = -g / dg if dg < 0.0 else -1.0
            dn = d * math.exp(du)
            if not (dn > lo and dn < hi):
                if dn >= hi and hi == top and d != top:
                    dn = top    # the bracket end was never evaluated: try it
                else:
                    dn = math.sqrt(lo * hi) if lo > 0.0 else 0.5 * hi
                du = math.log(dn / d)
            d = dn
            g, dg = _jc_residual(prm, q_tr, G3, eps_p, d, dt, ft)
            if d == top and g >= 0.0:
                return top
            if abs(du) <= RR_TOL or abs(g) <= RR_TOL * q_tr:
                break
    return d


@njit(cache=True)
def radial_return(s, G, model, prm, eps_p, dt, T):
    """J2 radial return (Wilkins 1964; Simo & Hughes 1998 box 3.2) of the trial deviatoric
    stress ``s`` (3x3 [Pa], modified in place to the returned stress) with shear modulus G [Pa],
    flow model ``model``/``prm``, equivalent plastic strain eps_p [-] before the step, time step
    dt [s] (plastic strain rate d/dt for rate-dependent models) and temperature T [K].

    Returns the plastic strain increment d = Delta eps_p >= 0 solving
    q_tr - 3 G d = sigma_y(eps_p + d, d/dt, T), q_tr = sqrt(3/2 s:s); 0 with ``s`` unchanged when
    the trial state is elastic (q_tr <= sigma_y(eps_p, 0, T)) or the model is FLOW_ELASTIC.
    Closed form for FLOW_PERFECT / FLOW_LINEAR, bracketed Newton for FLOW_JC.
    """
    if model == FLOW_ELASTIC:
        return 0.0
    q_tr = von_mises(s)
    d = plastic_increment(q_tr, G, model, prm, eps_p, dt, T)
    if d == 0.0:
        return 0.0
    G3 = 3.0 * G
    scale = 1.0 - G3 * d / q_tr
    if scale < 0.0:
        scale = 0.0
    for a in range(3):
        for b in range(3):
            s[a, b] *= scale
    return d


# ----------------------------------------------------------------------------------------------
# equation of state
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def pressure(eos, prm, K, rho, rho0, e):
    """Pressure p [Pa] (positive in compression) from density rho [kg/m^3], reference density
    rho0 and specific internal energy e [J/kg]: EOS_LINEAR p = K (rho/rho0 - 1) with bulk
    modulus K [Pa]; EOS_MIE_GRUNEISEN with the linear Us-up Hugoniot (module docstring;
    LS-DYNA *EOS_GRUNEISEN with a = S2 = S3 = 0)."""
    mu = rho / rho0 - 1.0
    if eos != EOS_MIE_GRUNEISEN:
        return K * mu
    c0 = prm[E_C0]
    g0 = prm[E_GAMMA]
    rc2 = rho0 * c0 * c0
    if mu < 0.0:
        return rc2 * mu + g0 * rho0 * e
    den = 1.0 - (prm[E_S] - 1.0) * mu
    if den < MG_DENOMINATOR_MIN:
        den = MG_DENOMINATOR_MIN
    return rc2 * mu * (1.0 + (1.0 - 0.5 * g0) * mu) / (den * den) + g0 * rho0 * e


@njit(cache=True, inline="always")
def hugoniot_pressure(prm, rho0, mu):
    """Hugoniot pressure p_H = rho0 c0^2 mu (1 + mu) / (1 - (s - 1) mu)^2 [Pa] of the linear
    Us = c0 + s up shock fit (mu = rho/rho0 - 1 >= 0)."""
    den = 1.0 - (prm[E_S] - 1.0) * mu
    return rho0 * prm[E_C0] ** 2 * mu * (1.0 + mu) / (den * den)


@njit(cache=True, inline="always")
def hugoniot_energy(prm, rho0, mu):
    """Specific internal energy on the Hugoniot e_H = p_H (1/rho0 - 1/rho) / 2 [J/kg]
    (Rankine-Hugoniot from p = e = 0)."""
    return 0.5 * hugoniot_pressure(prm, rho0, mu) * mu / (rho0 * (1.0 + mu))


# ----------------------------------------------------------------------------------------------
# damage and heating
# ----------------------------------------------------------------------------------------------

@njit(cache=True)
def damage_accumulates(prm, triaxiality):
    """True where Johnson-Cook damage grows at stress triaxiality eta = sigma_m / sigma_eq [-]:
    eta above the material's cut-off (Bao & Wierzbicki 2005; module docstring)."""
    return triaxiality > prm[D_CUT]


@njit(cache=True)
def failure_strain(prm, triaxiality, eps_dot_p, T):
    """Johnson-Cook failure strain (Johnson & Cook 1985) [-] at stress triaxiality
    eta = sigma_m / sigma_eq [-], plastic strain rate eps_dot_p [1/s], temperature T [K]:
    (D1 + D2 exp(D3 eta)) (1 + D4 ln(max(eps_dot_p/epsDot0, 1))) (1 + D5 T*); inf when
    D1 = D2 = 0 (no damage); floored at EPS_F_MIN."""
    d1 = prm[D_1]
    d2 = prm[D_2]
    if d1 == 0.0 and d2 == 0.0:
        return np.inf
    r = eps_dot_p / prm[J_EPSDOT0]
    fr = 1.0
    if r > 1.0:
        fr = 1.0 + prm[D_4] * math.log(r)
    ef = (d1 + d2 * math.exp(prm[D_3] * triaxiality)) * fr \
        * (1.0 + prm[D_5] * homologous_temperature(prm, T))
    if ef < EPS_F_MIN:
        return EPS_F_MIN
    return ef


@njit(cache=True, inline="always")
def plastic_heating(prm, sigma_y, d_eps_p, rho):
    """Temperature rise dT = chi sigma_y d_eps_p / (rho cp) [K] of plastic work (Taylor &
    Quinney 1934; chi the Taylor-Quinney factor, cp [J/(kg K)]); 0 if cp = 0."""
    cp = prm[T_CP]
    if cp <= 0.0:
        return 0.0
    return prm[T_CHI] * sigma_y * d_eps_p / (rho * cp)


# ----------------------------------------------------------------------------------------------
# per-material arrays
# ----------------------------------------------------------------------------------------------

@dataclass
class MaterialArrays:
    """Per-material model data, row k = ``material_names[k]``: ``flow`` (nmat,) int64 flow model
    code, ``eos`` (nmat,) int64 EOS code, ``prm`` (nmat, NPRM) float64 parameter rows, ``G``
    shear modulus [Pa], ``K`` bulk modulus [Pa], ``rho0`` reference density [kg/m^3]."""

    names: list
    flow: np.ndarray
    eos: np.ndarray
    prm: np.ndarray
    G: np.ndarray
    K: np.ndarray
    rho0: np.ndarray


def bulk_modulus(m) -> float:
    """K = E / (3 (1 - 2 nu)) [Pa] of a solid; a fluid's viscosityStiffness (its bulk modulus)."""
    if getattr(m, "kind", "solid") == "fluid":
        return float(m.viscosityStiffness)
    nu = m.poissonRatio
    if nu >= 0.5:
        raise ProjectError(f"material '{m.name}': poissonRatio {nu:g} gives no finite bulk "
                           "modulus", "poissonRatioTable")
    return m.youngsModulus / (3.0 * (1.0 - 2.0 * nu))


def parameter_row(m) -> tuple[int, int, np.ndarray]:
    """(flow code, EOS code, parameter row) of a resolved ``materials.Material``."""
    g = lambda name, default=0.0: float(getattr(m, name, default))  # noqa: E731
    flow_name = getattr(m, "plasticityModel", "elastic")
    eos_name = getattr(m, "eosModel", "linear")
    if flow_name not in FLOW_MODELS:
        raise ProjectError(f"material '{m.name}': unknown plasticity model '{flow_name}'",
                           "plasticityTable")
    if eos_name not in EOS_MODELS:
        raise ProjectError(f"material '{m.name}': unknown equation of state '{eos_name}'",
                           "equationOfStateTable")
    flow = FLOW_MODELS[flow_name]
    eos = EOS_MODELS[eos_name]
    row = np.zeros(NPRM)
    row[J_A] = g("jcA")
    row[J_B] = g("jcB")
    row[J_N] = g("jcN", 1.0)
    row[J_C] = g("jcC")
    row[J_M] = g("jcM", 1.0)
    row[J_EPSDOT0] = g("jcEpsDot0", 1.0)
    row[J_TROOM] = g("jcTroom", 293.15)
    row[J_TMELT] = g("jcTmelt")
    if flow in (FLOW_PERFECT, FLOW_LINEAR):
        row[J_A] = g("yieldStress")
        row[H_LIN] = g("hardeningModulus") if flow == FLOW_LINEAR else 0.0
        if row[J_A] <= 0.0:
            raise ProjectError(f"material '{m.name}': model '{flow_name}' needs a yieldStress "
                               "greater than zero", "plasticityTable")
    if flow == FLOW_JC and row[J_A] <= 0.0:
        raise ProjectError(f"material '{m.name}': model 'johnson-cook' needs A greater than "
                           "zero (johnsonCookTable)", "johnsonCookTable")
    if row[J_EPSDOT0] <= 0.0:
        raise ProjectError(f"material '{m.name}': epsDot0 must be greater than zero",
                           "johnsonCookTable")
    row[D_1] = g("damageD1")
    row[D_2] = g("damageD2")
    row[D_3] = g("damageD3")
    row[D_4] = g("damageD4")
    row[D_5] = g("damageD5")
    row[D_CUT] = g("damageCutoff", -1.0 / 3.0)
    row[T_CP] = g("specificHeat")
    row[T_CHI] = g("taylorQuinney", 0.9)
    row[T_COND] = g("conductivity")
    row[T_INIT] = g("initialTemperature", 293.15)
    K = bulk_modulus(m)
    c0 = g("eosC0")
    if (c0 <= 0.0 or eos == EOS_LINEAR) and m.density > 0.0:
        # the linear EOS's bulk sound speed sqrt(K / rho0) (a material defined from a metal
        # with another E keeps the metal's Mie-Grueneisen c0, which is not its sound speed)
        c0 = math.sqrt(max(K, 0.0) / m.density)
    row[E_C0] = c0
    row[E_S] = g("eosS")
    row[E_GAMMA] = g("eosGamma0")
    return flow, eos, row


def material_model_arrays(spec, material_names) -> MaterialArrays:
    """Model codes and parameter rows of ``material_names`` (row k = name k; the order of the
    solver's ``state.material`` indices) from the resolved materials of ``spec``; with the
    project key ``ductileDamage`` false (the CUTTING default) every row has no damage
    (D1 = D2 = 0)."""
    names = list(material_names)
    n = len(names)
    flow = np.zeros(n, np.int64)
    eos = np.zeros(n, np.int64)
    prm = np.zeros((n, NPRM))
    G = np.zeros(n)
    K = np.zeros(n)
    rho0 = np.zeros(n)
    for k, name in enumerate(names):
        try:
            m = spec.materials[name]
        except KeyError:
            raise ProjectError(f"material '{name}' is not a material of this project") from None
        m = m.resolved() if getattr(m, "shearModulus", None) is None else m
        flow[k], eos[k], prm[k] = parameter_row(m)
        if not spec.values.get("ductileDamage", True):
            prm[k, D_1] = prm[k, D_2] = 0.0
        G[k] = float(m.shearModulus)
        K[k] = bulk_modulus(m)
        rho0[k] = float(m.density)
    return MaterialArrays(names=names, flow=flow, eos=eos, prm=np.ascontiguousarray(prm), G=G,
                          K=K, rho0=rho0)
