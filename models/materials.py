"""Materials for the manipulator base and needle, and standard sheet gauges.

Values are typical handbook values (SI).  Sources:

- Aluminium alloys: ASM Aerospace Specification Metals / MatWeb data sheets
  ("Aluminum 1100-H14", "5052-H32", "6061-T6", "7075-T6"); the fatigue strength is the
  R.R. Moore rotating-beam value at 5e8 cycles, the one these sheets give.  Aluminium
  has no true endurance limit; the 5e8-cycle strength is *lower* than the 1e8-cycle one,
  so using it as the fatigue limit at 1e8 cycles errs on the safe side.
- Stainless 304 (annealed): ASM / AK Steel 304 data sheet; endurance limit 240 MPa
  (rotating beam, ~1e8 cycles, where steel's S–N curve is flat).
- Music wire, ASTM A228 (a usual needle / spring steel): E = 207 GPa and density
  7850 kg/m³ (handbook values).  Its strength depends strongly on the wire diameter;
  the yield (1.6 GPa) and fatigue (620 MPa) values here are indicative for 0.3–0.5 mm
  wire (about 0.7 and 0.3 of a minimum tensile strength near 2.1 GPa).  Check them
  against the supplier's sheet before building.

The sheet gauges are the common metric aluminium sheet / foil thicknesses stocked by
suppliers (0.05–1.0 mm); the base-sizing problem picks one of them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "MATERIALS",
    "SHEET_GAUGES",
    "Material",
]


@dataclass(frozen=True)
class Material:
    """An isotropic material."""

    name: str
    youngs_modulus: float  # Pa, E
    density: float  # kg/m³, ρ
    yield_strength: float  # Pa
    fatigue_limit: float  # Pa, fatigue strength at >= 1e8 cycles (see module notes)
    source: str


MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("Al 1100-H14", 68.9e9, 2710.0, 117e6, 48.3e6, "MatWeb/ASM 1100-H14"),
        Material("Al 5052-H32", 70.3e9, 2680.0, 193e6, 117e6, "MatWeb/ASM 5052-H32"),
        Material("Al 6061-T6", 68.9e9, 2700.0, 276e6, 96.5e6, "MatWeb/ASM 6061-T6"),
        Material("Al 7075-T6", 71.7e9, 2810.0, 503e6, 159e6, "MatWeb/ASM 7075-T6"),
        Material("stainless 304", 193e9, 8000.0, 215e6, 240e6, "ASM 304 annealed"),
        Material("music wire A228", 207e9, 7850.0, 1.6e9, 620e6, "ASTM A228, indicative"),
    )
}

#: standard aluminium sheet / foil thicknesses [m]
SHEET_GAUGES: tuple[float, ...] = (
    50e-6,
    80e-6,
    100e-6,
    120e-6,
    150e-6,
    200e-6,
    250e-6,
    300e-6,
    400e-6,
    500e-6,
    600e-6,
    800e-6,
    1.0e-3,
)
