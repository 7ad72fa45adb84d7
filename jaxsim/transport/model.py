"""The transport scene: N disk robots push a box to a goal on a horizontal floor.

World frame: the floor's plane is x–y (no gravity in it: the floor carries the weights). The object is unevenly
loaded: the floor's friction on it is a viscous drag centred at its *friction centre*, a point on its long axis
(local (0, e)) drawn per episode, |e| ≤ ``load_offset`` times the outer slots' |y|; a uniform drag about the
centre of ``rot_drag`` resists its turning. The goal is at (``goal_distance``, 0), the object (a 2a_x × 2a_y box on
slide joints x, y and a hinge θ) starts near the origin with its rear face (local x = −a_x) toward the robots.
Robot j (0-based) is a disk of radius r on slide joints x, y (its joint coordinates are its centre, world) with a
velocity servo on each (force-limited). Its slot is on the rear face at local y_j = (j − (N − 1)/2) · ``spacing``.

Each robot's route, waypoints 0 … 4 (:func:`waypoints`): its depot (world), the lane-out point ``lane_out`` ahead
of it (world), then, in the object's frame, its pre-stage and staging points behind its slot, and the slot (the
robot's centre touching the face). The depots are a row of lanes ``spacing`` apart, robot j's in lane j or, where
an episode swaps the pair (2m, 2m + 1), in its partner's: the two routes then cross between the lane-out and the
pre-stage rows, the only place where two routes meet.

Collision pairs: robot–object only (one MJX contact slot per robot). Robots do not collide with each other in
the simulation: a robot–robot collision is the physical failure of their disks overlapping.
"""
from __future__ import annotations

import dataclasses

import numpy as np

WAYPOINTS = ("depot", "lane_out", "pre_stage", "staging", "slot")
DEPOT, LANE_OUT, PRE_STAGE, STAGING, SLOT = range(5)


