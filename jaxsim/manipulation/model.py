"""The manipulation scene: N point fingers lift a square object off its support and turn it, in a vertical plane.

World frame: x horizontal, y up, gravity −g ŷ; the object (a 2a × 2a square, one body on slide joints x, y and a
hinge θ) starts at rest on two support pegs under its bottom face, centre at the origin. Agent i works on one face
of the object (:func:`layout`: faces taken in the order right, left, bottom, top, then round again, so up to two
agents share a face, each in its own lane along it); its base b_i sits ``base_radius`` out from the object's centre
along the face's normal (offset to its lane) and its fingertip must stay in the ring r_min ≤ ‖r_i − b_i‖ ≤ r_max
around it (the seed's workspace T_i, in the agent's own frame). Agent i grasps its face at one of two contact
slots, ``slot_offset`` either side of its lane's centre. The bottom agents reach the object between the pegs.

Physics as a small gripper has it (``Params``, stated in ``docs/manipulation.md``): a 200 g object, fingertip
position servos of 200 N/m limited to 5 N per axis with their own weight compensated (MuJoCo ``gravcomp``, as a
finger's controller does), finger-object friction μ = 0.8, stiff contacts (time constant 20 ms, impedance 0.95:
the grip sinks a fingertip up to 2 mm into the surface,
3 mm on impact). Collision pairs: finger-object and peg-object
only, so MJX has one contact slot per finger and one per peg; finger-finger and
finger-peg overlaps are physical failures (:mod:`jaxsim.manipulation.failures`), not simulated contacts.
"""
from __future__ import annotations

import dataclasses

import numpy as np

N_SLOTS = 2
FACE_ORDER = (0, 2, 3, 1)
"""Faces in the order agents take them: right (+x), left (−x), bottom (−y), top (+y); face k's outward normal is
at angle k·π/2 in the object frame."""


@dataclasses.dataclass(frozen=True)
class Params:
    """Geometry, physics and controller constants (static: hashed into compiled code)."""

    agents: int = 4                 # N fingers, 3 … 8
    half_size: float = 0.1          # object half-width a (square 2a × 2a)
    finger_radius: float = 0.012
    object_mass: float = 0.2        # kg: weight 1.96 N
    gravity: float = 9.81
    object_damping: float = 0.01    # slide joints, N·s/m (air)
    object_rot_damping: float = 0.001
    friction: float = 0.8           # physical μ of the finger-object pair (the slip detector's cone)
    mu_model: float = 0.5           # μ the grasp model assumes for force closure (conservative: closure with
                                    # the narrower cones holds with the real ones too)
    contact_solref: tuple[float, float] = (0.02, 1.0)   # contact time constant (MuJoCo's default, 4 × timestep)
                                    # and damping ratio: 2 × timestep, the least MuJoCo accepts, let 8 gripping
                                    # fingers ring (contact forces up to 9 N from 5 N servos; docs)
    contact_solimp: tuple[float, ...] = (0.95, 0.95, 0.001, 0.5, 2.0)  # impedance 0.95 at any depth
    peg_radius: float = 0.005       # the two support pegs under the bottom face
    peg_x: float = 0.095            # |x| of the pegs (8 mm outside the bottom agents' outer slots)
    kp: float = 200.0               # finger position servo gain, N/m
    kv: float = 5.0
    force_limit: float = 5.0        # actuator force range, N
    contact_force_limit: float = 8.0  # N: rated fingertip load; a normal force above it is a physical failure
    timestep: float = 0.005
    solver_iterations: int = 10
    solver: str = "CG"              # with jacobian="sparse": no LAPACK call in the step (see docs: the hang)
    jacobian: str = "sparse"
    ls_iterations: int = 4          # CG line search: 10 → 4 doubles the speed, same outcomes (docs)
    base_radius: float = 0.25
    r_min: float = 0.04
    r_max: float = 0.25             # the lift and the whole turn within reach of every slot (N ≤ 8): no
                                    # finger may leave a lifted grasp (LIFT_HOLD), so none can relocate there
    home_radius: float = 0.045      # distance from b_i of the free home position (towards the object)
    slot_offset: float = 0.02
    lane_offset: float = 0.045      # |offset| of the two lanes of a face that two agents share
    grip_depth: float = 0.012       # commanded penetration of the set-point: grip force ≈ kp · depth
    approach_depth: float = 0.006
    clearance: float = 0.03         # stand-off when relocating
    lift_height: float = 0.04       # m: ``rotate`` first lifts the grasp reference this far off the pegs ...
    lift_rate: float = 0.1          # m/s
    rotate_rate: float = 1.0        # rad/s: ... then turns it (at most this fast) ...
    turn_gain: float = 10.0         # 1/s: ... at this gain on the orientation error (control.command)
    max_lead: float = 0.15          # rad: most the reference may lead the object
    goal_angle: float = 0.5         # rad: task target orientation
    goal_tol: float = 0.05
    misalign_angle: float = 0.8     # rad: max angle between the agent's push direction and the surface normal
    touch_force: float = 0.05       # N: contact-made threshold on f_n
    slip_ratio: float = 0.95        # a holding contact with |f_t| ≥ slip_ratio · friction · f_n: at the cone's edge
    slip_speed: float = 0.01        # m/s: ... and slides if the finger moves over the surface faster than this
    slip_steps: int = 3             # unstable contact must persist this many steps
    break_dist: float = 0.002       # m: contact-break threshold on the surface distance (hysteresis)
    rest_omega: float = 0.05        # rad/s: the object is at rest below this |ω| ...
    rest_speed: float = 0.005       # m/s: ... its centre slower than this ...
    rest_steps: int = 5             # ... for this many steps in a row (reoriented needs it at rest)
    drop_speed: float = 0.25        # m/s: falling faster than this is a drop (a 3 mm free fall) ...
    drop_depth: float = 0.02        # m: ... and so is sinking this far below the grasp's reference height
    fc_margin: float = 1e-3         # force-closure margin on normalised wrenches
    min_closure_contacts: int = 3
    adjust_steps: int = 20

    def __post_init__(self) -> None:
        if not 3 <= self.agents <= 2 * len(FACE_ORDER):
            raise ValueError(f"the fingers scene has 3 to {2 * len(FACE_ORDER)} agents, not {self.agents}")


