"""The part-feeder scene: a belt carries a rectangular part past N hinged fences.

World frame: the belt's plane is x–y, the belt runs along +x at ``belt_speed`` between y = ±``belt_width``/2 (no
gravity in the plane: the belt carries the part's weight). The part, a 2a × 2b box (a ≥ b: its long axis is its
x axis) on slide joints x, y and a hinge θ, is driven by the belt's traction, viscous and uniform over its
footprint: F = −c (v − v_b e_x) at its centre and τ = −c (a² + b²)/3 · ω, exactly the resultant of a traction
−c/A (v(r) − v_b e_x) per unit area (joint damping c on x and y, c (a² + b²)/3 on θ, and the belt's pull
c v_b on x as a motor). The target orientation is θ ≡ 0 (mod π): the long axis along the belt.

Fence k (1 … N) is a paddle (a capsule of length ``fence_length``) hinged at (x_k, −``belt_width``/2 −
``fence_gap``), x_k = ``first_fence`` + (k − 1) ``spacing``, on a hinge φ_k under a force-limited position servo:
φ = 0 lies along the belt's edge pointing downstream (retracted, off the belt), φ = π/2 across the belt
(extended). Collision pairs: part–paddle only (one pair per fence); paddles do not touch each other.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class Params:
    """Geometry, physics, controller, detector and failure constants (static: hashed into compiled code)."""

    fences: int = 2                 # N, 1 … 4 in the scene
    half_length: float = 0.02       # a: the part's half-extent along its long axis
    half_width: float = 0.01        # b
    part_mass: float = 0.05
    traction: float = 2.5           # c, N·s/m: the belt's viscous traction on the part
    belt_speed: float = 0.2         # v_b, m/s
    belt_width: float = 0.08
    fence_length: float = 0.085
    fence_radius: float = 0.004
    fence_gap: float = 0.006        # the hinge's distance outside the belt's edge
    first_fence: float = 0.08       # x_1
    spacing: float = 0.16           # x_{k+1} − x_k: more than a fence's swept region and the part's reach
    fence_mass: float = 0.02
    fence_armature: float = 1e-3    # kg·m² on the hinge (the paddle's drive)
    fence_kp: float = 4.0           # N·m/rad
    fence_damping: float = 0.1      # N·m·s/rad
    fence_torque: float = 2.0       # N·m: servo torque limit
    friction: float = 0.8           # part–paddle μ
    extend_speed: float = 8.0       # rad/s: the set-point's rate when extending (retracting: a step to 0) ...
    sweep_speed: float = 1.5        # ... and sweeping (slowing, jaxsim.part_feeder.sim: the part turns with it)
    contact_solref: tuple[float, float] = (0.02, 1.0)
    contact_solimp: tuple[float, ...] = (0.9, 0.95, 0.001, 0.5, 2.0)
    timestep: float = 0.01
    solver: str = "CG"
    jacobian: str = "sparse"
    solver_iterations: int = 10
    ls_iterations: int = 5
    start_min: float = -0.04        # the part's start (x), drawn in [start_min, start_max] (arrive: x crosses 0)
    start_max: float = -0.01
    offset_max: float = 0.01        # |y| of the part at its start
    contact_dist: float = 0.001     # m: contact made below this part–paddle distance ...
    lost_dist: float = 0.003        # ... lost above this one
    settle_speed: float = 0.005     # m/s: a part touching a fence is settled below this speed ...
    settle_spin: float = 0.05       # rad/s: ... and this turning rate
    orient_tol: float = 0.1         # rad: oriented within this of θ ≡ 0, misoriented of θ ≡ π/2 (mod π) ...
    orient_keep: float = 0.2        # ... and stays so within this (hysteresis)
    reach_margin: float = 0.03      # reach_k: the part's centre past x_k − this
    pass_margin: float = 0.03       # passed_k: the part's centre past x_k + fence_length + this
    exit_tol: float = 0.1           # rad: a part leaves in the target orientation within this of θ ≡ 0 (mod π)
    stall_speed: float = 0.005      # m/s: the part is stalled below this speed and ...
    stall_spin: float = 0.05        # rad/s: ... this turning rate ...
    jam_steps: int = 150            # ... and jammed after this many env-steps stalled

    def __post_init__(self) -> None:
        if not 1 <= self.fences <= 4:
            raise ValueError(f"the part-feeder scene has 1 to 4 fences, not {self.fences}")

    @property
    def fence_x(self) -> np.ndarray:
        """float[N]: x_k, the fences' hinge lines."""
        return self.first_fence + self.spacing * np.arange(self.fences)

    @property
    def hinge_y(self) -> float:
        return -self.belt_width / 2 - self.fence_gap

    @property
    def exit_x(self) -> float:
        """Where the part has passed the last fence (passed_N)."""
        return float(self.fence_x[-1]) + self.fence_length + self.pass_margin

    @property
    def rot_damping(self) -> float:
        """c (a² + b²)/3: the belt's rotational traction."""
        return self.traction * (self.half_length ** 2 + self.half_width ** 2) / 3


def mjcf_xml(p: Params) -> str:
    """The MJCF model: part (part_x, part_y, part_r), then the fences' hinges f{k} with position servos; the last
    actuator is the belt's pull on part_x (its control is c v_b)."""
    solref, solimp = " ".join(map(str, p.contact_solref)), " ".join(map(str, p.contact_solimp))
    bodies, pairs, acts = [], [], []
    for k, x in enumerate(p.fence_x):
        bodies.append(
            f'<body name="fence{k}" pos="{x} {p.hinge_y} 0">'
            f'<joint name="f{k}" type="hinge" axis="0 0 1" damping="{p.fence_damping}" '
            f'armature="{p.fence_armature}"/>'
            f'<geom name="paddle{k}" type="capsule" fromto="0 0 0 {p.fence_length} 0 0" '
            f'size="{p.fence_radius}" mass="{p.fence_mass}"/></body>')
        pairs.append(f'<pair geom1="paddle{k}" geom2="part" condim="3" friction="{p.friction} {p.friction}" '
                     f'solref="{solref}" solimp="{solimp}"/>')
        acts.append(f'<position joint="f{k}" kp="{p.fence_kp}" forcelimited="true" '
                    f'forcerange="{-p.fence_torque} {p.fence_torque}"/>')
    acts.append('<motor joint="part_x" gear="1"/>')
    return f"""<mujoco model="part_feeder">
  <option timestep="{p.timestep}" iterations="{p.solver_iterations}" ls_iterations="{p.ls_iterations}"
          solver="{p.solver}" jacobian="{p.jacobian}" gravity="0 0 0"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <body name="part">
      <joint name="part_x" type="slide" axis="1 0 0" damping="{p.traction}"/>
      <joint name="part_y" type="slide" axis="0 1 0" damping="{p.traction}"/>
      <joint name="part_r" type="hinge" axis="0 0 1" damping="{p.rot_damping}"/>
      <geom name="part" type="box" size="{p.half_length} {p.half_width} 0.01" mass="{p.part_mass}"/>
    </body>
    {''.join(bodies)}
  </worldbody>
  <contact>{''.join(pairs)}</contact>
  <actuator>{''.join(acts)}</actuator>
</mujoco>"""


def load_system(p: Params):
    """The Brax ``System`` of the scene (MJX backend)."""
    from jaxsim.scenarios.base import mjcf_system

    return mjcf_system(mjcf_xml(p))


EXTENDED = math.pi / 2
"""φ of an extended fence (across the belt); retracted is 0."""
