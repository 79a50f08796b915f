"""A simulated FR3 behind the real libfranka protocol: franky-sim in a child process.

``franky-sim`` (``pip install ".[franka]"``) serves libfranka's network protocol over a
MuJoCo model of the FR3, with the robot's conventions (it adds gravity, clips torques to the
limits; its joints have dry friction, damping and armature) and steps at 1 kHz of wall
clock, applying the latest command it has. :class:`SimulatedFranka` starts it in its own
process (libfranka's blocking calls hold the GIL: in a thread of the client's process the
client would wait forever), with a table in the scene, and records MuJoCo's true contact
force on the table every physics step, stamped with the robot time the client sees, so a
sensorless run can be scored against the truth.
"""

from __future__ import annotations

import multiprocessing
import queue
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType

import numpy as np

from .._validation import FloatArray
from ..errors import InvalidArgument, RobotUnreachable

#: How long the server may take to build its scene and bind [s].
START_TIMEOUT = 60.0
#: The loopback addresses the simulated robot may listen on (the first free one: two
#: simulated robots, e.g. in two test workers, each get their own).
SIM_HOSTS = tuple(f"127.0.0.{i}" for i in range(2, 64))
#: The contact-force record's columns: robot time [s], then the force on the table [N] (3,).
TRUTH_WIDTH = 4


def fr3_urdf() -> Path:
    """The FR3's URDF that franky-sim's own model of the robot uses (arm to the flange)."""
    try:
        import franky_sim
    except ModuleNotFoundError as error:
        if error.name != "franky_sim":
            raise
        raise InvalidArgument(
            "urdf",
            "the robot's URDF (--urdf), or franky-sim, which ships the FR3's and simulates it "
            '(pip install ".[franka]")',
            "no --urdf and franky_sim not installed",
        ) from error
    return Path(franky_sim.__file__).parent / "assets" / "fr3_clean.urdf"


@dataclass(frozen=True)
class JointDynamics:
    """What a URDF does not carry of a joint: its friction and its rotor's inertia.

    Attributes:
        friction: Dry (Coulomb) friction [N m] (nv,).
        damping: Viscous friction [N m s/rad] (nv,).
        armature: Rotor inertia reflected at the joint [kg m²] (nv,).
    """

    friction: FloatArray
    damping: FloatArray
    armature: FloatArray


def simulated_joint_dynamics() -> JointDynamics:
    """The simulated FR3's joints: MuJoCo's ``frictionloss``, ``damping`` and ``armature``
    in franky-sim's model (what a datasheet gives for a real arm)."""
    import xml.etree.ElementTree as ET

    assets = fr3_urdf().parent  # (franky-sim first: it brings MuJoCo)
    try:
        import mujoco
    except ModuleNotFoundError as error:
        if error.name != "mujoco":
            raise
        raise InvalidArgument(
            "host",
            'a robot\'s address, or MuJoCo for the simulated FR3 (pip install ".[franka]")',
            "no host and mujoco not installed",
        ) from error
    scene = ET.parse(assets / "fr3.xml").getroot()
    compiler = scene.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(scene, "compiler")
    compiler.set("meshdir", str(assets / "meshes"))
    model = mujoco.MjModel.from_xml_string(ET.tostring(scene, encoding="unicode"))
    joints = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"fr3_joint{i}") for i in range(1, 8)
    ]
    dofs = [int(model.jnt_dofadr[j]) for j in joints]
    return JointDynamics(
        model.dof_frictionloss[dofs].copy(),
        model.dof_damping[dofs].copy(),
        model.dof_armature[dofs].copy(),
    )


