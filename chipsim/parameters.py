"""Every project-file key, declared once.

Each ``Param`` gives the key (the seed's spelling, user guide section 4), its type, unit, default,
bounds and a description. This one table drives validation and defaults in ``chipsim.project``
and the generated reference ``docs/project-files.md`` (``python -m chipsim.docs``).

Types: ``float``, ``int``, ``bool``, ``str``, ``enum`` (one of ``choices``), ``vec`` (3 numbers;
in 2D 2 or 3, z ignored), ``material`` (a material name), ``materialTable`` (entries
``{"material": M, "value": x}``), ``pairTable`` (``{"material1": A, "material2": B, "value": x}``),
``definitionTable`` (``{"material": M, "baseMaterial": B}``), ``bodies`` (list of body objects),
``modelTable`` (multi-field per-material entries ``{"material": M, field: value, ...}``, fields
in ``materials.MODEL_TABLES``).
A default of ``DERIVED`` is computed from other values; the description says how.
"""

from __future__ import annotations

from dataclasses import dataclass

from chipsim.materials import MATERIAL_TABLES, MODEL_TABLES, PAIR_TABLES

DERIVED = "derived"

SCENE_TYPES = ["SPH_BLOCK", "SPH_CUTTING", "SPH_BOUNDARY", "SPH_BODIES",
               "MCA_BLOCK", "MCA_CUTTING", "MCA_BOUNDARY", "MCA_BODIES"]


@dataclass(frozen=True)
class Param:
    key: str
    type: str
    unit: str
    default: object
    description: str
    # "all", "block", "cutting", "boundary", "bodies", "mca", "sph", "run"
    section: str
    minimum: float | None = None      # inclusive
    positive: bool = False            # strictly > 0 (every component for vectors)
    maximum: float | None = None
    choices: tuple = ()
    deprecated: str = ""              # non-empty: accepted, warned about with this text
    new: bool = False                 # not in the seed's user guide


def _mat_table(key: str, unit: str, text: str, **kw) -> Param:
    return Param(key, "materialTable", unit, "library", text, kw.pop("section", "all"), **kw)


def _pair_table(key: str, unit: str, text: str, **kw) -> Param:
    return Param(key, "pairTable", unit, "library", text, "mca", **kw)


