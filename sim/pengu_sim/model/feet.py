"""The feet of Pengu: curved soles as convex meshes, generated from a few numbers.

    python -m pengu_sim.model.feet          # rewrites assets/foot_l.obj and assets/foot_r.obj

Each sole is a piece of a surface with two different curvature radii (so two
curvature centres at different heights: "non-concentric"), cut to a D-shaped
outline: a straight inner edge along the whole length (so the support next to
the midline does not retreat when the robot pitches onto toe or heel) and an
elliptical outer edge:

- sideways: an arc of radius ``SOLE_RADIUS_LATERAL_M`` whose centre lies on the
  robot's midline, the same circle for both feet (the two soles are the two
  halves of one rocking-chair runner with a gap of 2 * ``SOLE_INNER_Y_M``
  between them). Rolling the robot sideways moves the contact along that arc, so
  a longer leg carries the robot onto its foot instead of tilting it about the
  outer edges (model/README.md, "Why the feet did not lift");
- fore-aft: an arc of radius ``SOLE_RADIUS_FORE_AFT_M`` (above the COM, so the
  robot rocks fore-aft like a stable rocker and stands for every hip offset of
  the sweep).

The meshes are written as OBJ files next to the robot file so that pengu.xml
loads on its own; tests/sim/test_model.py regenerates them and compares bytes.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pengu.errors import InvalidValue

ASSETS = Path(__file__).resolve().parent / "assets"

HIP_Y_M = 0.055                 # hip joints from the midline (pengu.xml)
SOLE_INNER_Y_M = 0.003          # sole inner edge from the midline: a 6 mm gap between the feet
SOLE_OUTER_Y_M = 0.071          # sole outer edge from the midline: 68 mm wide soles
SOLE_HALF_LENGTH_M = 0.059      # 118 mm long soles
SOLE_RADIUS_LATERAL_M = 0.55    # sideways arc about the midline (> COM height 0.16-0.20 m; README "Feet")
SOLE_RADIUS_FORE_AFT_M = 0.36   # fore-aft arc (> COM height)
FOOT_BELOW_PIN_M = 0.070        # the sole's lowest point below the slider pin (pengu.xml foot geom z)
SOLE_TOP_M = 0.012              # flat top of the sole plate above its lowest point
GRID = 10                       # vertices per side of the sole grid


def sole_mid_y_m() -> float:
    """Lateral position of the sole's mesh origin (mid-width) from the midline."""
    return 0.5 * (SOLE_INNER_Y_M + SOLE_OUTER_Y_M)


def sole_height_m(x_m: float, y_m: float, radius_lateral_m: float | None = None,
                  radius_fore_aft_m: float | None = None) -> float:
    """Height of the sole above its lowest point at (fore-aft x, lateral y from the midline).

    The radii default to SOLE_RADIUS_LATERAL_M and SOLE_RADIUS_FORE_AFT_M (model variants scale them)."""
    r_y = SOLE_RADIUS_LATERAL_M if radius_lateral_m is None else radius_lateral_m
    r_x = SOLE_RADIUS_FORE_AFT_M if radius_fore_aft_m is None else radius_fore_aft_m
    lateral = (r_y - math.sqrt(r_y * r_y - y_m * y_m)) - (r_y - math.sqrt(r_y * r_y - SOLE_INNER_Y_M ** 2))
    return lateral + (r_x - math.sqrt(r_x * r_x - x_m * x_m))


