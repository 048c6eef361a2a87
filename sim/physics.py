"""The PyBullet backend: the Khepera III as a rigid body on two motor-driven wheels.

One robot in one arena, in its own DIRECT client (GUI optional), so runs are
independent and bit-identical for the same inputs.  PyBullet works in metres:
every length crosses this module's boundary in cm and is scaled here.

What makes a small PyBullet robot drive true (measured here; docs/physics.md):
spherical wheels (a plain URDF cylinder becomes a convex hull), wheel and floor
friction 1 with no rolling or spinning friction, frictionless casters that are
*compliant* (two rigid casters share the weight with the wheels arbitrarily and
make runs chaotic), wheels and casters touching only the floor, 1/360 s steps
with 50 solver iterations.  Rays (``rayTestBatch``) belong to collision group 1
and hit a body only if the body's mask has bit 1, so the floor, the robot and
its wheels are invisible to the sensors by their masks.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .arena import Arena
from .profiles import RobotProfile, robot_profile
from .raycast import clearance, extend_boxes
from .robot import KHEPERA3, Robot
from .sensors import SensorModel, observation, sense_from_rays

M_PER_CM = 0.01
OBSTACLE_HEIGHT_M = 0.20
WALL_THICKNESS_M = 0.10
SENSOR_HEIGHT_M = 0.035  # above the floor, the middle of the chassis
CHASSIS_CLEARANCE_M = 0.01  # floor to the chassis' underside
CHASSIS_HEIGHT_M = 0.05
CASTER_RADIUS_M = 0.005
CIRCLE_SIDES = 256  # a circle's prism: within 0.01 mm of the circle for r = 15 cm
CALL_HZ = 60.0  # physics calls per second, at least: moving obstacles placed and contacts read at this rate
#: above this many boxes (an occupancy-grid map's), the boxes become merged bodies: a mesh of MERGED_BOXES
#: that the rays see, compounds of SOLID_BOXES that the chassis touches.  Two bodies per box made Bullet
#: update thousands of bodies every physics step: a 1901-box floor ran at 0.4x real time.
MERGE_ABOVE, MERGED_BOXES, SOLID_BOXES = 64, 4096, 16

# Collision groups (bit) and masks.  A pair collides when each one's group is in the other's mask.
# Every obstacle is two bodies in one place: a mesh that only the rays see (exact ray-triangle tests;
# Bullet casts rays at its box and cylinder shapes by an iterative convex cast that is off by up to a
# few mm, measured here) and an implicit box or cylinder that only the chassis touches (contacts with
# a mesh cost ~50x more: a robot pushing a meshed obstacle ran at 14x real time).
_SENSED = 1  # the rays' own group
_FLOOR, _SEEN, _CHASSIS, _RUNNING_GEAR, _SOLID = 2, 4, 8, 16, 32
_MASKS = {_FLOOR: _RUNNING_GEAR, _SEEN: _SENSED, _SOLID: _CHASSIS, _CHASSIS: _SOLID, _RUNNING_GEAR: _FLOOR}


@dataclass(frozen=True)
class PhysicsSettings:
    """Integration and contact settings of the PyBullet backend.

    ``wheel_torque_nm`` bounds each wheel motor: enough to reach full speed in
    about 25 ms, little enough that pushing into a wall cannot tip the robot
    (the push stays below the weight's righting moment over the casters).
    """

    # the lowest rate whose paths on the six paper arenas stay within 0.5 % of 960 Hz physics
    # (bench/physics_rate.py: 360 Hz 0.05 %, 300 Hz 0.55 %, 240 Hz 0.57 %)
    physics_hz: float = 360.0
    solver_iterations: int = 10
    wheel_torque_nm: float = 0.05
    friction: float = 1.0
    caster_stiffness: float = 3000.0  # N/m
    caster_damping: float = 30.0  # N s/m
    body_mass_kg: float = 0.62
    wheel_mass_kg: float = 0.02
    gui: bool = False

    def __post_init__(self):
        for field in (
            "physics_hz",
            "wheel_torque_nm",
            "friction",
            "caster_stiffness",
            "caster_damping",
            "body_mass_kg",
            "wheel_mass_kg",
        ):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"physics setting {field} must be > 0, got {value!r}")
        if not (isinstance(self.solver_iterations, int) and self.solver_iterations >= 1):
            raise ValueError(
                f"physics setting solver_iterations must be an integer >= 1, got {self.solver_iterations!r}"
            )


@contextmanager
def _c_output_silenced():
    """Send what C code writes to file descriptors 1 and 2 to /dev/null meanwhile (Python's own output is
    flushed first; a Python exception still propagates as usual)."""
    sys.stdout.flush()
    sys.stderr.flush()
    libc = ctypes.CDLL(None)
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
        yield
    finally:
        libc.fflush(None)  # C's buffers, before the descriptors are the terminal or pipes again
        for fd, kept in zip((1, 2), saved):
            os.dup2(kept, fd)
            os.close(kept)


def _prism_sides(outlines_m: np.ndarray) -> tuple[list, list]:
    """Vertices and triangle indices of the vertical sides of prisms OBSTACLE_HEIGHT_M tall over outlines
    (P, N, 2) m: two triangles a side."""
    P, n = outlines_m.shape[:2]
    flat = outlines_m.reshape(-1, 2)
    vertices = np.vstack(
        [np.column_stack([flat, np.zeros(P * n)]), np.column_stack([flat, np.full(P * n, OBSTACLE_HEIGHT_M)])]
    )
    i = (np.arange(P)[:, None] * n + np.arange(n)[None, :]).ravel()
    after = (np.arange(P)[:, None] * n + (np.arange(n)[None, :] + 1) % n).ravel()
    top = P * n
    triangles = np.column_stack([i, after, top + after, i, top + after, top + i])
    return vertices.tolist(), triangles.ravel().astype(int).tolist()


def _inertia_cylinder(mass, radius, height):
    ixx = mass * (3 * radius**2 + height**2) / 12
    return ixx, ixx, mass * radius**2 / 2


def khepera3_urdf(
    robot: Robot = KHEPERA3, profile: RobotProfile | None = None, settings: PhysicsSettings = PhysicsSettings()
) -> str:
    """The robot as URDF text (metres): a chassis, two spherical wheels, two casters.

    The base link's origin (and centre of mass, since PyBullet reports the
    centre-of-mass frame) is the midpoint of the wheel axle.  The profile's
    wheel radii and axle length are the *actual* ones; commands stay nominal.
    """
    profile = profile or robot_profile("ideal")
    r_nominal = robot.wheel_radius_cm * M_PER_CM
    half_axle = robot.axle_length_cm * profile.axle_scale * M_PER_CM / 2
    body_r = robot.radius_cm * M_PER_CM
    chassis_z = CHASSIS_CLEARANCE_M + CHASSIS_HEIGHT_M / 2 - r_nominal  # chassis centre above the axle
    ixx, iyy, izz = _inertia_cylinder(settings.body_mass_kg, body_r, CHASSIS_HEIGHT_M)

    def wheel(name, side, scale):
        r = r_nominal * scale
        i = 2 * settings.wheel_mass_kg * r**2 / 5
        # the wheel's centre sits at its own radius above the floor
        return f"""
  <link name="{name}">
    <inertial><mass value="{settings.wheel_mass_kg}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="{float(r)!r}"/></geometry></collision>
    <visual><origin rpy="1.5707963 0 0"/><geometry><cylinder radius="{float(r)!r}" length="0.008"/></geometry></visual>
  </link>
  <joint name="{name}_joint" type="continuous">
    <parent link="base"/><child link="{name}"/>
    <origin xyz="0 {float(side * half_axle)!r} {float(r - r_nominal)!r}"/><axis xyz="0 1 0"/>
  </joint>"""

    def caster(name, x):
        m = 0.005
        i = 2 * m * CASTER_RADIUS_M**2 / 5
        return f"""
  <link name="{name}">
    <inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="{CASTER_RADIUS_M}"/></geometry></collision>
  </link>
  <joint name="{name}_joint" type="fixed">
    <parent link="base"/><child link="{name}"/><origin xyz="{float(x)!r} 0 {float(CASTER_RADIUS_M - r_nominal)!r}"/>
  </joint>"""

    return f"""<?xml version="1.0"?>