PARAMS: list[Param] = [
    # --- necessary for all simulations (user guide 4.2) ---
    Param("sceneType", "enum", "", None,
          "Scene to build: method (SPH or MCA) and family (BLOCK, CUTTING, BOUNDARY, BODIES). "
          "Required.", "all", choices=tuple(SCENE_TYPES)),
    Param("comment", "str", "", "",
          "Free text about the project; ignored by the simulator.", "all", new=True),
    Param("stepTime", "float", "s", 1e-7,
          "Time step. Used as is with timeStepMode \"fixed\" (a value above the stability bound "
          "is warned about once); with \"auto\" only where no stability bound applies.",
          "all", positive=True),
    Param("timeStepMode", "enum", "", "auto",
          "\"auto\": dt from the acoustic CFL condition with the p-wave speed, recomputed as the "
          "state changes; \"fixed\": stepTime.", "all", choices=("auto", "fixed"), new=True),
    Param("courantNumber", "float", "", DERIVED,
          "C of the automatic time step (timeStepMode \"auto\"): the smallest of "
          "C dx / (c_p + |v|max) (dx the smallest sample distance), the contact springs' "
          "C sqrt(m / k) and, for the updated-Lagrangian solid, its viscosity bound "
          "C h / (c + 1.2 (alpha + hourglassViscosity) c). Default: 0.6 in SPH CUTTING scenes "
          "with the updated-Lagrangian solid (in benchmarks/cutting_numerics.py the cut's "
          "forces at 0.4, 0.6 and 0.9 are within 2 % of those at 0.25; 0.6 takes 2.4 times "
          "fewer steps), 0.25 otherwise.",
          "all", positive=True, maximum=1.0, new=True),
    Param("dimension", "int", "", DERIVED,
          "2 (plane strain, x-y plane) or 3. Default: 2 for CUTTING scenes (orthogonal "
          "cutting is plane strain), 3 otherwise.", "all", choices=(2, 3), new=True),
    Param("samplingLattice", "enum", "", "cubic",
          "Lattice the bodies are sampled on: \"cubic\" (the seed's, 6 nearest neighbours), "
          "\"hcp\" (hexagonal close packed, 12; triangular in 2D) or \"cylindrical\" (SPH "
          "only: rings about the y axis through latticeOrigin, one sample distance apart, "
          "layers along y; concentric rings in 2D; no preferred direction across the axis, for "
          "round bodies; particle masses are each one's share of its ring).", "all",
          choices=("cubic", "hcp", "cylindrical"), new=True),
    Param("latticeOrigin", "vec", "m", DERIVED,
          "A point every body's lattice passes through. Default: each lattice is centred on "
          "its body's bounding box. With symmetryPlanes through the origin, [s/2, s/2, s/2] "
          "puts the particles half a sample distance s off each plane.", "all", new=True),
    Param("maxSimulationTime", "float", "s", 0.01,
          "Simulated time at which a run stops (chipsim run --until overrides).", "run",
          positive=True),
    Param("screenshotIntervall", "int", "steps", 0,
          "Write a frame every this many steps during a run (0: none). Seed spelling.", "run",
          minimum=0),
    Param("saveIntervall", "int", "steps", 0,
          "Write an HDF5 state and a VTK file every this many steps (0: only at the end).",
          "run", minimum=0, new=True),
    Param("seriesIntervall", "int", "steps", 20,
          "Write a row of series.csv (step, time, dt, energies, largest displacement, the "
          "force on every fixed or rigid body) every this many steps (1: every step); every "
          "front end (chipsim run, sweeps, the GUI's plotter) records it.", "run", minimum=1,
          new=True),
    Param("materialTable", "definitionTable", "", [],
          "Defines new material names from library ones: "
          "[{\"material\": \"MySteel\", \"baseMaterial\": \"Steel\"}]; table entries then "
          "override the copy.", "all", new=True),
    # --- BLOCK scenes (user guide 4.3) ---
    Param("blockDimensions", "vec", "m", [0.015, 0.015, 0.015],
          "Size [x, y, z] of the block.", "block", positive=True),
    Param("blockPosition", "vec", "m", [0.0, 0.0085, 0.0],
          "Centre of the block.", "block"),
    Param("blockMaterial", "material", "", "Steel", "Material of the block.", "block"),
    Param("floorDimensions", "vec", "m", [0.03, 0.005, 0.03],
          "Size of the floor (fixed particles); its top face is at y = 0 unless floorPosition "
          "is given.", "block", positive=True),
    Param("floorPosition", "vec", "m", DERIVED,
          "Centre of the floor. Default: [0, -floorDimensions.y / 2, 0].", "block", new=True),
    Param("floorMaterial", "material", "", "Floor",
          "Material of the floor; \"None\" for no floor.", "block"),
    Param("wedgePosition", "vec", "m", [0.0, 0.0, 0.0],
          "BLOCK scenes: centre of the wedge's bounding box.", "block"),
    Param("wedgeDimensions", "vec", "m", [0.01, 0.01, 0.01],
          "BLOCK scenes: bounding box of the wedge (apex at the top centre).", "block",
          positive=True),
    Param("wedgeAngle", "float", "deg", 60.0,
          "BLOCK scenes: apex angle of the wedge. CUTTING scenes: the tool's wedge angle "
          "(between rake and flank face).", "all", positive=True, maximum=179.0),
    Param("wedgeMaterial", "material", "", "None",
          "BLOCK scenes: material of the wedge (fixed particles); \"None\" for no wedge.",
          "block"),
    Param("obstacleBlocksCenter", "vec", "m", [0.0, 0.0, 0.0],
          "Midpoint between the two obstacle blocks.", "block"),
    Param("obstacleBlocksDistance", "float", "m", 0.05,
          "Distance between the centres of the two obstacle blocks (along x).", "block",
          positive=True),
    Param("obstacleBlocksDimensions", "vec", "m", [0.005, 0.005, 0.005],
          "Size of each obstacle block.", "block", positive=True),
    Param("obstacleBlocksMaterial", "material", "", "None",
          "Material of the obstacle blocks (fixed); \"None\" for none.", "block"),
    Param("useFixedVelocity", "bool", "", False,
          "Start the block with fixedVelocity.", "block"),
    Param("fixedVelocity", "vec", "m/s", [0.0, 0.0, 0.0],
          "Initial velocity of the block when useFixedVelocity is true.", "block"),
    # --- CUTTING scenes (user guide 4.4) ---
    Param("workpieceDimensions", "vec", "m", [0.02, 0.01, 0.01],
          "Size of the workpiece; it spans x in [-L, 0] (the tool starts at the right) and "
          "y in [0, H] unless workpiecePosition is given.", "cutting", positive=True),
    Param("workpiecePosition", "vec", "m", DERIVED,
          "Centre of the workpiece. Default: [-L/2, H/2, 0].", "cutting", new=True),
    Param("workpieceRippleFrequency", "float", "1/m", 0.0,
          "Spatial frequency of a sine ripple on the top surface (seed 4.6).", "cutting",
          minimum=0.0),
    Param("workpieceRippleAmplitude", "float", "m", 0.0,
          "Amplitude of the ripple; 0 for a flat surface.", "cutting", minimum=0.0),
    Param("workpieceMaterial", "material", "", "Steel", "Material of the workpiece.", "cutting"),
    Param("fixedLayerHeight", "float", "m", 0.001,
          "Height of the fixed bottom layers of the workpiece.", "cutting", minimum=0.0),
    Param("fixedLayerRippleFrequency", "float", "1/m", 0.0, "Unused.", "cutting",
          minimum=0.0, deprecated="fixedLayerRippleFrequency is deprecated (seed 4.4) and ignored"),
    Param("fixedLayerRippleAmplitude", "float", "m", 0.0, "Unused.", "cutting",
          minimum=0.0, deprecated="fixedLayerRippleAmplitude is deprecated (seed 4.4) and ignored"),
    Param("fixedColumnWidth", "float", "m", 0.001,
          "Width of the fixed end columns at the far (left) end of the workpiece (seed 4.5).",
          "cutting", minimum=0.0, new=True),
    Param("fixedColumnHeight", "float", "m", DERIVED,
          "Height limit of the fixed end columns, from the bottom. Default: the full height.",
          "cutting", minimum=0.0, new=True),
    Param("toolDimensions", "vec", "m", [0.005, 0.008, 0.01],
          "Bounding box of the tool [x, y, z]; the cutting edge is at its lower front corner.",
          "cutting", positive=True),
    Param("cuttingEdgeCenter", "vec", "m", [0.001, 0.007, 0.0],
          "Position of the cutting edge (the tool tip).", "cutting"),
    Param("cuttingAngle", "float", "deg", 10.0,
          "Rake angle gamma (seed fig. 6, red); clearance angle = 90 - wedgeAngle - "
          "cuttingAngle must be >= 0.", "cutting", minimum=-60.0, maximum=60.0),
    Param("feedRate", "vec", "m/s", [-1.0, 0.0, 0.0],
          "Velocity of the tool.", "cutting"),
    Param("uncutChipThickness", "float", "m", DERIVED,
          "Uncut chip thickness h (depth of cut in orthogonal cutting). When given, the "
          "cutting edge sits this far below the workpiece top (it sets cuttingEdgeCenter.y); "
          "the cutting measures (forces.csv, result.json) use it. Default: the workpiece top "
          "minus cuttingEdgeCenter.y.", "cutting", positive=True, new=True),
    Param("cuttingEdgeRadius", "float", "m", 0.0,
          "Radius of the cutting edge: an arc tangent to the rake and flank faces (which stay "
          "where they are; cuttingEdgeCenter is their intersection). 0: a sharp edge.",
          "cutting", minimum=0.0, new=True),
    Param("toolMaterial", "material", "", "Tool",
          "Material of the tool (fixed, moves with feedRate).", "cutting"),
    # --- BOUNDARY scenes (user guide 2.3; seed 7.2.1) ---
    Param("vesselDimensions", "vec", "m", [0.04, 0.02, 0.04],
          "BOUNDARY scenes: outer size of an open-top vessel of boundary particles.",
          "boundary", positive=True, new=True),
    Param("vesselPosition", "vec", "m", [0.0, 0.01, 0.0],
          "BOUNDARY scenes: centre of the vessel.", "boundary", new=True),
    Param("vesselMaterial", "material", "", "None",
          "BOUNDARY scenes: material of the vessel; \"None\" for none.", "boundary", new=True),
    # --- BODIES scenes ---
    Param("bodies", "bodies", "", [],
          "BODIES scenes: list of bodies, each {\"name\", \"geometry\" (a CSG tree), "
          "\"material\", \"fixed\", \"boundary\", \"velocity\"}; see 'Bodies' below.",
          "bodies", new=True),
    # --- MCA (user guide 4.5) ---
    Param("dryFriction", "float", "", 0.0,
          "Dry friction coefficient mu between automata (seed eq. 3.64), for all pairs not "
          "in dryFrictionTable. SPH: the Coulomb friction coefficient between a solid and a "
          "rigid surface (rigidSurfaces).", "mca", minimum=0.0),
    Param("mcaPairModel", "enum", "", "seed",
          "\"seed\": raw pair tables; \"calibrated\": pair stiffness derived from E and nu.",
          "mca", choices=("seed", "calibrated"), new=True),
    Param("mcaCollisions", "enum", "", "auto",
          "Elastic-collision velocity correction of approaching pairs closer than their "
          "contactedRadius (seed eqs. 3.68-3.70): \"on\" (automata of different bodies, when "
          "they come into contact, restitution from the overlap energy), \"always\" (every pair "
          "in every step of an overlap, elastic, as the seed; feeds energy into the motion), "
          "\"off\", or \"auto\" (\"on\" for the seed pair model, \"off\" for the calibrated "
          "one, whose springs resist compression).",
          "mca", choices=("auto", "on", "always", "off"), new=True),
    Param("mcaLinkBreaking", "enum", "", "distance",
          "When an MCA link breaks: \"distance\" (the seed's: beyond maxLinkedRadius, eq. 3.50; "
          "pairs link again within minLinkedRadius, eq. 3.48) or \"strain\" (needs mcaPairModel "
          "\"calibrated\"): also when its normal strain (r - r0) / r0 exceeds sigma_f / E, "
          "sigma_f the Johnson-Cook flow stress at the Johnson-Cook failure strain in uniaxial "
          "tension (D1 + D2 exp(D3 / 3)) of the material (2D: E / (1 - nu^2)); irreversibly: "
          "links form only at the start and only inside a body, unlinked automata closer than "
          "contactedRadius repel with the normal spring (chipsim/solvers/mca/fracture.py). "
          "A material without damage constants breaks only by distance.",
          "mca", choices=("distance", "strain"), new=True),
    # --- SPH (user guide 4.6) ---
    Param("smoothingLength", "float", "m", DERIVED,
          "Kernel support radius h. Default: 2 x the smallest sample distance (seed 4.6); 3 x "
          "for the updated-Lagrangian solid (about 28 neighbours in 2D, 110 in 3D; with 2 x "
          "a cubic-spline particle sees only its 12 nearest in 2D and the velocity gradient "
          "is poorly conditioned); 2.6 x in an SPH scene whose free particles are all fluid "
          "(walls aside; the cubic spline's h = 1.3 dx as in PySPH's dam break: with 2 x only "
          "the first fluid row sees a wall and reads 19 % above hydrostatic).",
          "sph", positive=True),
    Param("yieldGamma", "float", "", 0.01,
          "Seed solid model: displacement, relative to the sample distance, at which "
          "plastic deformation starts (seed 7.4.2 value).", "sph", minimum=0.0),
    Param("creepGamma", "float", "", 0.1,
          "Seed solid model: relative displacement beyond which bonds break (seed 7.4.2).",
          "sph", minimum=0.0),
    Param("sphSolidModel", "enum", "", "corotated",
          "Elastic solid formulation: \"seed\" (Solenthaler) or \"corotated\".", "sph",
          choices=("seed", "corotated", "updated-lagrangian"), new=True),
    Param("sphKernel", "enum", "", "cubic",
          "Smoothing kernel (support radius smoothingLength) for densities, gradients and "
          "Laplacians: \"cubic\" B-spline (seed eq. 3.9), \"wendland\" C2, \"poly6\" (3.13), "
          "\"spiky\" (3.14), or \"seed\": poly6 for densities and Laplacians, the spiky "
          "gradient for forces (seed 6.5.1).", "sph",
          choices=("cubic", "wendland", "poly6", "spiky", "seed"), new=True),
    Param("densityMethod", "enum", "", "continuity",
          "Fluid density: \"summation\" (seed eq. 3.16; fluid masses are scaled at the start "
          "so the densest particle is at the rest density) or \"continuity\" (eq. 3.17, "
          "integrated in time).", "sph", choices=("summation", "continuity"), new=True),
    Param("equationOfState", "enum", "", "tait",
          "Fluid pressure from density: \"tait\" p = c0^2 rho0 / 7 ((rho/rho0)^7 - 1) "
          "(seed eq. 3.20, gamma = 7) or \"linear\" p = c0^2 (rho - rho0) (eq. 3.19).", "sph",
          choices=("tait", "linear"), new=True),
    Param("pressureSolver", "enum", "", "wcsph",
          "\"wcsph\": weakly compressible SPH with the equation of state; \"pcisph\": "
          "predictive-corrective incompressible SPH (seed 3.3.3); \"dfsph\": divergence-free "
          "SPH (Bender & Koschier 2015, 2017: a constant-density and a divergence-free "
          "pressure solver per step; fluids with walls, no free solids).", "sph",
          choices=("wcsph", "pcisph", "dfsph"), new=True),
    Param("sphSoundSpeed", "float", "m/s", DERIVED,
          "Reference speed of sound c0 of the fluids (weakly compressible SPH: about 10 x the "
          "largest flow speed). Default: chosen from the scene, 10 x the largest expected "
          "speed U = max(sqrt(2 g H), v0) (H from the fluid's top to the scene's lowest "
          "particle, v0 the largest initial speed), so density varies by about 1 %; "
          "sqrt(K / rho) of each fluid (K its viscosityStiffness, bulk modulus) where U = 0.",
          "sph", positive=True, new=True),
    Param("artificialViscositySpeed", "float", "m/s", DERIVED,
          "Fluids: the speed c in Monaghan's artificial viscosity (alpha c mu_ij). Default: "
          "the fluid's sound speed c0. With a sound speed above the 10 U the scene needs "
          "(sphSoundSpeed) the viscosity grows with c0; setting this to 10 U keeps it at the "
          "scene's (chipsim info prints the value).", "sph", positive=True, new=True),
    Param("densityDiffusion", "float", "", 0.1,
          "Fluids, weakly compressible with continuity density: delta of the delta-SPH "
          "density diffusion (Molteni & Colagrossi 2009, with the renormalised density "
          "gradient of Antuono et al. 2010), drho_i/dt += 2 delta h c0 sum_j psi_ij "
          "(x_ji . grad W) / r^2 m_j/rho_j; it removes the density noise of the continuity "
          "equation (noisy "
          "pressures, spray at free surfaces). 0: off. Not used with summation density or "
          "PCISPH.", "sph", minimum=0.0, new=True),
    Param("particleShifting", "bool", "", False,
          "Fluids with continuity density (WCSPH): after each step move every fluid particle "
          "down the gradient of the particle concentration (Lind et al. 2012, dr = -2 h |v| "
          "dt grad C; only along the surface at a free surface, none for spray, at most "
          "0.1 h), its density carried with it. Keeps the particles evenly spread in "
          "violent flows.", "sph", new=True),
    Param("hydrostaticStart", "bool", "", True,
          "Fluids with continuity density (WCSPH): a fluid body at rest that rests on a wall "
          "or solid starts with the density of its hydrostatic pressure rho0 g (y_top - y), "
          "so it does not sink and ring at the start; falling bodies start at rho0.", "sph",
          new=True),
    Param("clampNegativePressure", "bool", "", True,
          "Fluids: negative pressures are set to zero (no tension at free surfaces).", "sph",
          new=True),
    Param("artificialViscosityAlpha", "float", "", 0.1,
          "Monaghan (1992) artificial viscosity alpha (linear term, c the signal speed); acts "
          "between fluid particles, fluid and boundary particles, and bonded solid "
          "particles. 0: off.", "sph", minimum=0.0, new=True),
    Param("artificialViscosityBeta", "float", "", 0.0,
          "Monaghan artificial viscosity beta (quadratic term). 0: off.", "sph", minimum=0.0,
          new=True),
    Param("viscosityLaplacian", "enum", "", "brookshaw",
          "Laplacian in the physical viscosity (seed eq. 3.22, viscosityTable): "
          "\"brookshaw\" -2 (dW/dr)/r (Brookshaw 1985; always dissipative) or \"kernel\" the "
          "kernel's own Laplacian, as the seed wrote it (negative near r = 0).", "sph",
          choices=("brookshaw", "kernel"), new=True),
    Param("hourglassControl", "float", "", 0.1,
          "Solids: stiffness, relative to the shear modulus, of a potential on the "
          "non-affine part of the motion of each particle's reference neighbours; it removes "
          "the zero-energy (hourglass) modes of total-Lagrangian SPH and vanishes for any "
          "affine deformation and rigid motion. 0: off.", "sph", minimum=0.0, new=True),
    Param("hourglassViscosity", "float", "", DERIVED,
          "Updated-Lagrangian solids: viscosity on the non-affine part of each pair's relative "
          "velocity, v_ij - (L_i + L_j)/2 x_ij, the particle motion the velocity gradients L "
          "do not see (zero-energy or hourglass modes); Monaghan's linear pair term with this "
          "alpha, acting in approach and separation. It leaves uniform strain rates and rigid "
          "motion alone (with kernelCorrection) and heats like the artificial viscosity. "
          "0: off. Default: 1 in CUTTING scenes (without it the workpiece lattice falls into "
          "disorder as the chip forms: particles 90 um below the edge at 10 m/s, three times "
          "the cutting speed, and plastic strain 0.24 there), 0 otherwise (the Taylor bar "
          "meets its reference without it).", "sph", minimum=0.0, new=True),
    Param("artificialStress", "float", "", 0.3,
          "Updated-Lagrangian solids: Gray, Monaghan & Swift (2001) artificial stress epsilon "
          "against the tensile instability: particles under tension repel with "
          "(R_i + R_j) (W(r)/W(s))^n, R = -epsilon sigma'/rho^2 of each tensile principal "
          "stress sigma', s the sample distance. 0: off.", "sph", minimum=0.0, new=True),
    Param("artificialStressExponent", "float", "", 4.0,
          "Updated-Lagrangian solids: exponent n of the artificial stress (Gray et al. 2001: "
          "4).", "sph", positive=True, new=True),
    Param("xsphEpsilon", "float", "", 0.0,
          "Updated-Lagrangian solids: XSPH (Monaghan 1989) epsilon; particles move with "
          "v + epsilon sum_j m_j/rho_ij (v_j - v_i) W_ij. 0: off.", "sph", minimum=0.0,
          maximum=1.0, new=True),
    Param("kernelCorrection", "bool", "", True,
          "Updated-Lagrangian solids: velocity gradient with the corrected kernel gradient "
          "(Randles & Libersky 1996, Bonet & Lok 1999), exact for linear velocity fields also "
          "at free surfaces (a rigid rotation gives no strain rate), with the matching "
          "(energy-conserving) forces.", "sph", new=True),
    Param("kernelGradient", "enum", "", "thomas-couchman",
          "Updated-Lagrangian solids: kernel gradient of the SPH sums: \"kernel\" the "
          "kernel's own, or \"thomas-couchman\" (Thomas & Couchman 1992; cubic spline only): "
          "|dW/dr| held at its maximum inside r < H/3, so particles under compression do not "
          "pair up. With smoothingLength = 3 x the sample distance both agree on the "
          "undeformed lattice.", "sph", choices=("kernel", "thomas-couchman"), new=True),
    Param("symmetryPlanes", "planes", "", [],
          "Updated-Lagrangian solids: mirror planes, a list of {\"point\": [x, y, z], "
          "\"normal\": [nx, ny, nz]} (normal towards the material; two planes are "
          "orthogonal, or opposite: a slab at least the kernel support thick, e.g. a thin "
          "slice of a 3D cut between two symmetry planes). Each particle near a plane sees "
          "its mirror image (position, velocity and stress reflected) in the SPH sums: a "
          "symmetry boundary, or a rigid frictionless wall the material cannot leave (a "
          "Taylor bar's anvil). Halves the particles per plane where the problem is "
          "symmetric.", "sph", new=True),
    Param("heatConduction", "bool", "", DERIVED,
          "Updated-Lagrangian solids: heat conduction between particles (Cleary & Monaghan "
          "1999) with the conductivity of the thermal table; false: adiabatic. Default: true "
          "in CUTTING scenes (the heat of the thin secondary shear zone at the rake face "
          "diffuses a few particle spacings within the tool-chip contact time; adiabatic, the "
          "rake-face layer overheats and softens), false otherwise (impacts such as the "
          "Taylor bar are adiabatic).", "sph", new=True),
    Param("ductileDamage", "bool", "", DERIVED,
          "Updated-Lagrangian solids: Johnson-Cook ductile damage with particle failure "
          "(johnsonCookDamageTable of each material; a failed particle keeps no shear stress "
          "and no tension). Default: false in CUTTING scenes, true otherwise. In a cut the "
          "particles that stick to the rake face stay there and pile up plastic strain (5-13) "
          "without end, so the damage of the library steels (4340 constants) fails a third of "
          "that contact layer by 1 mm of cut, the chip slides on it and the thrust falls "
          "(AISI 1045 case: 195 -> 145 N/mm over 0.5-1 mm of cut; without damage it stays at "
          "about 190); a continuous chip of a ductile steel does not fracture there, and the "
          "ETH Zurich meshfree cutting code (mfree_iwf) cuts without damage. true: damage in "
          "cuts too (e.g. for segmented chips).", "sph", new=True),
    Param("toolHeatConduction", "bool", "", DERIVED,
          "Updated-Lagrangian solids on rigid surfaces (a cutting tool): the rigid body "
          "conducts heat on a grid of cells of the sample distance over its bounds, with its "
          "material's conductivity, specificHeat and density (the library Tool: WC-6Co), and "
          "takes heat from the particles that touch it (chipsim.solvers.tool_heat). Default: "
          "as heatConduction (on in CUTTING scenes). false: an adiabatic tool (all frictional "
          "and shear-zone heat stays in the chip).", "sph", new=True),
    Param("toolContactConductance", "float", "W/(m^2 K)", 0.0,
          "Thermal contact conductance h_c between a rigid surface and the particles touching "
          "it, in series with half a particle spacing of the workpiece and half a cell of the "
          "tool; 0: perfect thermal contact (no resistance of its own).", "sph", minimum=0.0,
          new=True),
    Param("frictionShearLimit", "bool", "", False,
          "Updated-Lagrangian solids on rigid surfaces (a cutting tool): limit the friction "
          "stress by the shear flow stress k = sigma_y / sqrt(3) of the contact particle at "
          "its strain, strain rate and temperature, tau = min(mu p, k) (Zorev's "
          "sticking-sliding law). Off by default: the rigid tool takes no heat, so all "
          "frictional heat stays in the one layer of contact particles, which softens and "
          "slides on (AISI 1045 case, 0.2-0.3 mm of cut: thrust 104-113 instead of 184-202 "
          "N/mm, peak temperature 1,203-1,274 K instead of 909-1,420 K); "
          "the limit needs a tool that conducts heat away. false: Coulomb friction mu p.",
          "sph", new=True),
    Param("contactStiffness", "float", "", 1.0,
          "Solids: penalty contact between particles of different bodies (and with fixed "
          "particles) at closer than the sum of their radii; stiffness k = this x E s^(d-2) "
          "(E the smaller Young's modulus, s the mean sample distance).", "sph",
          positive=True, new=True),
    Param("rigidSurfaces", "enum", "", "auto",
          "How fixed rigid bodies (materials of kind rigid: Floor, Tool and materials based on "
          "them) touch SPH solids: \"surfaces\": as implicit surfaces (the signed distance "
          "of their CSG shape, moving with their prescribed velocity; penalty contact "
          "k = contactStiffness x E s^(d-2), Coulomb friction mu from dryFrictionTable "
          "(solid -> rigid material); force and moment on each body recorded every step, "
          "rigid_forces.csv); their particles stay for display and fluids. \"particles\": as "
          "wall particles (particle contact). \"auto\": surfaces for the updated-Lagrangian "
          "solid, particles otherwise.", "sph", choices=("auto", "surfaces", "particles"),
          new=True),
    Param("contactDamping", "float", "", 0.0,
          "Solids: damping ratio of the penalty contact (0: elastic contact, 1: critical).",
          "sph", minimum=0.0, maximum=1.0, new=True),
    Param("pcisphMaxIterations", "int", "", 50,
          "PCISPH: most pressure-correction iterations per step (seed 3.3.3).", "sph",
          minimum=1, new=True),
    Param("pcisphDensityError", "float", "", 0.01,
          "PCISPH: iterate until the largest density error is below this fraction of the "
          "rest density (eta, seed 3.3.3).", "sph", positive=True, new=True),
    Param("dfsphDensityError", "float", "", 0.0005,
          "DFSPH: the constant-density solver iterates until the mean compression of the "
          "fluid particles (predicted density above the rest density) is below this fraction "
          "of the rest density.", "sph", positive=True, new=True),
    Param("dfsphMaxDensityError", "float", "", 0.01,
          "DFSPH: and until the largest compression of a fluid particle is below this "
          "fraction of the rest density.", "sph", positive=True, new=True),
    Param("dfsphDivergenceError", "float", "", 0.001,
          "DFSPH: the divergence-free solver iterates until the mean rate of compression times "
          "the time step is below this fraction of the rest density.", "sph", positive=True,
          new=True),
    Param("dfsphMaxIterations", "int", "", 100,
          "DFSPH: most iterations of each of its two pressure solvers per step.", "sph",
          minimum=1, new=True),
    _mat_table("gammaTable", "", "Unused.", section="sph",
               deprecated="gammaTable is deprecated (user guide 4.6) and ignored"),
]