class SimulatedFranka:
    """franky-sim's FR3 in a child process, with a table, serving on a free loopback address.

    Args:
        initial_q: The arm's configuration at start (7,) [rad].
        table_top: A point of the table's top [m] (3,) (the top is horizontal).
        table_size: Half-extents of the table top ``(x, y)`` [m].
        payload: A mass fixed under the hand [kg] (0: none), that the robot's own model
            does not know.
        realtime: The server's pace: ``True`` 1 kHz of wall clock, as the robot.
        hosts: The loopback addresses it may serve on (it takes the first free one,
            :attr:`host` once started).
    """

    def __init__(
        self,
        initial_q: FloatArray,
        table_top: FloatArray | None = None,
        table_size: tuple[float, float] = (0.3, 0.3),
        payload: float = 0.0,
        realtime: bool = True,
        hosts: tuple[str, ...] = SIM_HOSTS,
    ) -> None:
        fr3_urdf()  # franky-sim is installed (else a clear error, before a child starts)
        #: The address it serves on (known once started).
        self.host = hosts[0]
        self._folder = Path(tempfile.mkdtemp(prefix="franky-sim-"))
        self.truth_path = self._folder / "contact_force.bin"
        context = multiprocessing.get_context("spawn")
        # The stop flag is a lock-free shared byte, not an ``Event``: an ``Event``'s reads take
        # a lock, and a server killed while holding it (:meth:`kill`, or a crash) would leave
        # :meth:`stop` waiting on that lock forever.
        self._bound, self._stop = context.Queue(), context.RawValue("b", 0)
        table = None if table_top is None else (np.asarray(table_top, float).tolist(), table_size)
        self.process = context.Process(
            target=_serve,
            args=(
                list(hosts),
                list(map(float, initial_q)),
                table,
                payload,
                realtime,
                self.truth_path,
                self._bound,
                self._stop,
            ),
            daemon=True,
            name="franky-sim",
        )

    def __enter__(self) -> SimulatedFranka:
        self.start()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def start(self) -> None:
        """Start the server and wait until it listens."""
        self.process.start()
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            try:
                self.host = self._bound.get(timeout=0.1)
                return
            except queue.Empty:
                pass
            if not self.process.is_alive() or time.monotonic() > deadline:
                code = self.process.exitcode
                self.stop()
                raise RobotUnreachable(
                    self.host,
                    f"franky-sim did not start (exit code {code})"
                    if code is not None
                    else f"franky-sim did not start within {START_TIMEOUT:g} s",
                )

    def stop(self) -> None:
        """Stop the server (and its process)."""
        self._stop.value = 1
        if self.process.pid is not None:
            self.process.join(5.0)
            if self.process.is_alive():
                self.process.kill()
                self.process.join(5.0)

    def kill(self) -> None:
        """Kill the server at once, as a fault would (no goodbye on the wire)."""
        if self.process.is_alive():
            self.process.kill()
            self.process.join(5.0)

    def contact_force(self) -> FloatArray:
        """The recorded ``(robot time [s], force on the table [N] (3,))`` rows (n, 4)."""
        if not self.truth_path.exists():
            return np.zeros((0, TRUTH_WIDTH))
        data = np.fromfile(self.truth_path, dtype=np.float64)
        return data[: len(data) // TRUTH_WIDTH * TRUTH_WIDTH].reshape(-1, TRUTH_WIDTH)


def _serve(  # pragma: no cover - runs in the child process
    hosts: list[str],
    initial_q: list[float],
    table: tuple[list[float], tuple[float, float]] | None,
    payload: float,
    realtime: bool,
    truth_path: Path,
    bound: object,
    stop: object,
) -> None:
    """The server process: build the scene, serve, record the table's contact force."""
    import xml.etree.ElementTree as ET

    import franky_sim
    import mujoco
    from franky_sim.mujoco_simulator import MujocoSimulator

    with MujocoSimulator() as sim:
        if table is not None:
            (x, y, z), (half_x, half_y) = table
            body = ET.SubElement(sim.worldbody, "body", name="table", pos=f"{x} {y} {z - 0.02}")
            ET.SubElement(
                body, "geom", name="table_top", type="box", size=f"{half_x} {half_y} 0.02"
            )
        robot = sim.add_robot(initial_q=initial_q)
        if payload > 0.0:
            hand = sim.worldbody.find(".//body[@name='robot0_fr3_hand']")
            if hand is None:
                hand = sim.worldbody.find(".//body[@name='robot0_hand']")
            load = ET.SubElement(hand, "body", name="payload", pos="0 0 0.05")
            ET.SubElement(
                load,
                "geom",
                type="sphere",
                size="0.02",
                mass=str(payload),
                contype="0",
                conaffinity="0",
            )
        with franky_sim.SimulationServer(sim, hostname_candidates=hosts) as server:
            model, data = sim.model, sim.data
            table_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
            robot_server = server.robot_servers[0]
            force, row = np.zeros(6), np.zeros(TRUTH_WIDTH)
            message_id, connected = 0, False
            bound.put(robot.hostname)  # type: ignore[attr-defined]
            with truth_path.open("ab") as truth:
                while not stop.value:  # type: ignore[attr-defined]
                    server.run_once(realtime)
                    if robot_server.udp_connected != connected:
                        connected, message_id = robot_server.udp_connected, 0
                    if not connected or table is None:
                        continue
                    # The state just sent carries message_id: its robot time, in ms.
                    row[:] = 0.0
                    row[0] = 1e-3 * message_id
                    for i in range(data.ncon):
                        contact = data.contact[i]
                        if table_id not in (contact.geom1, contact.geom2):
                            continue
                        mujoco.mj_contactForce(model, data, i, force)
                        # The normal force along the contact frame's first axis, from
                        # geom1 to geom2: as the force the robot applies on the table.
                        world = contact.frame.reshape(3, 3).T @ force[:3]
                        row[1:] += world if contact.geom2 == table_id else -world
                    row.tofile(truth)
                    message_id += 1
