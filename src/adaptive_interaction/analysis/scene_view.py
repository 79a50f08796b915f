"""The meshcat scene of one robot and task: live updates, throttled, and the replay's frames.

The scene shows the robot (its URDF visuals, through Pinocchio's ``MeshcatVisualizer``),
the contact surface as a translucent slab, the desired tip path (black), the tip trail
(white), the true (red) and estimated (yellow) contact force as arrows drawn 3 and 6 cm
beside the tip along the path, scaled by ``force_scale`` [m/N], and the controller phase as the
colour of the tip marker (free: cyan, contact: violet, identify: green, fixed: grey).
The arrow nodes carry their meaning and scale in their names, which meshcat's control
panel lists (the legend). The meshcat server binds to 127.0.0.1 and opens no window.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, positive_scalar, vector
from ..errors import AdaptiveInteractionError, InvalidArgument
from ..robot import Robot
from ..simulation import Log, Scenario
from .drawable import drawable
from .scene_geometry import (
    HIDDEN,
    HIDDEN_SCALE,
    arrow_pose,
    arrow_transform,
    camera_view,
    slab_pose,
    translation,
)
from .scene_legend import (
    ESTIMATED_FORCE_COLOR,
    PATH_COLOR,
    PHASE_COLORS,
    TRAIL_COLOR,
    TRUE_FORCE_COLOR,
)

#: The true and the estimated force arrows are drawn this far and twice as far from the tip
#: [m], along the path, so that both stay visible when they agree and neither hides inside
#: the last link.
ARROW_SPACING = 0.03


def _meshcat() -> Any:
    try:
        import meshcat
        import meshcat.geometry
    except ImportError as error:  # pragma: no cover - meshcat is a dependency
        raise AdaptiveInteractionError("viz: the meshcat package is not installed") from error
    return meshcat


class SceneView:
    """A meshcat scene of one robot and task, for live updates (throttled) or recording.

    Args:
        robot: The robot to draw (visual meshes are loaded if needed).
        scenario: Draws its surface and desired path; optional.
        viewer: An existing ``meshcat.Visualizer``; default a new server on 127.0.0.1.
        rate: Maximum number of redraws per second for :meth:`update` [Hz].
        force_scale: Arrow length per newton [m/N].
        trail: Number of tip positions kept in the trail.
    """

    def __init__(
        self,
        robot: Robot,
        scenario: Scenario | None = None,
        viewer: Any = None,
        rate: float = 30.0,
        force_scale: float | None = None,
        trail: int = 400,
    ) -> None:
        meshcat = _meshcat()
        from pinocchio.visualize import MeshcatVisualizer

        self.robot = drawable(robot)
        self.scenario = scenario
        self.period = 1.0 / positive_scalar("rate", rate)
        if force_scale is None:
            force = (
                scenario.task.desired_force
                if scenario is not None and scenario.task.desired_force
                else 5.0
            )
            force_scale = 0.1 / force  # the set point draws 10 cm long
        self.force_scale = positive_scalar("force_scale", force_scale)
        self.viewer = meshcat.Visualizer() if viewer is None else viewer
        self._owns_server = viewer is None
        self._geometry = meshcat.geometry
        self._visualizer = MeshcatVisualizer(
            self.robot.model, self.robot.visual_model, self.robot.visual_model
        )
        self._visualizer.initViewer(viewer=self.viewer, open=False)
        self._visualizer.loadViewerModel(rootNodeName="robot")
        self._data = self.robot.model.createData()
        self._tip = self.robot.tip_frame_id
        self._trail: list[FloatArray] = []
        self._trail_length = int(trail)
        self._last_draw = -np.inf
        self._phase: str | None = None
        self._closed = False
        # Node names double as the legend in meshcat's control panel. No spaces or
        # ". : [ ]": three.js animation bindings rename or reserve those characters.
        scale_label = f"{1000 * self.force_scale:.0f}mm_per_N"
        self.true_node = f"forces/true_force_red_{scale_label}"
        self.estimate_node = f"forces/estimated_force_yellow_{scale_label}"
        side = np.array([1.0, 0.0, 0.0])
        if scenario is not None:
            direction = scenario.task.path.end - scenario.task.path.start
            if np.linalg.norm(direction) > 1e-9:
                side = direction / np.linalg.norm(direction)
        self._estimate_offset = ARROW_SPACING * side
        self._build_scene()

    # ------------------------------------------------------------------ scene
    def _material(self, color: int, opacity: float = 1.0) -> Any:
        return self._geometry.MeshLambertMaterial(
            color=color, opacity=opacity, transparent=opacity < 1.0
        )

    def _build_scene(self) -> None:
        g, vis = self._geometry, self.viewer
        scenario = self.scenario
        if scenario is not None:
            vis["surface"].set_object(g.Box([0.6, 0.6, 0.02]), self._material(0x99AACC, 0.45))
            vis["surface"].set_transform(slab_pose(scenario))
            path = np.stack([scenario.task.path.start, scenario.task.path.end]).T
            vis["desired path"].set_object(
                g.Line(g.PointsGeometry(path), g.LineBasicMaterial(color=PATH_COLOR, linewidth=3))
            )
        self._aim_camera()
        for node, color in (
            (self.true_node, TRUE_FORCE_COLOR),
            (self.estimate_node, ESTIMATED_FORCE_COLOR),
        ):
            vis[node].set_object(g.Cylinder(1.0, 0.008), self._material(color))
            vis[node].set_transform(HIDDEN)
        for phase, color in PHASE_COLORS.items():
            vis[f"tip/{phase}"].set_object(g.Sphere(0.02), self._material(color))
            vis[f"tip/{phase}"].set_transform(HIDDEN)

    def _aim_camera(self) -> None:
        """Orbit about the middle of the path (or the tip), seen from the front-left side."""
        tip = self._tip_position(self.robot.reference_posture)
        target, offset = camera_view(self.robot.nv, self.scenario, tip)
        self.viewer["/Cameras/default"].set_transform(translation(target))
        # meshcat's camera node is y-up: (x, y, z)_world -> (x, z, -y)
        self.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
        )

    def _tip_position(self, q: FloatArray) -> FloatArray:
        pin.framesForwardKinematics(self.robot.model, self._data, q)
        return self._data.oMf[self._tip].translation.copy()

    # ------------------------------------------------------------------ live
    @property
    def url(self) -> str:
        """Address of the viewer page (http://127.0.0.1:...)."""
        return str(self.viewer.url())

    def update(
        self,
        q: FloatArray,
        h: FloatArray | None = None,
        h_hat: FloatArray | None = None,
        phase: str | None = None,
        force: bool = False,
    ) -> bool:
        """Draw configuration ``q`` with the true and estimated wrench and the phase.

        Cheap to call at the control rate: it redraws at most ``rate`` times per second
        (wall clock) and returns whether it drew. The tip trail records every call.

        Args:
            q: Configuration, shape (nq,), finite.
            h, h_hat: True and estimated wrench [N; N m], shape (6,), or ``None``.
            phase: One of ``"free"``, ``"contact"``, ``"identify"``, ``"fixed"``, or ``None``.
            force: Draw even if the last draw is more recent than ``1 / rate``.

        Raises:
            InvalidArgument: A wrong shape, a non-finite value or an unknown phase.
            AdaptiveInteractionError: The view was closed.
        """
        if self._closed:
            raise AdaptiveInteractionError("SceneView.update: the view was closed")
        q = vector("q", q, self.robot.model.nq)
        h = None if h is None else vector("h", h, 6)
        h_hat = None if h_hat is None else vector("h_hat", h_hat, 6)
        if phase is not None and phase not in PHASE_COLORS:
            raise InvalidArgument("phase", f"one of {tuple(PHASE_COLORS)} or None", repr(phase))
        tip = self._tip_position(q)
        self._trail.append(tip)
        del self._trail[: -self._trail_length]
        if not force and time.perf_counter() - self._last_draw < self.period:
            return False
        vis = self.viewer
        self._visualizer.display(q)
        for node, wrench, offset in (
            (self.true_node, h, self._estimate_offset),
            (self.estimate_node, h_hat, 2.0 * self._estimate_offset),
        ):
            if wrench is not None:
                arrow = self.force_scale * wrench[:3]
                vis[node].set_transform(arrow_transform(tip + offset, arrow))
        if phase is not None and phase != self._phase:
            for name in PHASE_COLORS:
                vis[f"tip/{name}"].set_transform(HIDDEN)
            self._phase = phase
        if self._phase is not None:
            vis[f"tip/{self._phase}"].set_transform(translation(tip))
        if len(self._trail) > 1:
            g = self._geometry
            points = np.array(self._trail).T
            vis["tip trail"].set_object(
                g.Line(
                    g.PointsGeometry(points), g.LineBasicMaterial(color=TRAIL_COLOR, linewidth=2)
                )
            )
        # From the end of the draw: a draw slower than the period (a loaded machine) does
        # not make the next call draw at once.
        self._last_draw = time.perf_counter()
        return True

    def close(self) -> None:
        """Stop the meshcat server this view started (if it started one); later updates
        are refused."""
        if self._closed:
            return
        self._closed = True
        if self._owns_server:
            window = self.viewer.window
            process = getattr(window, "server_proc", None)
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
            # Close our socket only: the zmq context is the process-wide instance.
            window.zmq_socket.close(linger=0)

    def __enter__(self) -> SceneView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ replay
    def animate(self, log: Log, fps: float = 30.0) -> None:
        """Load the whole run as a meshcat animation (played in the browser)."""
        meshcat = _meshcat()
        animation = meshcat.animation.Animation(default_framerate=fps)
        model, visual = self.robot.model, self.robot.visual_model
        assert visual is not None  # loaded by drawable
        geometry_data = pin.GeometryData(visual)
        data = self._data
        period = float(np.median(np.diff(log.t))) if len(log.t) > 1 else 1e-3
        step = max(1, round(1.0 / (fps * period)))
        indices = range(0, len(log.t), step)
        g = self._geometry
        self.viewer["tip trail"].set_object(
            g.Line(
                g.PointsGeometry(np.asarray(log.x).T),
                g.LineBasicMaterial(color=TRAIL_COLOR, linewidth=2),
            )
        )
        for frame_index, k in enumerate(indices):
            q = log.q[k]
            pin.forwardKinematics(model, data, q)
            pin.updateGeometryPlacements(model, data, visual, geometry_data)
            pin.updateFramePlacement(model, data, self._tip)
            tip = data.oMf[self._tip].translation
            # meshcat animates position and quaternion only: scales are separate tracks.
            with animation.at_frame(self.viewer, frame_index) as frame:
                for i, obj in enumerate(visual.geometryObjects):
                    node = frame[self._visualizer.getViewerNodeName(obj, pin.GeometryType.VISUAL)]
                    node.set_transform(geometry_data.oMg[i].homogeneous)
                    node.set_property("scale", "vector3", [float(v) for v in obj.meshScale])
                for node_name, wrench, offset in (
                    (self.true_node, log.h[k], self._estimate_offset),
                    (self.estimate_node, log.h_hat[k], 2.0 * self._estimate_offset),
                ):
                    T, scale = arrow_pose(tip + offset, self.force_scale * wrench[:3])
                    frame[node_name].set_transform(T)
                    frame[node_name].set_property("scale", "vector3", scale)
                for name in PHASE_COLORS:
                    marker = frame[f"tip/{name}"]
                    marker.set_transform(translation(tip))
                    active = str(log.phase[k]) == name
                    marker.set_property("scale", "vector3", [1.0] * 3 if active else HIDDEN_SCALE)
        self.viewer.set_animation(animation, play=True, repetitions=1)
