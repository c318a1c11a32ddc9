"""Simulation: the public API. Owns the State and a Solver and runs the step loop.

    sim = Simulation.from_file("projects/default.json")
    sim.run(until=1e-3)
    sim.save("out/state.h5")
    sim2 = Simulation.load("out/state.h5")     # continues bit-identically

See ``chipsim.solvers.base`` for the leapfrog step.

The blow-up detector (every front end: ``Simulation.step`` runs it every
``FINITE_CHECK_EVERY`` steps, ``run`` also at its end) raises ``BlowUpError`` (a
``SimulationError``; ``chipsim run`` exits with code 3, a sweep marks the run "unstable", the
GUI worker stops) on the first of

1. a non-finite position (``check_finite``);
2. a free particle moving more than ``BLOWUP_DIAMETERS_PER_STEP`` of its diameters in one step
   (``check_finite``): an explicit step that is stable keeps every particle within a fraction
   of a spacing per step (the CFL condition, Courant, Friedrichs and Lewy 1928);
3. energy growth that nothing paid for (``check_energy``, every ``FINITE_CHECK_EVERY`` steps
   only, so that the check never changes when a solver evaluates its energy):

       E(t) - E(0) > ENERGY_GROWTH_LIMIT * (E_s + W(t) + E_in(t))

   with ``E`` the solver's total energy (kinetic, potential, elastic, contact, fluid, the
   rigid surfaces' work, ...; conserved by the leapfrog scheme up to dissipation and a bounded
   oscillating error: Verlet 1967; Hairer, Lubich and Wanner, Geometric Numerical Integration,
   2nd ed. 2006, ch. IX), ``E_s`` the energy scale of the scene
   (``chipsim.batch.metrics.energy_scale``: the initial energy components plus
   ``M (g H + v_ref^2 / 2)``), ``W(t) = sum_steps sum_b |F_b . v_b| dt`` an upper bound on the
   work the moving fixed bodies ``b`` (tools, punches) did, from the force on each
   (``Solver.body_forces``) and its prescribed mean velocity ``v_b`` after every step, and
   ``E_in(t)`` the energy the model itself put in (``Solver.energy_input``: MCA links form at
   ``r_min`` above their potential's minimum). A run that is stable keeps
   ``E(t) - E(0) <= W + E_in`` up to that oscillating error: measured, at most 0.96 of
   ``E_s + W + E_in`` in the tests and the shipped projects, except the seed's MCA collisions
   in every step of an overlap (``mcaCollisions: "always"``, which feeds energy in by design:
   5.4 after 1000 steps of the cube at rest); a numerical instability grows the energy
   exponentially, by orders of magnitude within a few hundred steps (the seed's cube at rest,
   stable bound 1.35e-7 s, at step 100: 25 with stepTime 5e-6 s, 31 with 3e-6 s, 16 with
   2e-6 s). ``ENERGY_GROWTH_LIMIT = 10`` separates the two. Where the work is unknown the
   energy rule is off, with a note: the force on a moving fixed body is not reported, or a
   body has moving fixed particles and free ones (a bar pulled at a fixed end layer: the force
   on those particles is no body force). The baseline ``E(0)`` is taken at the first step of a
   new run (after what its caller set up) and at the first check after a resume.

A sweep's ``energyGrowthLimit`` (``chipsim.batch.metrics``, default 10) bounds the same
quotient every ``seriesIntervall`` steps (``Simulation.energy_put_in`` is ``W + E_in``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from chipsim import __version__
from chipsim.errors import SimulationError
from chipsim.project import ProjectSpec, load_project, parse_project
from chipsim.solvers.registry import solver_for

#: check positions for NaN/inf and speeds for a blow-up every this many steps (and at the end
#: of each run call)
FINITE_CHECK_EVERY = 100

#: a particle that moves more than this many particle diameters in one step has blown up: an
#: explicit step that is stable keeps every particle within a fraction of a spacing per step
#: (the CFL condition), and contact and neighbour search assume it
BLOWUP_DIAMETERS_PER_STEP = 5.0

#: the total energy may grow by at most this many times the scene's energy scale plus the
#: energy put in (the work of its moving fixed bodies, the model's own input; module docstring)
ENERGY_GROWTH_LIMIT = 10.0

_HINT = "try a smaller stepTime or timeStepMode \"auto\""


class BlowUpError(SimulationError):
    """The run blew up (the detector of the module docstring); ``chipsim run`` exits with 3."""

    exit_code = 3


def _planned_bodies(spec, state) -> list:
    """The bodies of a state that came without them (an older state file, a hand-made state):
    the project's scene re-planned (``chipsim.generator.scenes.bodies_from_plan``, plan ``k``
    is state body ``k``); none where the project has no scene to plan."""
    from chipsim.generator.scenes import bodies_from_plan
    try:
        return bodies_from_plan(spec, state)
    except Exception:                               # noqa: BLE001 - a state without a scene
        return []


class Simulation:
    """A scene in time: ``state`` (arrays), ``solver``, ``spec`` (the validated project)."""

    def __init__(self, spec: ProjectSpec, state, bodies=None, resume: bool = False,
                 solver: str | None = None):
        self.spec = spec
        self.state = state
        # the scene's bodies with their shapes (Scene.bodies, or the state file's); the
        # solvers take the rigid surfaces from them
        self.bodies = list(bodies) if bodies else _planned_bodies(spec, state)
        self.solver_name, cls, note = solver_for(spec, solver)
        self.solver = cls()
        self.solver.bodies = self.bodies
        self.solver.init(state, spec, resume=resume)
        self.notes = ([note] if note else []) + list(self.solver.notes) + list(spec.warnings)
        self._dt_warned = False
        self._energy0 = None
        self._movers = {}
        #: the last and the largest energy growth of ``check_energy`` (NaN before a baseline)
        self.energy_growth = self.energy_growth_peak = math.nan
        if not resume:
            self.solver.pre_step(state)
            self.solver.step(state)
            state.dt = self._next_dt()
        # a new run takes the baseline at its first step (after what a caller set up), a
        # resumed one at its first check
        self._baseline_due = not resume

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def from_spec(cls, spec: ProjectSpec, force: bool = False,
                  solver: str | None = None) -> Simulation:
        """Build the scene and its solver. ``solver`` picks a registered solver by name
        (default: the one of the sceneType's method, e.g. "MCA")."""
        from chipsim.generator.scenes import build_scene
        scene = build_scene(spec, force=force)
        return cls(spec, scene.state, bodies=scene.bodies, solver=solver)

    @classmethod
    def from_file(cls, path, force: bool = False, solver: str | None = None) -> Simulation:
        return cls.from_spec(load_project(path), force=force, solver=solver)

    @classmethod
    def from_dict(cls, data: dict, source: str | None = None, force: bool = False,
                  solver: str | None = None) -> Simulation:
        return cls.from_spec(parse_project(data, source=source), force=force, solver=solver)

    # --- properties ---------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.state.time

    @property
    def dt(self) -> float:
        return self.state.dt

    @property
    def steps(self) -> int:
        return self.state.step

    def energy(self) -> dict:
        """Energies in joules (kinetic, gravitational, elastic, ..., total)."""
        return self.solver.energy(self.state)

    # --- bodies and the forces on them ----------------------------------------------------------

    def _body_table(self) -> tuple[list[str], list[str]]:
        """(names, roles) by state body index, from the scene's bodies (``self.bodies``);
        names made unique (``tool``, ``tool2``)."""
        cached = getattr(self, "_bodies_cache", None)
        if cached is not None:
            return cached
        nbody = int(self.state.body.max()) + 1 if self.state.n else 0
        raw = [(b.name, b.role) for b in self.bodies]
        if len(raw) < nbody:
            raw += [(f"body{k}", "body") for k in range(len(raw), nbody)]
        names, seen = [], set()
        for name, _role in raw:
            base, k = name, 1
            while name in seen:
                k += 1
                name = f"{base}{k}"
            seen.add(name)
            names.append(name)
        self._bodies_cache = (names, [r for _n, r in raw])
        return self._bodies_cache

    @property
    def body_names(self) -> list[str]:
        """Name of every body by state body index (``bodies`` of the project, or the scene
        builder's: ``workpiece``, ``tool``, ``floor``, ...)."""
        return self._body_table()[0]

    @property
    def fixed_bodies(self) -> list[int]:
        """State body indices of the fixed or rigid bodies: every particle fixed (or a boundary
        particle). These get ``force_<name>_*`` columns in ``series.csv``."""
        cached = getattr(self, "_fixed_cache", None)
        if cached is None:
            st = self.state
            held = st.fixed | st.boundary
            cached = [int(b) for b in (np.unique(st.body) if st.n else [])
                      if held[st.body == b].all()]
            self._fixed_cache = cached
        return cached

    @property
    def tool_body(self) -> int | None:
        """State body index of the body with role "tool", or None."""
        roles = self._body_table()[1]
        return next((k for k, r in enumerate(roles) if r == "tool"), None)

    def body_forces(self) -> dict[str, np.ndarray]:
        """Force on every fixed or rigid body [N] (3,) by body name, from the last force
        evaluation (``Solver.body_forces``, the one way to read it); NaN where the solver does
        not account for a body. 2D: per metre of depth."""
        got = self.solver.body_forces(self.state)
        names = self.body_names
        nan = np.full(3, math.nan)
        return {names[b]: np.asarray(got.get(b, nan), np.float64) for b in self.fixed_bodies}

    def tool_force(self) -> np.ndarray | None:
        """Force on the tool [N] (3,) (``body_forces``), NaN when the solver does not report
        it; None when the scene has no tool."""
        b = self.tool_body
        if b is None:
            return None
        f = self.solver.body_forces(self.state).get(b)
        return np.full(3, math.nan) if f is None else np.asarray(f, np.float64)

    def reached(self, until: float | None) -> bool:
        """The next step would overshoot ``until`` [s] by more than half a step (the end rule
        of every front end); False when ``until`` is None."""
        return until is not None and self.state.time + 0.5 * self.state.dt >= until

    # --- stepping -----------------------------------------------------------------------------

    def _next_dt(self) -> float:
        stable = self.solver.stable_dt(self.state)
        step_time = self.spec["stepTime"]
        if self.spec["timeStepMode"] == "fixed":
            if step_time > stable and not self._dt_warned:
                self._dt_warned = True
                self.notes.append(f"warning: stepTime {step_time:g} s is above the stability "
                                  f"bound {stable:.3g} s (the automatic step, with "
                                  f"courantNumber {self.spec['courantNumber']:g}; timeStepMode "
                                  f"fixed): the run may blow up")
            return step_time
        return stable if math.isfinite(stable) else step_time

    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps (kick-drift-kick leapfrog: ``Solver.advance``), then ``sync``
        the state for its readers."""
        if n > 0 and self._baseline_due:
            self._baseline_due = False
            self._energy_baseline()
        if n > 0:
            self.solver.advance(self.state, n, self._after_step)
        self.solver.sync(self.state)

    def _after_step(self, dt: float) -> None:
        """What follows every step of ``Solver.advance``: the work of the moving bodies, the
        blow-up checks every ``FINITE_CHECK_EVERY`` steps, the next step into ``state.dt``."""
        s = self.state
        if self._movers:
            self._add_work(dt)
        if s.step % FINITE_CHECK_EVERY == 0:
            self.solver.sync(s)
            self.check_finite()
            self.check_energy()
        s.dt = self._next_dt()

    def run(self, until: float | None = None, steps: int | None = None, callback=None,
            recorders=()) -> int:
        """Step until simulated time ``until`` [s] or for ``steps`` steps, whichever comes first
        (neither: to the project's ``maxSimulationTime``).

        ``recorders``: ``chipsim.recorders`` objects (or a ``Recorders`` group) that see the
        run: ``start`` before the first step, ``after_step`` after each (a ``Stop`` it returns
        ends the run: ``self.stop``), ``finish`` at the end, also when a step raised; their
        merged dicts are ``self.summary``. ``callback(sim)`` is called after every step;
        returning True stops the run. Returns the number of steps taken.
        """
        from chipsim.recorders.base import Recorders
        group = recorders if isinstance(recorders, Recorders) else Recorders(recorders)
        if until is None and steps is None:
            until = self.spec["maxSimulationTime"]
        self.stop = None
        self.summary = {}
        taken = 0
        if not group.started:
            group.start(self)
        try:
            while True:
                if steps is not None and taken >= steps:
                    break
                if until is not None and self.reached(until):
                    break
                self.step()
                taken += 1
                if group.items:
                    stop = group.after_step(self)
                    if stop is not None:
                        self.stop = stop
                        break
                if callback is not None and callback(self):
                    break
            self.check_finite()
        finally:
            self.summary = group.finish(self)
        return taken

    def check_finite(self) -> None:
        """Raise SimulationError naming the first particle with a non-finite position, or the
        fastest particle when it moves more than ``BLOWUP_DIAMETERS_PER_STEP`` of its
        diameters in one step (a run that blew up with speeds still finite, e.g. 2e19 m/s)."""
        st = self.state
        x = st.x
        ok = np.isfinite(x).all(axis=1)
        hint = _HINT
        if not ok.all():
            i = int(np.argmin(ok))
            raise BlowUpError(
                f"the run blew up at step {st.step} (t = {st.time:.6g} s): "
                f"particle {i} (id {int(st.id[i])}) has position {x[i].tolist()}; {hint}")
        if st.n == 0 or not st.dt > 0.0:
            return
        free = ~st.fixed.astype(bool)
        if not free.any():
            return
        v2 = np.einsum("ij,ij->i", st.v, st.v)
        v2[~free] = 0.0
        i = int(np.argmax(v2))
        speed = math.sqrt(float(v2[i]))
        size = 2.0 * float(st.radius[i])
        if size > 0.0 and not speed * st.dt <= BLOWUP_DIAMETERS_PER_STEP * size:
            raise BlowUpError(
                f"the run blew up at step {st.step} (t = {st.time:.6g} s): particle {i} "
                f"(id {int(st.id[i])}) moves at {speed:.3g} m/s, {speed * st.dt / size:.3g} "
                f"particle diameters per step (dt {st.dt:.3g} s); {hint}")

    def _energy_baseline(self) -> None:
        """``E(0)``, ``E_s`` and the moving fixed bodies' velocities for ``check_energy``."""
        from chipsim.batch.metrics import energy_scale
        st = self.state
        e0 = self.solver.energy(st)
        total = float(e0.get("total", math.nan))
        if not math.isfinite(total):
            return
        gmax = max((abs(m.gravity) for m in self.spec.materials.values()), default=0.0)
        self._energy0 = total
        self._energy_scale = energy_scale(e0, st, gmax)
        self.energy_growth = self.energy_growth_peak = 0.0
        self._work = 0.0
        self._input0 = self.solver.energy_input(st)
        self._movers = {}
        moving = st.fixed & np.any(st.v != 0.0, axis=1)
        held = st.fixed | st.boundary
        for b in np.unique(st.body[moving]).tolist():
            mine = st.body == b
            if not held[mine].all():
                # moving fixed particles of a body that also has free ones (a pulled end, a
                # moving clamp): the force on them is no body force, their work is unknown
                self._energy0 = math.nan
                self.energy_growth = math.nan
                self._movers = {}
                self.notes.append(f"body {self.body_names[b]} has moving fixed particles "
                                  "and free ones: the blow-up detector checks no energy "
                                  "growth (their work is not counted)")
                return
            vb = st.v[mine].mean(axis=0)
            self._movers[int(b)] = np.pad(vb, (0, 3 - vb.size))

    @property
    def energy_put_in(self) -> float:
        """``W + E_in`` [J] since the detector's baseline (module docstring): the work of the
        moving fixed bodies and the model's own input; 0 before the baseline and where the
        work is unknown."""
        if self._energy0 is None or not math.isfinite(self._energy0):
            return 0.0
        return self._work + (self.solver.energy_input(self.state) - self._input0)

    def _add_work(self, dt: float) -> None:
        """``W += sum_b |F_b . v_b| dt`` over the moving fixed bodies after a step (the force
        of the step's force evaluation); a body whose force is not reported turns the energy
        rule off, with a note."""
        got = self.solver.body_forces(self.state)
        for b, vb in self._movers.items():
            f = got.get(b)
            if f is None or not np.isfinite(f).all():
                self._energy0 = math.nan              # the work is unknown: the rule is off
                self.energy_growth = math.nan
                self._movers = {}
                self.notes.append(f"the force on the moving body {self.body_names[b]} is not "
                                  "reported: the blow-up detector checks no energy growth")
                return
            self._work += abs(float(f[0] * vb[0] + f[1] * vb[1] + f[2] * vb[2])) * dt

    def check_energy(self) -> None:
        """Raise ``BlowUpError`` when the total energy grew beyond ``ENERGY_GROWTH_LIMIT``
        times the energy scale plus the work of the moving fixed bodies (module docstring);
        the first call after a resume takes the baseline."""
        if self._energy0 is None:
            self._energy_baseline()
            return
        st = self.state
        if not math.isfinite(self._energy0):
            return
        e = self.solver.energy(st)
        total = float(e.get("total", math.nan))
        put_in = self.energy_put_in
        allowed = self._energy_scale + put_in
        growth = (total - self._energy0) / allowed
        self.energy_growth = growth
        self.energy_growth_peak = max(self.energy_growth_peak, growth)
        if not growth <= ENERGY_GROWTH_LIMIT:              # NaN too
            raise BlowUpError(
                f"the run blew up at step {st.step} (t = {st.time:.6g} s): the total energy "
                f"grew from {self._energy0:.4g} J to {total:.4g} J, {growth:.3g} times the "
                f"energy scale {self._energy_scale:.3g} J plus the {put_in:.3g} J put in "
                f"(limit {ENERGY_GROWTH_LIMIT:g}); {_HINT}")

    # --- state files --------------------------------------------------------------------------

    def save(self, path) -> Path:
        """Write the full state (arrays, pair state, time, step, dt, project) atomically."""
        from chipsim.io.hdf5_state import save_state
        meta = {"solver": self.solver_name, "chipsim_version": __version__}
        save_state(path, self.state, self.spec.to_dict(), meta,
                   bodies=[b.to_json() for b in self.bodies])
        return Path(path)

    @classmethod
    def load(cls, path) -> Simulation:
        """Resume from a state file; continuing gives the same arrays as an unbroken run."""
        from chipsim.generator.scenes import BodyInfo
        from chipsim.io.hdf5_state import load_state
        state, spec_dict, meta, saved = load_state(path, with_bodies=True)
        spec = parse_project(spec_dict, source=str(path))
        # the bodies with their geometry as saved; a file written before it kept them:
        # re-planned from its project (_planned_bodies)
        bodies = [BodyInfo.from_json(b, dim=spec.dim) for b in saved] if saved else None
        return cls(spec, state, bodies=bodies, resume=True, solver=meta.get("solver"))