_TABLE_TEXT = {
    "densityTable": ("kg/m^3", "Density per material."),
    "gravityTable": ("m/s^2", "Gravity per material (magnitude, acting along -y)."),
    "shearModulusTable": ("Pa", "Shear modulus per material. Default: E / (2 (1 + nu))."),
    "viscosityTable": ("Pa s", "Viscosity per material."),
    "viscosityStiffnessTable": ("", "Viscosity stiffness k per material (seed 4.6)."),
    "poissonRatioTable": ("", "Poisson's ratio per material."),
    "youngsModulusTable": ("Pa", "Young's modulus per material."),
    "sampleDistanceTable": ("m", "Distance between orthogonal neighbouring particles per "
                                 "material. Default: the smallest extent of the bodies made "
                                 "of the material / 10."),
}
_PAIR_TEXT = {
    "ljpAlphaTable": ("J", "Lennard-Jones alpha of a pair (seed eq. 3.57). Default 2e-3 "
                           "(seed 7.1.1)."),
    "frictionEtaTable": ("", "Viscous friction eta of a pair (seed eq. 3.58). Default 1.5e-5."),
    "yieldAngleTable": ("rad", "Yield angle of a pair (seed eq. 3.63). Default 1.7647e-4."),
    "contactedRadiusTable": ("m", "Contact distance r0 of a pair. Default r_i + r_j (half the "
                                  "sum of the sample distances)."),
    "minLinkedRadiusTable": ("m", "Distance below which a link forms. Default 1.05 r0."),
    "maxLinkedRadiusTable": ("m", "Distance beyond which a link breaks. Default 1.2 r0."),
    "dryFrictionTable": ("", "Dry friction mu of a pair (seed 7.1 'frictionMus'). "
                             "Default: dryFriction. SPH with rigidSurfaces: Coulomb friction "
                             "between a solid (material1) and a rigid surface (material2)."),
}
for _key in MATERIAL_TABLES:
    _unit, _text = _TABLE_TEXT[_key]
    PARAMS.append(_mat_table(_key, _unit, _text, section="mca" if _key == "shearModulusTable"
                             else ("run" if _key == "sampleDistanceTable" else "all"),
                             positive=_key in ("densityTable", "sampleDistanceTable"),
                             minimum=None if _key == "gravityTable" else 0.0,
                             maximum=0.5 if _key == "poissonRatioTable" else None))
