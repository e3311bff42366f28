"""FE foam backrest as a MuJoCo 4 flex, for the ``FE`` backrest contact model.

The seed paper's ``FE`` backrest is a polyurethane foam block of 1523 four-node
tetrahedra in contact with the occupant's back (friction 1.2). Here it is a
``<flexcomp type="grid" dim="3">``: a regular grid of points split into
tetrahedra (6 per grid cell), elastic by MuJoCo's Saint Venant-Kirchhoff flex
``<elasticity>`` (Young's modulus in Pa, Poisson's ratio, Rayleigh damping in s),
its rear face pinned to the backrest body.

Frame of the backrest body (the one passed to :func:`add_foam_backrest`):
z normal to the backrest surface pointing towards the occupant's back, x along
the backrest upwards, y lateral. The foam fills ``0 <= z <= thickness_m``
(rear face on z = 0, pinned; front face on z = thickness_m, in contact),
``|x - x0| <= height_m / 2`` and ``|y - y0| <= width_m / 2``.

Facts measured with mujoco 4.0.1 (see ``benchmarks/bench_foam.py`` and
``tests/seat/test_foam.py``):

- flex ``<elasticity>`` is refused at run time under ``implicit`` and
  ``implicitfast``; it needs ``integrator="discrete"`` (implicit in position, with
  solver ``Newton`` or ``CG``; ``PGS`` and noslip are refused) or an explicit
  ``Euler``/``RK4`` with a very small step. :func:`foam_option_requirements`
  returns what the enclosing ``<option>`` must say.
- the reduced parametrisations ``dof="trilinear"`` / ``"quadratic"`` keep the
  1500 tetrahedra for collision and stiffness quadrature but have only
  3 x (number of interpolation nodes) degrees of freedom; they work with pinning
  and contact. ``dof="full"`` (3 dof per grid point, ~1000 dof) costs ~30x more
  per step and the back sinks deep into the light surface vertices (see the
  lead's report), so it is not the default.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from ..mjcf import fmt

#: Degree-of-freedom parametrisations of a flexcomp that this module supports.
DOF_CHOICES: tuple[str, ...] = ("full", "trilinear", "quadratic")

#: Default foam damping ``FoamParams.damping_s`` (s): the CONFIRMED (secondary) loss tangent
#: 0.17 of viscoelastic foam at 1 Hz (Ge C, Rice B (2018) Polymer Testing 72:187-195, as in
#: /work/shared/reference/foam_properties.csv) matched by the Kelvin-Voigt flex at 1 Hz,
#: ``beta = eta / (2 pi f)`` = 0.0271 s. Above 1 Hz the flex's loss tangent grows (0.85 at 5 Hz).
FOAM_DAMPING_S = 0.17 / (2.0 * math.pi * 1.0)


@dataclass(frozen=True)
class FoamParams:
    """Material, geometry and discretisation of the foam backrest block.

    Parameters
    ----------
    density_kg_m3 : float
        Foam density (kg/m3). Default 55: middle of the 45-70 kg/m3 range of
        moulded HR seat foam (UNVERIFIED-RECALL; order of magnitude only).
    young_modulus_pa : float
        Young's modulus of the linear (Saint Venant-Kirchhoff) flex material (Pa).
        Default 100 kPa: inside the 20-150 kPa compression modulus of seat foam
        (UNVERIFIED-RECALL), between the CONFIRMED (secondary) 130 kPa of a PU
        acoustic foam and the CONFIRMED (secondary) 200 kPa storage modulus of
        viscoelastic foam, which is firmer than a backrest needs.
    poisson_ratio : float
        Poisson's ratio, in [0, 0.5). Default 0.3, the CONFIRMED (secondary) value
        of PU acoustic foam.
    damping_s : float
        MuJoCo ``<elasticity damping>``: a stiffness-proportional Rayleigh
        coefficient beta (s), damping matrix ``beta * K``. For a harmonic strain at
        angular frequency w this is a Kelvin-Voigt solid with loss tangent
        ``eta = w * beta`` and loss per cycle over maximum stored energy
        ``2 * pi * eta``. Default :data:`FOAM_DAMPING_S` = 0.17 / (2 pi 1 Hz) =
        0.0271 s: the CONFIRMED (secondary) loss tangent 0.17 of viscoelastic foam
        at 1 Hz (Ge & Rice 2018, ``foam_properties.csv``), matched at the frequency
        it is tabulated at. Kelvin-Voigt loss grows with frequency, unlike real foam
        (nearly constant loss), so above 1 Hz the model's foam is lossier than the
        tabulated figure: eta = 0.51 at 3 Hz (FE's lateral sway mode) and 0.85 at
        5 Hz (the vertical resonance), 5 times the 0.17. The other CONFIRMED
        (secondary) figure, the loss factor 0.1 of an acoustic PU foam, has no
        frequency and is for a foam that is not seat foam. Until 2026-12-15 the
        default was 0.0025 s (eta = 0.031 at 2 Hz), chosen for the 15-30 %
        hysteresis loss of seat foam (UNVERIFIED-RECALL) and held there by the
        explicit Euler step, under which the flex diverges once
        ``damping_s * young_modulus_pa * timestep`` exceeds about 0.5 Pa.s2
        (measured with the indentation test: 0.008 s diverges at 96 kPa and 1 ms,
        0.005 s at 250 kPa). The FE scene and the indentation test now use MuJoCo's
        ``discrete`` integrator, which integrates the flex implicitly and has no
        such limit.
    friction : float
        Sliding friction coefficient of the foam surface (-). Default 1.2 (GIVEN).
    thickness_m, width_m, height_m : float
        Block size (m) along the backrest normal (z), laterally (y) and upwards
        (x). Defaults 0.08 x 0.45 x 0.50 m: ASSUMED car-seat backrest foam size
        (no reference row); 80 mm matches the CONFIRMED minimum cushion foam
        thickness (>80 mm).
    n_elements_target : int
        Wanted number of tetrahedra (GIVEN: 1523). The grid gets 6 tetrahedra
        per cell; see :meth:`grid_cells` for the count actually produced.
    dof : str
        ``"trilinear"`` (default), ``"quadratic"`` or ``"full"``. Trilinear and
        quadratic keep every tetrahedron for collision and stiffness but move the
        vertices by interpolation over a coarse node grid.
    cellcount : tuple of int
        Cells of the interpolation grid (x, y, z) for trilinear / quadratic dof.
        Default (2, 2, 1): one free node at the middle of the front face, so the
        foam can take up a local indentation and shear under the back.
    radius_m : float
        Collision radius of the flex elements (m).
    """

    density_kg_m3: float = 55.0
    young_modulus_pa: float = 100e3
    poisson_ratio: float = 0.3
    damping_s: float = FOAM_DAMPING_S
    friction: float = 1.2
    thickness_m: float = 0.08
    width_m: float = 0.45
    height_m: float = 0.50
    n_elements_target: int = 1523
    dof: str = "trilinear"
    cellcount: tuple[int, int, int] = (2, 2, 1)
    radius_m: float = 0.001

    def __post_init__(self) -> None:
        positive = {
            "density_kg_m3": self.density_kg_m3,
            "young_modulus_pa": self.young_modulus_pa,
            "thickness_m": self.thickness_m,
            "width_m": self.width_m,
            "height_m": self.height_m,
        }
        for key, value in positive.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"FoamParams.{key} must be finite and > 0, got {value!r}")
        if not (0.0 <= self.poisson_ratio < 0.5):
            raise ValueError(f"FoamParams.poisson_ratio must be in [0, 0.5), got {self.poisson_ratio!r}")
        if not (math.isfinite(self.damping_s) and self.damping_s > 0.0):
            # MuJoCo 4.0.1 warns that a flex with zero elastic damping "has no
            # passive forces"; zero damping is also unphysical for foam.
            raise ValueError(f"FoamParams.damping_s must be finite and > 0, got {self.damping_s!r}")
        if not (math.isfinite(self.friction) and self.friction >= 0.0):
            raise ValueError(f"FoamParams.friction must be finite and >= 0, got {self.friction!r}")
        if not (math.isfinite(self.radius_m) and 0.0 <= self.radius_m < 0.1 * self.thickness_m):
            raise ValueError(
                f"FoamParams.radius_m must be in [0, thickness_m / 10), got {self.radius_m!r}")
        if not (isinstance(self.n_elements_target, int) and self.n_elements_target >= 6):
            raise ValueError(
                f"FoamParams.n_elements_target must be an int >= 6, got {self.n_elements_target!r}")
        if self.dof not in DOF_CHOICES:
            raise ValueError(f"FoamParams.dof must be one of {DOF_CHOICES}, got {self.dof!r}")
        if (len(self.cellcount) != 3
                or not all(isinstance(c, int) and c >= 1 for c in self.cellcount)):
            raise ValueError(
                f"FoamParams.cellcount must be three ints >= 1, got {self.cellcount!r}")

    @property
    def volume_m3(self) -> float:
        """Block volume (m3)."""
        return self.thickness_m * self.width_m * self.height_m

    @property
    def mass_kg(self) -> float:
        """Block mass (kg) = density x volume."""
        return self.density_kg_m3 * self.volume_m3

    def grid_cells(self) -> tuple[int, int, int]:
        """Grid cells (along x = height, y = width, z = thickness) of the tetrahedral mesh.

        Chooses the cell counts whose 6 * cx * cy * cz tetrahedra are within 5 %
        of ``n_elements_target`` with the most nearly cubic cells, with at least
        2 cells through the thickness.
        """
        target = self.n_elements_target
        best: tuple[float, tuple[int, int, int]] | None = None
        for cz in range(2, 13):
            for cx in range(1, 200):
                cy = max(1, round(target / (6.0 * cx * cz)))
                n = 6 * cx * cy * cz
                rel = abs(n - target) / target
                sides = (self.height_m / cx, self.width_m / cy, self.thickness_m / cz)
                aspect = max(sides) / min(sides)
                cost = aspect + (0.0 if rel <= 0.05 else 1e3 * rel)
                if best is None or cost < best[0] - 1e-12:
                    best = (cost, (cx, cy, cz))
        assert best is not None
        return best[1]

    @property
    def n_elements(self) -> int:
        """Number of tetrahedra the flexcomp grid will have (6 per cell)."""
        cx, cy, cz = self.grid_cells()
        return 6 * cx * cy * cz

    def loss_factor(self, freq_hz: float) -> float:
        """Loss tangent ``eta = 2 pi f beta`` of the Kelvin-Voigt flex material at ``freq_hz`` (Hz)."""
        return 2.0 * math.pi * freq_hz * self.damping_s

    def loss_per_cycle(self, freq_hz: float) -> float:
        """Energy lost per harmonic cycle / maximum stored elastic energy, ``2 pi eta`` (-)."""
        return 2.0 * math.pi * self.loss_factor(freq_hz)


def add_foam_backrest(
    body: ET.Element,
    params: FoamParams,
    *,
    name: str = "foam",
    center_m: tuple[float, float] = (0.0, 0.0),
    contype: int = 1,
    conaffinity: int = 1,
    priority: int = 1,
    condim: int = 3,
    solref: tuple[float, float] | None = (0.002, 1.0),
    solimp: tuple[float, ...] | None = (0.99, 0.999, 0.001),
    rgba: tuple[float, float, float, float] = (0.9, 0.8, 0.5, 1.0),
) -> None:
    """Append the foam block as a ``<flexcomp>`` to the backrest ``<body>`` element.

    Parameters
    ----------
    body : xml.etree.ElementTree.Element
        The backrest ``<body>`` (rigid; it may sit on jointed ancestors). Axes:
        z normal to the backrest towards the occupant, x upwards, y lateral.
    params : FoamParams
        Material, size and discretisation.
    name : str
        Flexcomp name; MuJoCo names the generated bodies ``{name}_{i}``.
    center_m : tuple of float
        (x, y) of the block centre in the body frame (m).
    contype, conaffinity, condim, priority, solref, solimp
        Passed to ``<contact>``. With ``priority`` higher than the occupant geoms'
        (default 1 vs geom default 0) the foam's friction is used for its
        contacts; at equal priority MuJoCo takes the larger of the two frictions.
        Self collision is off. ``solref`` defaults to a 2 ms time constant: with
        MuJoCo's default 20 ms the soft contact is a spring-damper in series with
        the foam that is about as compliant as the foam itself and dominates the
        hysteresis (measured loss tangent 0.15 whatever the foam damping).
        ``solimp`` defaults to impedance 0.99-0.999: with MuJoCo's 0.9-0.95 the
        soft friction lets the back creep down a 20 deg slope at 20-35 mm/s
        although 1.2 > tan 20 deg (noslip, the usual cure, is refused with flex
        under the discrete integrator); 0.999-0.9999 creeps less but makes the
        contact itself dissipate (loss 50 % per cycle instead of 20 %).
    rgba : tuple of float
        Colour.

    Notes
    -----
    The rear face (z = 0) is pinned to ``body``: grid points for ``dof="full"``,
    interpolation nodes for ``"trilinear"`` / ``"quadratic"``. The enclosing model
    must use :func:`foam_option_requirements`.
    """
    if body.tag != "body":
        raise ValueError(f"add_foam_backrest needs a <body> element, got <{body.tag}>")
    if not name:
        raise ValueError("add_foam_backrest: name must be a non-empty string")
    if condim not in (1, 3, 4, 6):
        raise ValueError(f"add_foam_backrest: condim must be 1, 3, 4 or 6, got {condim!r}")
    cx, cy, cz = params.grid_cells()
    count = (cx + 1, cy + 1, cz + 1)
    spacing = (params.height_m / cx, params.width_m / cy, params.thickness_m / cz)
    attrib = {
        "name": name,
        "type": "grid",
        "dim": "3",
        "count": fmt(count),
        "spacing": fmt(spacing),
        # the grid is centred on pos
        "pos": fmt((center_m[0], center_m[1], 0.5 * params.thickness_m)),
        "mass": f"{params.mass_kg:.9g}",
        "radius": f"{params.radius_m:.9g}",
        "rgba": fmt(rgba),
        "dof": params.dof,
    }
    if params.dof == "full":
        pin_max = (count[0] - 1, count[1] - 1)
    else:
        attrib["cellcount"] = fmt(params.cellcount)
        per_cell = 1 if params.dof == "trilinear" else 2
        pin_max = (per_cell * params.cellcount[0], per_cell * params.cellcount[1])
    flex = ET.SubElement(body, "flexcomp", attrib)
    ET.SubElement(flex, "elasticity", {
        "young": f"{params.young_modulus_pa:.9g}",
        "poisson": f"{params.poisson_ratio:.9g}",
        "damping": f"{params.damping_s:.9g}",
    })
    contact = {
        "friction": f"{params.friction:.9g} 0.005 0.0001",
        "condim": str(condim),
        "contype": str(contype),
        "conaffinity": str(conaffinity),
        "priority": str(priority),
        "selfcollide": "none",
    }
    if solref is not None:
        contact["solref"] = fmt(solref)
    if solimp is not None:
        contact["solimp"] = fmt(solimp)
    ET.SubElement(flex, "contact", contact)
    ET.SubElement(flex, "pin", {"gridrange": fmt((0, 0, 0, pin_max[0], pin_max[1], 0))})


def foam_option_requirements(params: FoamParams) -> dict:
    """What the enclosing MJCF needs so that the foam flex compiles and is stable.

    Returns
    -------
    dict
        ``"option"``: attributes for ``<option>`` (strings, set them as given);
        ``"timestep_max_s"``: largest time step (s) measured stable for this
        ``dof`` with ``integrator="discrete"``; ``"timestep_max_euler_s"``: the same
        with ``Euler`` (None: not stable at 0.1 ms); ``"forbidden"``: settings MuJoCo
        4.0.1 refuses or that break the foam; ``"notes"``: one-line reasons.
    """
    # measured (benchmarks/bench_foam.py, check scene, 1 s): discrete stable at
    # 1, 2, 4 and 8 ms for trilinear and quadratic (8 ms is the largest tried);
    # full only tried at 1 ms. Euler: trilinear stable at 1 ms, quadratic only at
    # 0.1 ms, full diverges at 0.1 ms.
    tmax = 0.001 if params.dof == "full" else 0.008
    tmax_euler = {"full": None, "trilinear": 0.001, "quadratic": 0.0001}[params.dof]
    return {
        "option": {
            "integrator": "discrete",
            "solver": "Newton",
            "cone": "elliptic",
            "noslip_iterations": "0",
        },
        "timestep_max_s": tmax,
        "timestep_max_euler_s": tmax_euler,
        "forbidden": (
            "integrator implicit / implicitfast (flex elasticity refused at run time)",
            "solver PGS and noslip_iterations > 0 with integrator discrete",
            "flex <edge stiffness/damping> with integrator discrete",
            "mocap parent body for the foam (no velocity for elastic damping)",
            "sleep flag without island flag under discrete",
        ),
        "notes": (
            "discrete integrates flex elasticity and damping implicitly inside the constraint solve",
            "Euler works for dof trilinear at 1 ms, quadratic needs <= 0.1 ms, full diverges even at 0.1 ms",
            "cone elliptic: friction creep on a 20 deg slope 1.5 mm/s instead of 5 mm/s (pyramidal)",
        ),
    }


def build_foam_check_scene(
    params: FoamParams,
    *,
    incline_rad: float = 0.0,
    back_mass_kg: float = 30.0,
    back_semi_axes_m: tuple[float, float, float] = (0.18, 0.15, 0.10),
    back_friction: float = 0.0,
    timestep_s: float = 0.001,
    integrator: str | None = None,
    solver: str | None = None,
    rigid_backrest: bool = False,
) -> str:
    """Standalone check scene (MJCF string): foam on a fixed base, a rigid ellipsoid "back" on it.

    The base body ``base`` is fixed to the world and tilted by ``incline_rad`` about
    world y (0: foam face horizontal, facing up). The back ``back`` (geom
    ``back_geom``) is an ellipsoid with semi-axes (x, y, z) in the base frame,
    starting 1 mm above the foam face, with slide joints ``back_x``, ``back_y``,
    ``back_z`` along the base axes (no rotation). With ``rigid_backrest`` a box
    geom ``rigid_foam`` of the same size replaces the flex. ``back_friction`` is
    the back geom's friction; the foam's contact priority makes the foam's
    friction win. Integrator and solver default to :func:`foam_option_requirements`.
    """
    req = foam_option_requirements(params)["option"]
    option = dict(req)
    option["timestep"] = f"{timestep_s:.9g}"
    if integrator is not None:
        option["integrator"] = integrator
    if solver is not None:
        option["solver"] = solver
    root = ET.Element("mujoco", {"model": "foam_check"})
    ET.SubElement(root, "option", option)
    world = ET.SubElement(root, "worldbody")
    euler = f"0 {math.degrees(incline_rad):.9g} 0"
    base = ET.SubElement(world, "body", {"name": "base", "euler": euler})
    ET.SubElement(base, "geom", {
        "name": "base_plate", "type": "box", "contype": "0", "conaffinity": "0",
        "size": fmt((0.5 * params.height_m, 0.5 * params.width_m, 0.005)),
        "pos": "0 0 -0.005", "rgba": "0.3 0.3 0.3 1"})
    if rigid_backrest:
        ET.SubElement(base, "geom", {
            "name": "rigid_foam", "type": "box", "priority": "1",
            "size": fmt((0.5 * params.height_m, 0.5 * params.width_m, 0.5 * params.thickness_m)),
            "pos": fmt((0.0, 0.0, 0.5 * params.thickness_m)),
            "friction": f"{params.friction:.9g} 0.005 0.0001"})
    else:
        add_foam_backrest(base, params)
    a, b, c = back_semi_axes_m
    z0 = params.thickness_m + params.radius_m + c + 0.001
    frame = ET.SubElement(world, "frame", {"euler": euler})
    back = ET.SubElement(frame, "body", {"name": "back", "pos": fmt((0.0, 0.0, z0))})
    for axis, vec in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1")):
        ET.SubElement(back, "joint", {"name": f"back_{axis}", "type": "slide", "axis": vec})
    ET.SubElement(back, "geom", {
        "name": "back_geom", "type": "ellipsoid", "size": fmt((a, b, c)),
        "mass": f"{back_mass_kg:.9g}", "friction": f"{back_friction:.9g} 0.005 0.0001",
        "rgba": "0.8 0.5 0.4 1"})
    return ET.tostring(root, encoding="unicode")