<robot name="khepera3">
  <link name="base">
    <inertial><origin xyz="0 0 0"/><mass value="{settings.body_mass_kg}"/>
      <inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 {float(chassis_z)!r}"/><geometry><cylinder radius="{float(body_r)!r}" length="{CHASSIS_HEIGHT_M}"/></geometry></collision>
    <visual><origin xyz="0 0 {float(chassis_z)!r}"/><geometry><cylinder radius="{float(body_r)!r}" length="{CHASSIS_HEIGHT_M}"/></geometry></visual>
  </link>{wheel("wheel_right", -1, profile.wheel_scale_right)}{wheel("wheel_left", 1, profile.wheel_scale_left)}{caster("caster_front", 0.7 * body_r)}{caster("caster_back", -0.7 * body_r)}
</robot>
"""


class PhysicsWorld:
    """One Khepera III in one arena under PyBullet physics.

    Parameters
    ----------
    arena : sim.Arena
    start : (x_cm, y_cm, heading_rad), optional; default the arena's start.
    robot, profile : the robot and its imperfections (wheel radii, axle) as built.
    settings : PhysicsSettings

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        arena: Arena,
        *,
        start=None,
        robot: Robot = KHEPERA3,
        profile: RobotProfile | None = None,
        settings: PhysicsSettings = PhysicsSettings(),
    ):
        with _c_output_silenced():  # pybullet's C code prints its build time on import, argv[0] on connecting
            import pybullet
            from pybullet_utils.bullet_client import BulletClient

            self.client = BulletClient(connection_mode=pybullet.GUI if settings.gui else pybullet.DIRECT)
        self.arena, self.robot, self.settings = arena, robot, settings
        self.profile = profile or robot_profile("ideal")
        self._pb = pybullet
        self._cid = self.client._client  # hot calls go straight to pybullet with this id: the wrapper costs ~4 us each
        c = self.client
        c.setGravity(0, 0, -9.81)
        c.setPhysicsEngineParameter(
            fixedTimeStep=1.0 / settings.physics_hz,
            numSolverIterations=settings.solver_iterations,
            deterministicOverlappingPairs=1,
        )
        self.substeps_done = 0
        self._per_call = 1
        self._build_floor_and_walls()
        self._obstacles = [self._static_body(shape) for shape in self._static_shapes()]
        self._obstacles += self._merged_boxes()
        self._movers = [self._moving_body(m) for m in arena.moving]
        self._build_robot(arena.start if start is None else start)
        self._contact_ids = {solid for _, solid in self._obstacles + self._movers + self._walls}
        self._mover_speed = max([m.speed for m in arena.moving], default=0.0)
        self._layouts = {}  # sensor model -> its flattened rays
        self._goal = np.array([arena.goal], dtype=np.float64)
        self._geometry = (arena.circle_array().reshape(-1, 3), extend_boxes(arena.box_array()))

    # -- building -------------------------------------------------------------------------------------------------
    def _filter(self, body, link, group):
        self.client.setCollisionFilterGroupMask(body, link, group, _MASKS[group])

    def _build_floor_and_walls(self):
        c, a, s = self.client, self.arena, self.settings
        W, H = a.width * M_PER_CM, a.height * M_PER_CM
        floor = c.createCollisionShape(self._pb.GEOM_PLANE)
        self.floor = c.createMultiBody(0, floor)
        c.changeDynamics(self.floor, -1, lateralFriction=s.friction, rollingFriction=0, spinningFriction=0)
        self._filter(self.floor, -1, _FLOOR)
        t = WALL_THICKNESS_M
        walls = [
            ((W / 2, -t / 2), (W / 2 + t, t / 2)),
            ((W / 2, H + t / 2), (W / 2 + t, t / 2)),
            ((-t / 2, H / 2), (t / 2, H / 2 + t)),
            ((W + t / 2, H / 2), (t / 2, H / 2 + t)),
        ]
        self._walls = [self._box(centre, half, 0.0) for centre, half in walls]

    def _static_shapes(self):
        for x, y, r in self.arena.circle_array():
            yield ("circle", x, y, r)
        boxes = self.arena.box_array()
        if len(boxes) <= MERGE_ABOVE:
            for x, y, hw, hh, angle in boxes:
                yield ("box", x, y, hw, hh, angle)

    def _merged_boxes(self) -> list:
        """(seen, solid) bodies of the arena's boxes when it has more than MERGE_ABOVE: a mesh of MERGED_BOXES
        boxes' sides for the rays, a compound of SOLID_BOXES boxes for the chassis (pybullet's shape arrays
        keep 16 shapes and drop the rest without a word)."""
        boxes = self.arena.box_array()
        if len(boxes) <= MERGE_ABOVE:
            return []
        c, pb, bodies = self.client, self._pb, []
        centres, halves, angles = boxes[:, :2] * M_PER_CM, boxes[:, 2:4] * M_PER_CM, boxes[:, 4]
        turn = np.stack([[np.cos(angles), -np.sin(angles)], [np.sin(angles), np.cos(angles)]]).transpose(2, 0, 1)
        unit = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
        outlines = centres[:, None, :] + np.einsum("nij,nkj->nki", turn, unit[None] * halves[:, None, :])
        for first in range(0, len(boxes), MERGED_BOXES):
            vertices, indices = _prism_sides(outlines[first : first + MERGED_BOXES])
            mesh = c.createCollisionShape(pb.GEOM_MESH, vertices=vertices, indices=indices)
            seen = c.createMultiBody(0, mesh, useMaximalCoordinates=True)
            self._filter(seen, -1, _SEEN)
            for k in range(first, min(first + MERGED_BOXES, len(boxes)), SOLID_BOXES):
                part = slice(k, min(k + SOLID_BOXES, len(boxes)))
                solid = c.createCollisionShapeArray(
                    [pb.GEOM_BOX] * len(boxes[part]),
                    halfExtents=[[hw, hh, OBSTACLE_HEIGHT_M / 2] for hw, hh in halves[part].tolist()],
                    collisionFramePositions=[[x, y, 0.0] for x, y in centres[part].tolist()],
                    collisionFrameOrientations=[c.getQuaternionFromEuler([0, 0, a]) for a in angles[part].tolist()],
                )
                bodies.append((seen, self._solid(solid, (0.0, 0.0), 0.0, static=True)))
        return bodies

    def _seen_prism(self, outline_m: np.ndarray, centre_m, angle_rad: float, colour):
        """The rays' body: a vertical prism's sides over an outline (N, 2) m around the centre."""
        c = self.client
        vertices, indices = _prism_sides(outline_m[None])
        shape = c.createCollisionShape(self._pb.GEOM_MESH, vertices=vertices, indices=indices)
        visual = (
            c.createVisualShape(self._pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=list(colour))
            if self.settings.gui
            else -1
        )
        body = c.createMultiBody(
            0,
            shape,
            visual,
            basePosition=[*centre_m, 0.0],
            baseOrientation=c.getQuaternionFromEuler([0, 0, angle_rad]),
        )
        self._filter(body, -1, _SEEN)
        return body

    def _solid(self, shape, centre_m, angle_rad: float, static: bool = False):
        """The chassis' body: an implicit shape, with contact at its true surface (no margin).  ``static``: a
        plain collision object, which Bullet does not update every step (not a fixed multibody)."""
        c = self.client
        body = c.createMultiBody(
            0,
            shape,
            -1,
            basePosition=[*centre_m, OBSTACLE_HEIGHT_M / 2],
            baseOrientation=c.getQuaternionFromEuler([0, 0, angle_rad]),
            useMaximalCoordinates=static,
        )
        c.changeDynamics(body, -1, collisionMargin=0.0)
        self._filter(body, -1, _SOLID)
        return body

    def _box(self, centre_m, half_m, angle_rad):
        """(seen, solid) bodies of a box, centre and half sizes in m."""
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.asarray(half_m)
        shape = self.client.createCollisionShape(
            self._pb.GEOM_BOX, halfExtents=[half_m[0], half_m[1], OBSTACLE_HEIGHT_M / 2]
        )
        return (
            self._seen_prism(corners, centre_m, angle_rad, (0.5, 0.5, 0.5, 1)),
            self._solid(shape, centre_m, angle_rad),
        )

    def _cylinder(self, centre_m, radius_m, colour=(0.4, 0.4, 0.8, 1)):
        """(seen, solid) bodies of a circle obstacle.  The seen prism has CIRCLE_SIDES sides, its
        vertices just outside the circle so its sides lie on it on average (area-matched)."""
        angles = np.linspace(0.0, 2 * math.pi, CIRCLE_SIDES, endpoint=False)
        scale = math.sqrt(2 * math.pi / (CIRCLE_SIDES * math.sin(2 * math.pi / CIRCLE_SIDES)))
        outline = radius_m * scale * np.column_stack([np.cos(angles), np.sin(angles)])
        # createCollisionShape's cylinder is Bullet's implicit one (exact), unlike a URDF cylinder
        shape = self.client.createCollisionShape(self._pb.GEOM_CYLINDER, radius=radius_m, height=OBSTACLE_HEIGHT_M)
        return self._seen_prism(outline, centre_m, 0.0, colour), self._solid(shape, centre_m, 0.0)

    def _static_body(self, shape):
        if shape[0] == "circle":
            _, x, y, r = shape
            return self._cylinder((x * M_PER_CM, y * M_PER_CM), r * M_PER_CM)
        _, x, y, hw, hh, angle = shape
        return self._box((x * M_PER_CM, y * M_PER_CM), (hw * M_PER_CM, hh * M_PER_CM), angle)

    def _moving_body(self, mover):
        # kinematic: static (mass 0) bodies moved by resetting their poses; their contacts with the
        # (dynamic) robot are reported (a reset body needs mass > 0 only to touch other static bodies)
        return self._cylinder(tuple(mover.position(0.0) * M_PER_CM), mover.r * M_PER_CM, colour=(0.8, 0.4, 0.4, 1))

    def _build_robot(self, start):
        c, s = self.client, self.settings
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "khepera3.urdf")
            with open(path, "w") as f:
                f.write(khepera3_urdf(self.robot, self.profile, s))
            x, y, heading = start
            self.body = c.loadURDF(
                path,
                basePosition=[x * M_PER_CM, y * M_PER_CM, self.robot.wheel_radius_cm * M_PER_CM],
                baseOrientation=c.getQuaternionFromEuler([0, 0, heading]),
            )
        names = {c.getJointInfo(self.body, j)[12].decode(): j for j in range(c.getNumJoints(self.body))}
        self._wheels = [names["wheel_right"], names["wheel_left"]]
        self._filter(self.body, -1, _CHASSIS)
        c.changeDynamics(self.body, -1, collisionMargin=0.0)
        for link in names.values():
            self._filter(self.body, link, _RUNNING_GEAR)
            c.changeDynamics(self.body, link, rollingFriction=0, spinningFriction=0)
        for link in self._wheels:
            c.changeDynamics(self.body, link, lateralFriction=s.friction)
        for name in ("caster_front", "caster_back"):
            c.changeDynamics(
                self.body,
                names[name],
                lateralFriction=0,
                contactStiffness=s.caster_stiffness,
                contactDamping=s.caster_damping,
            )
        c.setJointMotorControlArray(
            self.body,
            self._wheels,
            self._pb.VELOCITY_CONTROL,
            targetVelocities=[0, 0],
            forces=[s.wheel_torque_nm] * 2,
        )
        for _ in range(int(round(0.25 * s.physics_hz))):  # let it settle on its wheels and casters
            c.stepSimulation()

    # -- running --------------------------------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        """Simulated time since the start (the settling before it excluded)."""
        return self.substeps_done / self.settings.physics_hz

    def _mover_track(self, t0_s: float, t1_s: float) -> np.ndarray:
        """Centres (movers, 2, 2) m of the moving obstacles at t0 and t1."""
        return np.array([m.position(np.array([t0_s, t1_s])) for m in self.arena.moving]) * M_PER_CM

    def _place_movers(self, track: np.ndarray, fraction: float) -> None:
        """Put each moving obstacle the ``fraction`` of the way along its track of this control step."""
        for (seen, solid), (x, y) in zip(self._movers, track[:, 0] + fraction * (track[:, 1] - track[:, 0])):
            self._pb.resetBasePositionAndOrientation(seen, [x, y, 0.0], [0, 0, 0, 1], physicsClientId=self._cid)
            self._pb.resetBasePositionAndOrientation(
                solid, [x, y, OBSTACLE_HEIGHT_M / 2], [0, 0, 0, 1], physicsClientId=self._cid
            )

    def moving_positions(self) -> np.ndarray:
        """Centres (M, 2) cm of the moving obstacles now."""
        centres = [
            self._pb.getBasePositionAndOrientation(solid, physicsClientId=self._cid)[0][:2] for _, solid in self._movers
        ]
        return np.array(centres).reshape(-1, 2) / M_PER_CM

    def pose(self) -> np.ndarray:
        """(x_cm, y_cm, heading_rad) of the axle's midpoint."""
        pos, (qx, qy, qz, qw) = self._pb.getBasePositionAndOrientation(self.body, physicsClientId=self._cid)
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return np.array([pos[0] / M_PER_CM, pos[1] / M_PER_CM, yaw])

    def tilt_deg(self) -> tuple[float, float, float]:
        """(roll_deg, pitch_deg, axle height above the floor in cm)."""
        pos, orn = self.client.getBasePositionAndOrientation(self.body)
        roll, pitch, _ = self.client.getEulerFromQuaternion(orn)
        return math.degrees(roll), math.degrees(pitch), pos[2] / M_PER_CM

    def in_contact(self) -> bool:
        """Whether the chassis touches an obstacle, a wall or a moving obstacle now."""
        for point in self._pb.getContactPoints(bodyA=self.body, linkIndexA=-1, physicsClientId=self._cid):
            if point[2] in self._contact_ids and point[8] <= 1e-4:  # contact distance <= 0.1 mm
                return True
        return False

    def drive(self, v_r_cm_s: float, v_l_cm_s: float, dt_s: float) -> bool:
        """Hold the wheel speeds (nominal cm/s) for one control step; True if the chassis touched anything.

        The joint speed is the speed over the *nominal* wheel radius, so a
        profile's wheel-radius error shows up as ground speed, as on a robot.
        """
        n = self.settings.physics_hz * dt_s
        if not (math.isfinite(n) and n >= 1 and abs(n - round(n)) < 1e-6):
            raise ValueError(
                f"the control step ({dt_s!r} s) must be a whole number of physics steps "
                f"(1/{self.settings.physics_hz!r} s)"
            )
        r = self.robot.wheel_radius_cm
        self.client.setJointMotorControlArray(
            self.body,
            self._wheels,
            self._pb.VELOCITY_CONTROL,
            targetVelocities=[v_r_cm_s / r, v_l_cm_s / r],
            forces=[self.settings.wheel_torque_nm] * 2,
        )
        # PyBullet runs `per_call` physics steps per call (fewer calls: each costs ~6 us of binding), and
        # between calls the moving obstacles are placed and contacts read, at about CALL_HZ.  Contacts are
        # read only when one is possible within this control step: when the gap to everything exceeds what
        # the robot and the moving obstacles can close, there is none to find.
        n = int(round(n))
        per_call = self._steps_per_call(n)
        if per_call != self._per_call:
            self._pb.setPhysicsEngineParameter(
                fixedTimeStep=per_call / self.settings.physics_hz, numSubSteps=per_call, physicsClientId=self._cid
            )
            self._per_call = per_call
        reach = (max(abs(v_r_cm_s), abs(v_l_cm_s)) + self._mover_speed) * dt_s + 1.0
        check = self.clearance(self.pose()) <= reach
        if self._movers:
            track = self._mover_track(self.t_s, self.t_s + dt_s)
        touched = False
        for k in range(0, n, per_call):
            if self._movers:
                self._place_movers(track, k / n)
            self._pb.stepSimulation(physicsClientId=self._cid)
            self.substeps_done += per_call
            touched = touched or (check and self.in_contact())
        return touched

    def _steps_per_call(self, n: int) -> int:
        """The largest divisor of n physics steps that keeps calls at CALL_HZ or more."""
        limit = max(1, int(self.settings.physics_hz / CALL_HZ))
        return max(k for k in range(1, min(n, limit) + 1) if n % k == 0)

    def cast_rays(self, origins_cm: np.ndarray, dirs: np.ndarray, max_range_cm) -> np.ndarray:
        """Distances (R,) cm along unit rays from origins (R, 2) at sensor height; inf past ``max_range_cm``."""
        origins_cm = np.asarray(origins_cm, dtype=np.float64).reshape(-1, 2)
        R = origins_cm.shape[0]
        reach = np.broadcast_to(np.asarray(max_range_cm, dtype=np.float64), (R,))
        starts = np.column_stack([origins_cm * M_PER_CM, np.full(R, SENSOR_HEIGHT_M)])
        ends = starts.copy()
        ends[:, :2] += np.asarray(dirs, dtype=np.float64).reshape(-1, 2) * (reach * M_PER_CM)[:, None]
        out = np.empty(R)
        batch = self._pb.MAX_RAY_INTERSECTION_BATCH_SIZE
        for first in range(0, R, batch):
            hits = self._pb.rayTestBatch(
                starts[first : first + batch], ends[first : first + batch], numThreads=1, physicsClientId=self._cid
            )
            out[first : first + len(hits)] = [hit[2] if hit[0] >= 0 else np.inf for hit in hits]
        return out * reach

    def _ray_layout(self, model: SensorModel):
        """The model's real rays, flattened once: sensor index, rim origin and direction in the robot frame."""
        layout = self._layouts.get(id(model))
        if layout is None or layout[0] is not model:
            valid = model.ray_valid
            sensor = np.nonzero(valid)[0]
            layout = (
                model,
                valid,
                model.origin_dir[sensor] * self.robot.radius_cm,
                model.ray_dir[valid],
                model.max_range[sensor],
                math.cos(model.goal_angle_rad),
            )
            self._layouts[id(model)] = layout
        return layout

    def observe(self, model: SensorModel, rng: np.random.Generator | None = None):
        """The observation dict (arrays of length 1, as the kinematic backend's) and the clearance (cm).

        Rays come from PyBullet; the clearance (for the metric) is the exact
        distance from the robot's disc to the arena's geometry at this pose.
        """
        _, valid, rim, local_dirs, reach, cos_goal = self._ray_layout(model)
        pose = self.pose()
        c, s = math.cos(pose[2]), math.sin(pose[2])
        turn = np.array([[c, s], [-s, c]])  # right-multiplying row vectors turns them by the heading
        dirs = local_dirs @ turn
        ray_t = np.full(valid.shape, np.inf)
        ray_t[valid] = self.cast_rays(pose[:2] + rim @ turn, dirs, reach)
        ray_dirs = np.zeros(valid.shape + (2,))
        ray_dirs[valid] = dirs
        ranges, d = np.empty(valid.shape[0]), np.empty(3)
        gx, gy, gr = self.arena.goal
        sense_from_rays(
            pose[0],
            pose[1],
            gx,
            gy,
            gr,
            self.robot.radius_cm,
            ray_t,
            ray_dirs,
            model.n_rays,
            model.min_range,
            model.max_range,
            model.group,
            model.goal_aware,
            cos_goal,
            model.draw_noise(rng, 1)[0],
            ranges,
            d,
        )
        obs = observation(pose[None, :], self._goal, d[None, :], ranges[None, :])
        return obs, self.clearance(pose)

    def clearance(self, pose) -> float:
        """Gap (cm) between the robot's disc and the nearest obstacle, wall or moving obstacle."""
        circles, boxes = self._geometry
        if self._movers:
            moving = np.column_stack([self.moving_positions(), [m.r for m in self.arena.moving]])
            circles = np.vstack([circles, moving])
        return (
            float(
                clearance(
                    pose[0],
                    pose[1],
                    circles,
                    circles.shape[0],
                    boxes,
                    boxes.shape[0],
                    self.arena.width,
                    self.arena.height,
                )
            )
            - self.robot.radius_cm
        )

    def close(self) -> None:
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
