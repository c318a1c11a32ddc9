"""Material library: the defaults behind every per-material and pair table.

Unlike the seed, which had no defaults ("The program does not include default parameters",
user guide 4), every material property here has a documented SI value with its source. A
project names a material (``"blockMaterial": "Steel"``); any table entry in the project file
overrides the library value for that material only.

Sources (room temperature values):
- [ASM] ASM Handbook Vol. 1 and 2 (1990), via MatWeb data sheets for AISI 1045, Al 7075-T6,
  Ti-6Al-4V (grade 5), OFHC copper C10100, tungsten carbide WC-6Co.
- [Seed] the seed report, section 7 (its rubber: rho 3265, E 3.05 MPa, section 7.3; its steel
  viscosity 11000 Pa s and viscosityStiffness 95000, section 7.4.2).
- [Water] IAPWS-95 at 20 °C: rho 998.2, dynamic viscosity 1.0e-3 Pa s, bulk modulus 2.2 GPa.
- Shear moduli not listed are derived from G = E / (2 (1 + nu)).

The MCA pair defaults (ljpAlpha, frictionEta, yieldAngle) are the seed's stable steel set of
section 7.1.1; the pair radii are derived from the sample distances (see ``pair_defaults``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

#: properties a material has; table key in project files -> attribute name
MATERIAL_TABLES = {
    "densityTable": "density",
    "gravityTable": "gravity",
    "shearModulusTable": "shearModulus",
    "viscosityTable": "viscosity",
    "viscosityStiffnessTable": "viscosityStiffness",
    "poissonRatioTable": "poissonRatio",
    "youngsModulusTable": "youngsModulus",
    "sampleDistanceTable": "sampleDistance",
}

#: pair tables (material1 -> material2, may differ per direction) -> attribute name
PAIR_TABLES = {
    "ljpAlphaTable": "ljpAlpha",
    "frictionEtaTable": "frictionEta",
    "yieldAngleTable": "yieldAngle",
    "contactedRadiusTable": "contactedRadius",
    "minLinkedRadiusTable": "minLinkedRadius",
    "maxLinkedRadiusTable": "maxLinkedRadius",
    "dryFrictionTable": "dryFriction",
}


@dataclass(frozen=True)
class Material:
    """Properties of one material, SI units.

    density [kg/m^3], gravity [m/s^2] (magnitude, acting along -y), youngsModulus [Pa],
    poissonRatio [-], shearModulus [Pa] (None: E / (2 (1 + nu))), viscosity [Pa s],
    viscosityStiffness (seed eq. 3.19 stiffness k; for fluids read as the bulk modulus K [Pa]), sampleDistance [m] (None: derived from
    the size of the bodies made of it, see ProjectSpec), kind: "solid", "fluid" or "rigid".
    """

    name: str
    density: float
    youngsModulus: float
    poissonRatio: float
    shearModulus: float | None = None
    viscosity: float = 0.0
    viscosityStiffness: float = 0.0
    gravity: float = 9.81
    sampleDistance: float | None = None
    kind: str = "solid"
    source: str = ""

    def resolved(self) -> "Material":
        """Fill derived values (shear modulus from E and nu)."""
        g = self.shearModulus
        if g is None:
            g = self.youngsModulus / (2.0 * (1.0 + self.poissonRatio))
        return replace(self, shearModulus=g)

    def values(self) -> dict:
        d = asdict(self)
        for k in ("name", "kind", "source"):
            d.pop(k)
        return d


LIBRARY: dict[str, Material] = {m.name: m for m in [
    Material("Steel", density=7850.0, youngsModulus=200e9, poissonRatio=0.29,
             viscosity=11000.0, viscosityStiffness=95000.0,
             source="AISI 1045 [ASM]; viscosity, viscosityStiffness as the seed 7.4.2"),
    Material("Aluminium", density=2810.0, youngsModulus=71.7e9, poissonRatio=0.33,
             source="Al 7075-T6 [ASM]"),
    Material("Titanium", density=4430.0, youngsModulus=113.8e9, poissonRatio=0.342,
             source="Ti-6Al-4V grade 5 [ASM]"),
    Material("Copper", density=8940.0, youngsModulus=115e9, poissonRatio=0.31,
             source="OFHC copper C10100 [ASM]"),
    Material("Rubber", density=3265.0, youngsModulus=3.05e6, poissonRatio=0.49,
             source="the seed's rubber, section 7.3"),
    Material("Water", density=998.2, youngsModulus=0.0, poissonRatio=0.0, shearModulus=0.0,
             viscosity=1.0e-3, viscosityStiffness=2.2e9, kind="fluid",
             source="IAPWS-95 at 20 C; viscosityStiffness = bulk modulus [Pa]"),
    Material("Floor", density=7850.0, youngsModulus=200e9, poissonRatio=0.29, kind="rigid",
             source="steel values [ASM]; floors are fixed particles"),
    Material("Tool", density=14900.0, youngsModulus=620e9, poissonRatio=0.24, kind="rigid",
             source="tungsten carbide WC-6Co [ASM]"),
]}

#: seed spellings and common names that mean a library material
ALIASES = {
    "Stahl": "Steel", "Metal": "Steel", "Aluminum": "Aluminium", "Ti6Al4V": "Titanium",
    "Carbide": "Tool", "Boden": "Floor", "Gummi": "Rubber", "Wasser": "Water",
}

#: a material name that means "this object is absent" (the seed's "floorMaterial": "None")
NO_MATERIAL = "None"


@dataclass(frozen=True)
class PairDefaults:
    """MCA pair parameters for one ordered pair of materials (seed eqs. 3.48-3.64).

    ljpAlpha [J], frictionEta [-], yieldAngle [rad], dryFriction [-], contactedRadius,
    minLinkedRadius, maxLinkedRadius [m].
    """

    ljpAlpha: float = 2e-3
    frictionEta: float = 1.5e-5
    yieldAngle: float = 1.7647e-4
    dryFriction: float = 0.0
    contactedRadius: float = 0.0
    minLinkedRadius: float = 0.0
    maxLinkedRadius: float = 0.0


#: factors of r0 = r_i + r_j for the derived pair radii: lattice neighbours at r0 start linked,
#: diagonal ones (sqrt(2) r0) do not; a link breaks beyond 20 % stretch.
MIN_LINKED_FACTOR = 1.05
MAX_LINKED_FACTOR = 1.2


def pair_defaults(sample_i: float, sample_j: float, dry_friction: float) -> dict:
    """Default pair values for materials sampled at ``sample_i`` and ``sample_j`` [m].

    contactedRadius r0 = r_i + r_j with r = sampleDistance / 2 (seed 3.4.1),
    minLinkedRadius = 1.05 r0, maxLinkedRadius = 1.2 r0; the rest from ``PairDefaults``.
    """
    r0 = 0.5 * (sample_i + sample_j)
    base = PairDefaults()
    return dict(ljpAlpha=base.ljpAlpha, frictionEta=base.frictionEta, yieldAngle=base.yieldAngle,
                dryFriction=dry_friction, contactedRadius=r0,
                minLinkedRadius=MIN_LINKED_FACTOR * r0, maxLinkedRadius=MAX_LINKED_FACTOR * r0)


def lookup(name: str) -> Material | None:
    """The library material called ``name`` (or one of its aliases), else None."""
    if name in LIBRARY:
        return LIBRARY[name]
    if name in ALIASES:
        return replace(LIBRARY[ALIASES[name]], name=name)
    return None


def known_names() -> list[str]:
    return sorted(LIBRARY) + sorted(ALIASES)