for _key in PAIR_TABLES:
    _unit, _text = _PAIR_TEXT[_key]
    PARAMS.append(_pair_table(_key, _unit, _text, new=_key == "dryFrictionTable"))

# --- metal plasticity: multi-field per-material tables (issue 4; chipsim.solvers.sph.plasticity)
_MODEL_TEXT = {
    "plasticityTable": "Flow-stress model per material (J2 plasticity, radial return): "
                       "\"elastic\", \"perfectly-plastic\" (sigma_y = yieldStress), "
                       "\"linear-hardening\" (sigma_y = yieldStress + hardeningModulus eps_p) "
                       "or \"johnson-cook\" (johnsonCookTable). Library: johnson-cook for the "
                       "metals, elastic otherwise.",
    "johnsonCookTable": "Johnson-Cook flow stress (Johnson & Cook 1983) sigma_y = (A + B eps_p^n)"
                        " (1 + C ln max(epsDot/epsDot0, 1)) (1 - T*^m), T* = (T - Troom) / "
                        "(Tmelt - Troom) in [0, 1].",
    "johnsonCookDamageTable": "Johnson-Cook damage (Johnson & Cook 1985): failure strain (D1 + "
                              "D2 exp(D3 eta)) (1 + D4 ln max(epsDot/epsDot0, 1)) (1 + D5 T*), "
                              "eta the stress triaxiality; D1 = D2 = 0: no damage.",
    "thermalTable": "Thermal values per material; plastic heating dT = taylorQuinney sigma_y "
                    "d eps_p / (rho specificHeat).",
    "equationOfStateTable": "Pressure per material: \"linear\" (p = K (rho/rho0 - 1)) or "
                            "\"mie-gruneisen\" (linear Us-up Hugoniot, LS-DYNA *EOS_GRUNEISEN).",
}
for _key, _fields in MODEL_TABLES.items():
    _parts = []
    for _name, _f in _fields.items():
        _extra = (" (" + " or ".join(f"\"{c}\"" for c in _f.choices) + ")") if _f.choices else \
            (f" [{_f.unit}]" if _f.unit else "")
        _parts.append(f"`{_name}`{_extra}: {_f.text}")
    PARAMS.append(Param(_key, "modelTable", "", "library",
                        _MODEL_TEXT[_key] + " Entries {\"material\": M, FIELD: value, ...} with "
                        "any of the fields " + "; ".join(_parts) + ". Missing fields: the "
                        "library's.", "sph", new=True))

BY_KEY: dict[str, Param] = {p.key: p for p in PARAMS}

#: keys of a body in a BODIES scene: name -> (type, default, description)
BODY_KEYS = {
    "name": ("str", DERIVED, "Name shown in logs. Default: body<index>."),
    "geometry": ("csg", None, "CSG tree (required), e.g. {\"box\": {\"center\": [0, 0, 0], "
                              "\"size\": [0.1, 0.1, 0.1]}}."),
    "material": ("material", None, "Material name (required)."),
    "fixed": ("bool", False, "Particles held in place."),
    "boundary": ("bool", False, "Sample only the surface, as boundary particles (SPH)."),
    "velocity": ("vec", [0.0, 0.0, 0.0], "Initial velocity [m/s]."),
}

#: keys the seed wrote that mean something already declared (old spelling -> key)
RENAMED = {"sampleDensityTable": "densityTable", "frictionMusTable": "dryFrictionTable"}