@dataclasses.dataclass(frozen=True)
class Params:
    """Geometry, physics, controller and detector constants (static: hashed into compiled code)."""

    robots: int = 4                  # N, 3 … 6 in the scene
    radius: float = 0.02             # r: a robot's disk
    robot_mass: float = 1.0
    servo_kv: float = 40.0           # N·s/m: each axis' velocity servo ...
    servo_force: float = 40.0        # ... and its force limit (N)
    spacing: float = 0.14            # m between slots (and between depot lanes)
    half_depth: float = 0.06         # a_x; a_y = N · spacing / 2
    object_mass: float = 4.0
    drag: float = 40.0               # N·s/m: the floor's drag on the object at its friction centre ...
    rot_drag_factor: float = 1.0     # ... and about z: this times drag · (a_x² + a_y²) / 3 (a uniform floor drag)
    load_offset: float = 0.7         # the friction centre's |e| at most this times the outer slots' |y|
    friction: float = 0.5            # robot–object μ
    contact_solref: tuple[float, float] = (0.04, 1.0)
    contact_solimp: tuple[float, ...] = (0.9, 0.95, 0.001, 0.5, 2.0)
    timestep: float = 0.02
    solver: str = "CG"
    solver_iterations: int = 10
    ls_iterations: int = 4
    staging: float = 0.10            # m: the staging point behind the slot ...
    pre_stage: float = 0.08          # ... the pre-stage point behind that ...
    crossing: float = 0.16           # ... the lane-out row behind that (the routes' oblique leg) ...
    lane_out: float = 0.12           # ... and the depot row behind that
    speed: float = 0.8               # m/s: a robot's top speed on its route
    gain: float = 12.0               # 1/s: its position gain toward a waypoint
    hold_gain: float = 40.0          # 1/s: a docked robot's gain on its slot (the formation's stiffness)
    reach: float = 0.03              # m: a waypoint passed within this
    approach: float = 0.01           # m: a docking robot's set-point inside the face until it touches
    settle: float = 0.01             # m: the safe stop reached within this
    push_speed: float = 0.4          # m/s: the team's push speed ...
    push_accel: float = 4.0          # m/s²: the team's speed ramps up at this, and down at ...
    stop_decel: float = 2.0          # ... this (less than the floor's drag decelerates the object: the pushers
                                     # keep their formation on it until the team is still)
    rest_speed: float = 0.01         # m/s: the object at rest below this ...
    rest_spin: float = 0.02          # ... and this (rad/s)
    goal_gain: float = 3.0           # 1/s: ... slowed toward the goal: min(push_speed, goal_gain · (goal − x))
    press: float = 0.004             # m: a pusher's set-point inside the face at full push speed
    goal_distance: float = 0.4       # m
    goal_tol: float = 0.02           # m: at_goal within this along the path (x) ...
    goal_leave: float = 0.04         # ... left_goal beyond this (or beyond the lateral tolerance) ...
    goal_lateral: float = 0.05       # ... within this across it (y)
    goal_angle: float = 0.1          # rad
    contact_dist: float = 0.002      # m: contact made below this robot–face distance ...
    lost_dist: float = 0.01          # ... and lost above this
    near_gap: float = 0.06           # m: near when two disks' gap is below this ...
    clear_gap: float = 0.08          # ... clear when every gap is above this
    slip_angle: float = 0.1          # rad: slip when the object has turned this far from the push heading ...
    aligned_angle: float = 0.05      # ... aligned below this
    lost_angle: float = 0.3          # rad: the object lost when turned this far ...
    lost_offset: float = 0.1         # ... or this far (m) off its path
    offset_max: float = 0.01         # m: the object starts this far (x, y) from the origin at most ...
    angle_max: float = 0.02          # rad: ... and turned by at most this

    def __post_init__(self) -> None:
        if not 3 <= self.robots <= 6:
            raise ValueError(f"the transport scene has 3 to 6 robots, not {self.robots}")

    @property
    def half_width(self) -> float:
        """a_y: the rear face holds the N slots and half a spacing beyond the outer ones."""
        return self.robots * self.spacing / 2

    @property
    def lanes(self) -> np.ndarray:
        """float[N]: the slots' (and lanes') y in the object frame."""
        return (np.arange(self.robots) - (self.robots - 1) / 2) * self.spacing

    @property
    def depot_x(self) -> float:
        """The depot row's x (world): behind the object's nominal rear face by the whole route."""
        return -(self.half_depth + self.radius + self.staging + self.pre_stage + self.crossing + self.lane_out)

    @property
    def max_offset(self) -> float:
        """The friction centre's largest |e| (m)."""
        return self.load_offset * (self.robots - 1) * self.spacing / 2

    @property
    def rot_drag(self) -> float:
        return self.rot_drag_factor * self.drag * (self.half_depth ** 2 + self.half_width ** 2) / 3


def mjcf_xml(p: Params) -> str:
    """The MJCF model: object (obj_x, obj_y, obj_r), then per robot j slides x{j}, y{j} with velocity servos."""
    solref, solimp = " ".join(map(str, p.contact_solref)), " ".join(map(str, p.contact_solimp))
    bodies, pairs, acts = [], [], []
    for j in range(p.robots):
        bodies.append(
            f'<body name="robot{j}"><joint name="x{j}" type="slide" axis="1 0 0"/>'
            f'<joint name="y{j}" type="slide" axis="0 1 0"/>'
            f'<geom name="disk{j}" type="sphere" size="{p.radius}" mass="{p.robot_mass}"/></body>')
        pairs.append(f'<pair geom1="disk{j}" geom2="object" condim="3" friction="{p.friction} {p.friction}" '
                     f'solref="{solref}" solimp="{solimp}"/>')
        force = f'forcelimited="true" forcerange="{-p.servo_force} {p.servo_force}"'
        acts.append(f'<velocity joint="x{j}" kv="{p.servo_kv}" {force}/><velocity joint="y{j}" kv="{p.servo_kv}" '
                    f'{force}/>')
    return f"""<mujoco model="transport">
  <option timestep="{p.timestep}" iterations="{p.solver_iterations}" ls_iterations="{p.ls_iterations}"
          solver="{p.solver}" gravity="0 0 0"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <body name="object">
      <joint name="obj_x" type="slide" axis="1 0 0"/>
      <joint name="obj_y" type="slide" axis="0 1 0"/>
      <joint name="obj_r" type="hinge" axis="0 0 1"/>
      <geom name="object" type="box" size="{p.half_depth} {p.half_width} 0.02" mass="{p.object_mass}"/>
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
