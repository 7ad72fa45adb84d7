"""The planar manipulation scene: a square object on planar joints and four point fingers (MJCF for Brax/MJX).

World frame: the object's centre starts at the origin; agent i's base b_i sits at distance ``base_radius`` along
angle i·π/2 and its finger must stay in the ring r_min ≤ ‖r_i − b_i‖ ≤ r_max around it (the seed's workspace
T_i, measured in the agent's own frame). Agent i grasps face i of the object (outward normal at angle i·π/2 in the
object frame) at one of two contact slots, offset ±``slot_offset`` along the face. The object has no floor
contact: its slide and hinge joints are damped instead. Finger-object contacts are the only collision pairs, so
MJX has exactly one contact slot per finger (slot i ↔ finger i).
"""
from __future__ import annotations

import dataclasses

import numpy as np

N_AGENTS = 4
N_SLOTS = 2


@dataclasses.dataclass(frozen=True)
class Params:
    """Geometry, physics and controller constants (static: hashed into compiled code)."""

    half_size: float = 0.1          # object half-width a (square 2a × 2a)
    finger_radius: float = 0.015
    object_mass: float = 0.5
    object_damping: float = 20.0    # slide joints, N·s/m (no floor contact)
    object_rot_damping: float = 0.05 # hinge, N·m·s/rad
    friction: float = 0.8           # physical μ of the finger-object pair (the slip detector's cone)
    mu_model: float = 0.5           # μ the grasp model assumes for force closure (conservative: closure with
                                    # the narrower cones holds with the real ones too)
    contact_solref: tuple[float, float] = (0.01, 1.0)   # finger-object pair: time constant 2 × timestep (the
                                    # least MuJoCo accepts; it clamps smaller ones) and damping ratio; MuJoCo's
                                    # default 0.02 s let the grip sink the fingers up to 3.5 mm (docs)
    contact_solimp: tuple[float, ...] = (0.95, 0.95, 0.001, 0.5, 2.0)  # impedance 0.95 at any depth (default
                                    # 0.9 → 0.95 over 1 mm); 0.99 makes CG's 10 iterations chatter
    kp: float = 200.0               # finger position servo gain, N/m
    kv: float = 5.0
    force_limit: float = 5.0        # actuator force range, N
    timestep: float = 0.005
    solver_iterations: int = 10
    solver: str = "CG"              # with jacobian="sparse": no LAPACK call in the step (see docs: the hang)
    jacobian: str = "sparse"
    ls_iterations: int = 4          # CG line search: 10 → 4 doubles the speed, same outcomes (docs)
    base_radius: float = 0.25
    r_min: float = 0.04
    r_max: float = 0.17
    home_radius: float = 0.045      # distance from b_i of the free home position (towards the object; 0.205 m
                                    # from the centre, clear of the turning box's corner at 0.156 m)
    slot_offset: float = 0.02
    grip_depth: float = 0.012       # commanded penetration of the set-point: grip force ≈ kp · depth
    approach_depth: float = 0.006
    clearance: float = 0.03         # stand-off when relocating
    rotate_rate: float = 1.0        # rad/s: ramp of the grasp reference orientation while rotating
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
    rest_steps: int = 5             # ... for this many steps in a row (reoriented needs it at rest)
    fc_margin: float = 1e-3         # force-closure margin on normalised wrenches
    min_closure_contacts: int = 3
    adjust_steps: int = 20


def bases(p: Params) -> np.ndarray:
    """b_i: float[4, 2]."""
    ang = np.arange(N_AGENTS) * np.pi / 2
    return p.base_radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def homes(p: Params) -> np.ndarray:
    """Free home positions of the fingers: float[4, 2] (between base and object, inside the ring)."""
    b = bases(p)
    return b - p.home_radius * b / np.linalg.norm(b, axis=1, keepdims=True)


def face_normals() -> np.ndarray:
    """Outward normal of face i in the object frame: float[4, 2]."""
    ang = np.arange(N_AGENTS) * np.pi / 2
    return np.stack([np.cos(ang), np.sin(ang)], axis=1)


def slots(p: Params) -> np.ndarray:
    """Contact slots in the object frame (finger-centre positions on the surface): float[4, 2 slots, 2]."""
    n = face_normals()
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    off = np.array([p.slot_offset, -p.slot_offset])
    return (p.half_size + p.finger_radius) * n[:, None, :] + off[None, :, None] * t[:, None, :]


def mjcf_xml(p: Params) -> str:
    """The MJCF model: object body (obj_x, obj_y, obj_r) then fingers f{i}_x, f{i}_y with position servos."""
    fingers, pairs, acts = [], [], []
    for i in range(N_AGENTS):
        fingers.append(
            f'<body name="finger{i}">'
            f'<joint name="f{i}_x" type="slide" axis="1 0 0" damping="1"/>'
            f'<joint name="f{i}_y" type="slide" axis="0 1 0" damping="1"/>'
            f'<geom name="finger{i}" type="sphere" size="{p.finger_radius}" mass="0.05"/></body>')
        solref, solimp = " ".join(map(str, p.contact_solref)), " ".join(map(str, p.contact_solimp))
        pairs.append(f'<pair geom1="finger{i}" geom2="object" condim="3" friction="{p.friction} {p.friction}" '
                     f'solref="{solref}" solimp="{solimp}"/>')
        for ax in "xy":
            acts.append(f'<position joint="f{i}_{ax}" kp="{p.kp}" kv="{p.kv}" forcelimited="true" '
                        f'forcerange="{-p.force_limit} {p.force_limit}"/>')
    return f"""<mujoco model="planar_grasp">
  <option timestep="{p.timestep}" iterations="{p.solver_iterations}" ls_iterations="{p.ls_iterations}"
          solver="{p.solver}" jacobian="{p.jacobian}" gravity="0 0 0"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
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
    import warnings

    import jaxsim._quiet  # noqa: F401
    from brax.io import mjcf

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return mjcf.loads(mjcf_xml(p))