def sole_vertices(side: str, radius_lateral_m: float | None = None,
                  radius_fore_aft_m: float | None = None, grid: int = GRID) -> np.ndarray:
    """(n, 3) vertices of the left ("l") or right ("r") sole in its mesh frame (m):
    origin at mid-width and mid-length, z = 0 at the sole's lowest point (the inner edge).
    The radii default to the model's (sole_height_m); grid: points per side of the cut."""
    if side not in ("l", "r"):
        raise InvalidValue(f"side {side!r}: 'l' or 'r'")
    if not (isinstance(grid, int) and 2 <= grid <= 200):
        raise InvalidValue(f"sole grid {grid!r}: an integer in [2, 200]")
    y_mid = sole_mid_y_m()
    pts = []
    for y in np.linspace(SOLE_INNER_Y_M, SOLE_OUTER_Y_M, grid):
        u = (y - SOLE_INNER_Y_M) / (SOLE_OUTER_Y_M - SOLE_INNER_Y_M)   # 0 inner edge .. 1 outer edge
        half_len = SOLE_HALF_LENGTH_M * math.sqrt(max(0.0, 1.0 - u * u))
        for x in np.linspace(-half_len, half_len, grid):
            pts.append((x, y - y_mid, sole_height_m(x, y, radius_lateral_m, radius_fore_aft_m)))
            pts.append((x, y - y_mid, SOLE_TOP_M))
    v = np.unique(np.round(np.array(pts), 7), axis=0)
    if side == "r":
        v[:, 1] *= -1.0
    return v


#: a foot centred under its hip (alternative model, README "Feet under the hips"): the soles' length,
#: 60 mm wide, the soles' fore-aft radius out to the toe and a sideways radius about its own centre line
HIP_FOOT_HALF_WIDTH_M = 0.030
HIP_FOOT_RADIUS_LATERAL_M = 0.09


def hip_foot_vertices(radius_lateral_m: float = HIP_FOOT_RADIUS_LATERAL_M,
                      radius_fore_aft_m: float = SOLE_RADIUS_FORE_AFT_M, grid: int = GRID) -> np.ndarray:
    """(n, 3) vertices of a foot centred under its hip, in its mesh frame (m): origin at the centre
    of its elliptical outline (SOLE_HALF_LENGTH_M x HIP_FOOT_HALF_WIDTH_M), z = 0 at its lowest
    point; the surface has the two constant radii out to its edge (unlike an ellipsoid, whose
    curvature radius shrinks away from the bottom). The same for both feet."""
    if not (isinstance(grid, int) and 2 <= grid <= 200):
        raise InvalidValue(f"foot grid {grid!r}: an integer in [2, 200]")
    least = max(HIP_FOOT_HALF_WIDTH_M, SOLE_HALF_LENGTH_M)     # a smaller radius cannot span the outline
    for name, r in (("radius_lateral_m", radius_lateral_m), ("radius_fore_aft_m", radius_fore_aft_m)):
        if not (math.isfinite(r) and r > least):
            raise InvalidValue(f"{name} {r}: must be above the foot's half-length, {least} m")
    pts = []
    for y in np.linspace(-HIP_FOOT_HALF_WIDTH_M, HIP_FOOT_HALF_WIDTH_M, grid):
        u = y / HIP_FOOT_HALF_WIDTH_M
        half_len = SOLE_HALF_LENGTH_M * math.sqrt(max(0.0, 1.0 - u * u))
        for x in np.linspace(-half_len, half_len, grid):
            z = (radius_lateral_m - math.sqrt(radius_lateral_m ** 2 - y * y)
                 + radius_fore_aft_m - math.sqrt(radius_fore_aft_m ** 2 - x * x))
            pts.append((x, y, z))
            pts.append((x, y, SOLE_TOP_M))
    return np.unique(np.round(np.array(pts), 7), axis=0)


def obj_text(side: str) -> str:
    """The sole as a Wavefront OBJ (vertices only: MuJoCo takes the convex hull)."""
    lines = [f"# Pengu {'left' if side == 'l' else 'right'} sole, generated by pengu_sim.model.feet - do not edit"]
    lines += [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in sole_vertices(side)]
    return "\n".join(lines) + "\n"


def write_assets(folder: Path = ASSETS) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for side in ("l", "r"):
        path = folder / f"foot_{side}.obj"
        path.write_text(obj_text(side))
        out.append(path)
    return out


if __name__ == "__main__":
    for p in write_assets():
        print(f"wrote {p}")