def layout(p: Params) -> tuple[np.ndarray, np.ndarray]:
    """Agent i's face (int[N], 0..3 as in :data:`FACE_ORDER`) and its lane centre along the face (float[N], m)."""
    faces = np.array([FACE_ORDER[i % len(FACE_ORDER)] for i in range(p.agents)])
    lanes = np.zeros(p.agents)
    for f in set(faces.tolist()):
        share = np.flatnonzero(faces == f)
        if len(share) == 2:
            lanes[share] = [-p.lane_offset, p.lane_offset]
    return faces, lanes


def face_normals(p: Params) -> np.ndarray:
    """Outward normal of agent i's face in the object frame: float[N, 2]."""
    ang = layout(p)[0] * np.pi / 2
    return np.stack([np.cos(ang), np.sin(ang)], axis=1)


def _tangents(n: np.ndarray) -> np.ndarray:
    return np.stack([-n[:, 1], n[:, 0]], axis=1)


def bases(p: Params) -> np.ndarray:
    """b_i: float[N, 2]."""
    n = face_normals(p)
    return p.base_radius * n + layout(p)[1][:, None] * _tangents(n)


def homes(p: Params) -> np.ndarray:
    """Free home positions of the fingers: float[N, 2] (between base and object, inside the ring)."""
    return bases(p) - p.home_radius * face_normals(p)


def slots(p: Params) -> np.ndarray:
    """Contact slots in the object frame (finger-centre positions on the surface): float[N, 2 slots, 2]."""
    n = face_normals(p)
    t = _tangents(n)
    along = layout(p)[1][:, None] + np.array([p.slot_offset, -p.slot_offset])[None, :]
    return (p.half_size + p.finger_radius) * n[:, None, :] + along[:, :, None] * t[:, None, :]


def pegs(p: Params) -> np.ndarray:
    """Centres of the two support pegs: float[2, 2] (the object's bottom face rests on them at y = −a)."""
    y = -p.half_size - p.peg_radius
    return np.array([[-p.peg_x, y], [p.peg_x, y]])


def mjcf_xml(p: Params) -> str:
    """The MJCF model: object body (obj_x, obj_y, obj_r) then fingers f{i}_x, f{i}_y with position servos."""
    fingers, pairs, acts = [], [], []
    solref, solimp = " ".join(map(str, p.contact_solref)), " ".join(map(str, p.contact_solimp))
    for i in range(p.agents):
        fingers.append(
            f'<body name="finger{i}" gravcomp="1">'
            f'<joint name="f{i}_x" type="slide" axis="1 0 0" damping="1"/>'
            f'<joint name="f{i}_y" type="slide" axis="0 1 0" damping="1"/>'
            f'<geom name="finger{i}" type="sphere" size="{p.finger_radius}" mass="0.05"/></body>')
        pairs.append(f'<pair geom1="finger{i}" geom2="object" condim="3" friction="{p.friction} {p.friction}" '
                     f'solref="{solref}" solimp="{solimp}"/>')
        for ax in "xy":
            acts.append(f'<position joint="f{i}_{ax}" kp="{p.kp}" kv="{p.kv}" forcelimited="true" '
                        f'forcerange="{-p.force_limit} {p.force_limit}"/>')
    peg_geoms = "".join(f'<geom name="peg{k}" type="sphere" size="{p.peg_radius}" pos="{x} {y} 0"/>'
                        for k, (x, y) in enumerate(pegs(p)))
    pairs += [f'<pair geom1="peg{k}" geom2="object" condim="3" friction="{p.friction} {p.friction}" '
              f'solref="{solref}" solimp="{solimp}"/>' for k in range(len(pegs(p)))]
    return f"""<mujoco model="lift_and_turn">
  <option timestep="{p.timestep}" iterations="{p.solver_iterations}" ls_iterations="{p.ls_iterations}"
          solver="{p.solver}" jacobian="{p.jacobian}" gravity="0 {-p.gravity} 0"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    {peg_geoms}
    <body name="object">
      <joint name="obj_x" type="slide" axis="1 0 0" damping="{p.object_damping}"/>
      <joint name="obj_y" type="slide" axis="0 1 0" damping="{p.object_damping}"/>
      <joint name="obj_r" type="hinge" axis="0 0 1" damping="{p.object_rot_damping}"/>
      <geom name="object" type="box" size="{p.half_size} {p.half_size} 0.03" mass="{p.object_mass}"/>
    </body>
    {''.join(fingers)}
  </worldbody>
  <contact>{''.join(pairs)}</contact>
  <actuator>{''.join(acts)}</actuator>
</mujoco>"""


def load_system(p: Params):
    """The Brax ``System`` of the scene (MJX backend); mujoco.mjx's warp notice kept off stdout
    (:mod:`jaxsim._quiet`)."""
    from jaxsim.scenarios.base import mjcf_system

    return mjcf_system(mjcf_xml(p))
