"""Direct manipulation and editing in the page: select a joint (click a part, or a bone while the
skeleton shows, or the "Selected" dropdown), turn it with a rotation gizmo at its head (rings on
its free axes only), slide it along its sliding axes with arrows at its head, drag its tail with an IK handle (the chain up to the anchor follows), and in
edit mode move its head (`at`) and tail, change its roll and limits, then save into the spec.

Posing is allowed on every page; editing the file only on an editable page (loopback unless
--read-only; another host only with --edit, and then each edit must come from a page opened
with the token URL: its websocket path carries the token). Python callers (tests) pass
client=None and are trusted.

Frames: the gizmo at a joint shows its posed world frame F * S (F: the parent's posed frame
times the joint's offset; S = Rz * Ry * Rx). A ring drag's orientation G becomes the in-limit
angles nearest F^T * G (rigc.view.ik), and the gizmo is set back to what those angles give, so
it stops at a limit. A slide arrow's drag to P becomes the in-limit offsets nearest F^-1 * P
along the sliding axes (F's axes are the ones a joint slides on: S = Tr(slides) * R). Edit-mode edits recompile in this process (rigc.pipeline.build from the
page's text); the last compiled text is the page's, and a refused edit leaves it as it was.

Numbers written: angles to 0.01 degree (towards the inside of a limit), limits and roll to 0.1
degree, lengths to a tenth of the translate slider's step (0.1 mm on a 2 m rig); the page is set
to the rounded values before it saves, so the file compiles to exactly what the page shows.
"""

from __future__ import annotations

import math
import re
import threading
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np
import yaml

from rigc.atomic import OutputError
from rigc.frontend.spec_edit import EditError
from rigc.frontend.yaml_source import _CoreSchemaLoader
from rigc.geometry.transforms import quaternions_from_matrices, rotation_xyz
from rigc.model import AXES, REST
from rigc.pipeline import build
from rigc.view.document import SaveRefused, SpecDocument, joint_edit, pose_value, rounded_angle, written_entry
from rigc.view.ik import ChainSolver, ancestors, angles_from_rotation, default_anchor
from rigc.view.layout import pick_joint
from rigc.view.pose import PoseState, translate_step

ANGLE_DECIMALS = 2  # saved pose angles
LIMIT_DECIMALS = 1  # limits and roll
NONE = "(none)"
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _wxyz(r: np.ndarray) -> np.ndarray:
    xyzw = quaternions_from_matrices(r[None])[0]
    return np.array([xyzw[3], xyzw[0], xyzw[1], xyzw[2]])


def _matrix(wxyz: Any) -> np.ndarray:
    w, x, y, z = np.asarray(wxyz, dtype=np.float64) / np.linalg.norm(wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class Manipulator:
    """Selection, gizmos, IK and edit mode of one Poser."""

    def __init__(
        self,
        poser: Any,  # rigc.view.poser.Poser (which imports this module)
        spec: str | None,
        root: str | None,
        editable: bool,
        token: str | None,
        client_path: Callable[[int], str | None] | None = None,
    ):
        self.poser, self.spec, self.root = poser, spec, root
        self.editable, self.token = editable and spec is not None, token
        self.client_path = client_path
        self.document = SpecDocument(spec) if self.editable else None
        self.selected: int | None = None
        self.anchor: int | None = None
        self.mode = "pose"
        self._saved_pose: PoseState | None = None  # the pose mode's pose while edit mode shows rest
        self._solver: ChainSolver | None = None
        self._drag_key: tuple | None = None
        self._pending: tuple | None = None
        self._dragged: Any = None  # the gizmo the page is dragging, if any
        self._pending_lock = threading.Lock()
        self._busy = False
        self.message = ""
        self._build_gui()

    # ---- the GUI ----------------------------------------------------------------------------

    def _build_gui(self) -> None:
        gui, rig = self.poser.server.gui, self.poser.compiled.rig
        with gui.add_folder("Manipulate", expand_by_default=True):
            self.select_dropdown = gui.add_dropdown("Selected", [NONE, *(j.name for j in rig.joints)])
            self.anchor_dropdown = gui.add_dropdown("IK anchor", [NONE], visible=False)
            self.mode_dropdown = gui.add_dropdown(
                "Mode", ["pose", "edit"] if self.editable else ["pose"], initial_value="pose"
            )
            self.pose_name = gui.add_text("Pose name", "my_pose", visible=self.editable)
            self.save_pose_button = gui.add_button("Save pose", visible=self.editable)
            self.save_skeleton_button = gui.add_button("Save skeleton", visible=self.editable)
            self.undo_button = gui.add_button("Undo", visible=self.editable)
            self.redo_button = gui.add_button("Redo", visible=self.editable)
            self.edit_note = gui.add_markdown("")
        self.edit_folder = gui.add_folder("Edit joint", expand_by_default=True, visible=False)
        with self.edit_folder:
            self.roll_slider = gui.add_slider("roll", min=-180.0, max=180.0, step=0.1, initial_value=0.0)
            self.free_boxes, self.limit_sliders = [], []
            for axis in AXES:
                self.free_boxes.append(gui.add_checkbox(f"{axis} free", initial_value=True))
                self.limit_sliders.append(
                    gui.add_multi_slider(
                        f"{axis} limits", min=-180.0, max=180.0, step=0.1, initial_value=(-180.0, 180.0)
                    )
                )
        self._writing = self.poser.guard
        self.select_dropdown.on_update(lambda e: self._page(e, lambda: self._chosen()))
        self.anchor_dropdown.on_update(lambda e: self._page(e, lambda: self._anchor_chosen()))
        self.mode_dropdown.on_update(lambda e: self._page(e, lambda: self.set_mode(self.mode_dropdown.value)))
        self.save_pose_button.on_click(lambda e: self._edit(e, lambda: self.save_pose(self.pose_name.value)))
        self.save_skeleton_button.on_click(lambda e: self._edit(e, self.save_skeleton))
        self.undo_button.on_click(lambda e: self._edit(e, self.undo))
        self.redo_button.on_click(lambda e: self._edit(e, self.redo))
        self.roll_slider.on_update(lambda e: self._edit(e, lambda: self.set_roll(self.roll_slider.value)))
        for a in range(3):
            self.free_boxes[a].on_update(lambda e, a=a: self._edit(e, lambda: self._limits_from_page(a)))
            self.limit_sliders[a].on_update(lambda e, a=a: self._edit(e, lambda: self._limits_from_page(a)))
        self.rings: list[Any] = [None, None, None]  # one gizmo per axis: see place()
        self.mover: Any = None
        self.handle: Any = None
        self.slide_arrows: Any = None  # arrows on the selected joint's sliding axes (pose mode)
        self._names: dict[int, str] = {i: j.name for i, j in enumerate(rig.joints)}

    def _page(self, event: Any, action: Callable[[], None]) -> None:
        if self._writing.active:
            return
        with self.poser.lock:
            action()

    def allowed(self, client: Any) -> str | None:
        """None if this client may edit the file, else why not."""
        if not self.editable:
            return "this page is read-only (rigc view --read-only, or another --host without --edit)"
        if self.token is None or client is None:
            return None
        path = self.client_path(client.client_id) if self.client_path else None
        if path is None or path.strip("/") != self.token:
            return "this edit did not present the page's token; open the URL rigc view printed"
        return None

    def _edit(self, event: Any, action: Callable[[], None]) -> None:
        if self._writing.active:
            return
        refusal = self.allowed(getattr(event, "client", None))
        with self.poser.lock:
            if refusal is not None:
                self.say(f"Refused: {refusal}.")
                self._show_joint()
                return
            action()

    def say(self, text: str) -> None:
        self.message = text
        self.edit_note.content = text

    # ---- selection --------------------------------------------------------------------------

    def clicked(self, origin: Any, direction: Any) -> int | None:
        """A click in the 3D view: select the joint under it (a bone while the skeleton shows)."""
        with self.poser.lock:
            poser = self.poser
            joint = pick_joint(
                poser.compiled, poser.world(), origin, direction, bones=poser.scene.skeleton_visible
            )
            if joint is not None:
                self.select(joint)
            return joint

    def select(self, joint: int | None) -> None:
        with self.poser.lock:
            self.selected = joint
            rig = self.poser.compiled.rig
            self._names = {i: j.name for i, j in enumerate(rig.joints)}  # for rebind() after a reload
            name = NONE if joint is None else rig.joints[joint].name
            with self._writing.writing():
                if self.select_dropdown.value != name:
                    self.select_dropdown.value = name
            self.anchor = None if joint is None else default_anchor(rig, joint)
            self._solver = None
            self._show_anchor()
            self._show_joint()
            self.place()

    def _chosen(self) -> None:
        rig = self.poser.compiled.rig
        value = self.select_dropdown.value
        self.select(rig.joint_index(value) if any(j.name == value for j in rig.joints) else None)

    def _show_anchor(self) -> None:
        rig = self.poser.compiled.rig
        with self._writing.writing():
            if self.selected is None or rig.joints[self.selected].parent < 0:
                self.anchor_dropdown.visible = False
                return
            names = [rig.joints[i].name for i in ancestors(rig, self.selected)]
            self.anchor_dropdown.options = names
            self.anchor_dropdown.value = rig.joints[self.anchor].name
            self.anchor_dropdown.visible = self.mode == "pose"

    def _anchor_chosen(self) -> None:
        value = self.anchor_dropdown.value
        rig = self.poser.compiled.rig
        if any(j.name == value for j in rig.joints):
            self.set_anchor(rig.joint_index(value))

    def set_anchor(self, joint: int) -> None:
        with self.poser.lock:
            if self.selected is not None and joint in ancestors(self.poser.compiled.rig, self.selected):
                self.anchor, self._solver = joint, None
                self._show_anchor()

    def rebind(self) -> None:
        """After a reload: the same joint by name (or none), the gizmos where it now is."""
        with self.poser.lock:
            rig = self.poser.compiled.rig
            with self._writing.writing():
                self.select_dropdown.options = [NONE, *(j.name for j in rig.joints)]
            name = self.select_dropdown_name
            joint = next((i for i, j in enumerate(rig.joints) if j.name == name), None)
            anchor = self.anchor_name
            self.select(joint)
            if joint is not None and anchor is not None:
                other = next((i for i, j in enumerate(rig.joints) if j.name == anchor), None)
                if other is not None:
                    self.set_anchor(other)

    @property
    def select_dropdown_name(self) -> str | None:
        """The selected joint's name in the rig it was selected on."""
        return None if self.selected is None else self._names[self.selected]

    @property
    def anchor_name(self) -> str | None:
        return None if self.anchor is None else self._names.get(self.anchor)

    # ---- gizmos -----------------------------------------------------------------------------

    def place(self) -> None:
        """Gizmos where the selected joint is: in pose mode a ring per free axis and an arrow per
        sliding axis (in the frame it slides in, F) at its head and an IK handle at its tail; in
        edit mode arrows at its head (`at`) and at its tail.

        viser's gizmo (drei's PivotControls) draws the ring about an axis when the OTHER two axes
        are active, so one gizmo cannot show the rings of, say, x and y without z's: each axis
        gets its own gizmo, active on the other two, with only rotations enabled."""
        poser = self.poser
        rig = poser.compiled.rig
        with poser.lock, poser.server.atomic(), self._writing.writing():
            size = poser.compiled.skeleton.size
            for a in range(3):
                axes = tuple(b != a for b in range(3))
                self.rings[a] = self._controls(
                    self.rings[a], f"/manipulate/ring_{AXES[a]}", 0.16 * size, axes, True
                )
            self.mover = self._controls(self.mover, "/manipulate/head", 0.1 * size, (True,) * 3, False)
            self.handle = self._controls(self.handle, "/manipulate/reach", 0.06 * size, (True,) * 3, False)
            joint = None if self.selected is None else rig.joints[self.selected]
            slides = tuple(lim is not None for lim in joint.slides) if joint else (True,) * 3
            self.slide_arrows = self._controls(
                self.slide_arrows, "/manipulate/slide", 0.12 * size, slides, False, planes=False
            )
            if joint is None:
                for gizmo in (*self.rings, self.mover, self.handle, self.slide_arrows):
                    gizmo.visible = False
                return
            i = self.selected
            world = poser.world()
            edit = self.mode == "edit"
            head = world[i, :3, 3]
            frame = _wxyz(world[i, :3, :3])
            for a, ring in enumerate(self.rings):
                self._put(ring, head, frame)
                ring.visible = not edit and joint.limits[a] is not None
            slide_frame = world[i, :3, :3] @ rotation_xyz(poser.state.rotations[i]).T  # F = G * R^-1
            self._put(self.slide_arrows, head, _wxyz(slide_frame))
            self.slide_arrows.visible = not edit and joint.slides_any
            self._put(self.mover, head, (1.0, 0.0, 0.0, 0.0))
            self.mover.visible = edit
            tail = head + world[i, :3, 1] * poser.compiled.skeleton.lengths[i]
            self._put(self.handle, tail, (1.0, 0.0, 0.0, 0.0))
            self.handle.visible = edit or joint.parent >= 0

    def _put(self, gizmo: Any, position: Any, wxyz: Any) -> None:
        """Move a gizmo, unless the page is dragging it: its client composes the drag onto the
        orientation it grabbed, and a write from here mid-drag would compound (a ring past its
        limit shows so until the mouse is released, then snaps back to the joint)."""
        if gizmo is not self._dragged:
            gizmo.position, gizmo.wxyz = position, wxyz

    def _controls(
        self, handle: Any, name: str, scale: float, axes: tuple, rotate: bool, planes: bool = True
    ) -> Any:
        """A gizmo, re-added only when its kind changes (viser sets axes and modes at creation):
        rings (`rotate`), or arrows on `axes` and, with `planes`, squares for their planes."""
        key = (scale, axes, rotate, planes)
        if handle is not None and getattr(handle, "_rigc_key", None) == key:
            return handle
        scene = self.poser.server.scene
        new = scene.add_transform_controls(
            name, scale=scale, active_axes=axes, disable_axes=rotate, disable_sliders=rotate or not planes,
            disable_rotations=not rotate, depth_test=False, visible=False,
        )  # fmt: skip
        new._rigc_key = key
        which = "rotate" if rotate else name.rsplit("/", 1)[-1]
        new.on_update(lambda e: self._gizmo_event(which, e))
        return new

    @property
    def busy(self) -> bool:
        """A gizmo drag is under way or its last event is still being handled."""
        with self._pending_lock:
            return self._busy or self._pending is not None or self._dragged is not None

    def _gizmo_event(self, which: str, event: Any) -> None:
        """A gizmo moved in the page. Events come ~20 times a second while a drag lasts and an
        edit-mode move recompiles (~0.1 s on the biped): only the latest waiting event is
        handled, by whichever thread is already handling one (no backlog after the mouse stops)."""
        if self._writing.active:
            return
        target = event.target
        self._dragged = target if event.phase != "end" else None
        item = (
            which,
            np.array(target.wxyz, float),
            np.array(target.position, float),
            event.client,
            event.phase,
        )
        with self._pending_lock:
            ended = self._pending is not None and self._pending[4] == "end"
            self._pending = item if not ended else self._pending
            if self._busy:
                return
            self._busy = True
        while True:
            with self._pending_lock:
                item, self._pending = self._pending, None
                if item is None:
                    self._busy = False
                    return
            try:
                self._gizmo_moved(*item)
            except Exception:  # keep the page's gizmos working after a bug: say it on the terminal
                traceback.print_exc()

    def _gizmo_moved(
        self, which: str, wxyz: np.ndarray, position: np.ndarray, client: Any, phase: str
    ) -> None:
        with self.poser.lock:
            if self.mode == "edit":
                if which not in ("head", "reach"):
                    return  # a pose-mode gizmo's late event
                self._edit_move("at" if which == "head" else "tail", position, client)
            elif which == "rotate":
                self.turn(wxyz)
            elif which == "slide":
                self.slide_to(position)
            else:
                self.reach(position)
            if phase == "end":
                self._solver = None
                self._drag_key = None
                self.place()

    def turn(self, wxyz: Any) -> np.ndarray:
        """The rotation gizmo turned to `wxyz` (world): the joint takes the in-limit angles
        nearest it, the sliders follow, and the gizmo is set back to those angles."""
        poser = self.poser
        with poser.lock:
            i = self.selected
            if i is None:
                return np.zeros(3)
            world = poser.world()
            state = poser.state
            current = state.rotations[i].copy()
            frame = world[i, :3, :3] @ rotation_xyz(current).T  # F = G * S^-1
            angles = angles_from_rotation(poser.compiled.rig, i, frame.T @ _matrix(wxyz), current)
            for a in range(3):
                state.set_rotation(i, a, angles[a])
            poser.controls.sync()
            poser.refresh_now()
            self.place()
            return state.rotations[i].copy()

    def slide_to(self, target: Any) -> np.ndarray:
        """The slide arrows dragged to `target` (world): each sliding axis of the joint takes
        the in-limit offset nearest the target's coordinate along it (in the frame F the joint
        slides in; its other axes stay), the sliders follow, and the arrows are set back there.
        Returns the joint's offsets (tx, ty, tz)."""
        poser = self.poser
        with poser.lock:
            i = self.selected
            if i is None:
                return np.zeros(3)
            state = poser.state
            world = poser.world()
            frame = world[i, :3, :3] @ rotation_xyz(state.rotations[i]).T  # F = G * S^-1, S = Tr(s) R
            origin = world[i, :3, 3] - frame @ state.slides[i]
            wanted = frame.T @ (np.asarray(target, float) - origin)
            for a, lim in enumerate(poser.compiled.rig.joints[i].slides):
                if lim is not None:
                    state.set_slide(i, a, float(wanted[a]))
            poser.controls.sync()
            poser.refresh_now()
            self.place()
            return state.slides[i].copy()

    def reach(self, target: Any) -> float:
        """The IK handle dragged to `target` (world): the chain from the anchor down follows,
        within its limits; returns the distance left between the tail and the target."""
        poser = self.poser
        with poser.lock:
            i = self.selected
            if i is None or self.anchor is None:
                return math.inf
            if self._solver is None:
                size = poser.compiled.skeleton.size
                self._solver = ChainSolver(poser.compiled.rig, poser.compiled.skeleton, i, self.anchor, size)
            state = poser.state
            result = self._solver.solve(
                poser.world(), state.rotations, state.translate, np.asarray(target, float), state.slides
            )
            for k in self._solver.chain:
                for a in range(3):
                    state.set_rotation(k, a, result.rotations[k, a])
            poser.controls.sync()
            poser.refresh_now()
            with poser.server.atomic(), self._writing.writing():
                world = poser.world()
                for ring in self.rings:
                    self._put(ring, world[i, :3, 3], _wxyz(world[i, :3, :3]))
            return result.error

    # ---- modes ------------------------------------------------------------------------------

    def set_mode(self, mode: str) -> None:
        """ "pose" or "edit" (the rest pose, the gizmos move head and tail, the joint's roll and
        limits in the "Edit joint" folder); the pose comes back on leaving edit mode."""
        poser = self.poser
        with poser.lock:
            if mode == self.mode or (mode == "edit" and not self.editable):
                return
            self.mode = mode
            with self._writing.writing():
                if self.mode_dropdown.value != mode:
                    self.mode_dropdown.value = mode
            state = poser.state
            if mode == "edit":
                self._saved_pose = PoseState(
                    state.rig, state.rotations.copy(), state.translate.copy(), state.span, state.slides.copy()
                )
                poser.apply_pose(REST)
            elif self._saved_pose is not None:
                # by joint name: edits (here or in another editor) may have added or removed joints
                back = self._saved_pose.carried_to(state.rig, poser.compiled.skeleton)
                state.rotations[:], state.translate[:], state.slides[:] = (
                    back.rotations,
                    back.translate,
                    back.slides,
                )
                poser.controls.sync()
                poser.refresh_now()
            self.edit_folder.visible = mode == "edit"
            self._show_anchor()
            self._show_joint()
            self.place()

    def _show_joint(self) -> None:
        """The edit folder shows the selected joint's roll and limits."""
        if self.selected is None:
            return
        joint = self.poser.compiled.rig.joints[self.selected]
        with self.poser.server.atomic(), self._writing.writing():
            self.roll_slider.value = float(joint.roll)
            for a, lim in enumerate(joint.limits):
                self.free_boxes[a].value = lim is not None
                self.limit_sliders[a].value = (lim[0], lim[1]) if lim is not None else (-180.0, 180.0)
            note = written_entry(self.poser.compiled.rig, self.selected).note
            self.edit_folder.label = f"Edit joint {joint.name}" + (f" ({note})" if note else "")

    # ---- skeleton edits ----------------------------------------------------------------------

    def _lengths(self, value: float) -> float:
        decimals = max(0, -math.floor(math.log10(translate_step(self.poser.state.span)))) + 1
        return round(float(value), decimals) + 0.0

    def _edit_move(self, field: str, position: np.ndarray, client: Any) -> bool:
        """Edit mode: the head (`at`) or tail gizmo moved to a world position (rest pose)."""
        refusal = self.allowed(client)
        if refusal is not None:
            self.say(f"Refused: {refusal}.")
            self.place()
            return False
        if self.selected is None:
            return False
        i = self.selected
        skel = self.poser.compiled.skeleton
        rig = self.poser.compiled.rig
        parent = rig.joints[i].parent
        if field == "at":
            value = position - (skel.heads[parent] if parent >= 0 else 0.0)
        else:
            value = position - skel.heads[i]
        value = [self._lengths(v) for v in value]
        merge = self._drag_key == (field, i)
        self._drag_key = (field, i)
        return self.edit_joint(i, field, value, merge=merge)

    def move_head(self, position: Any) -> bool:
        """Edit mode's head gizmo moved the selected joint's head to `position` (world, rest)."""
        with self.poser.lock:
            return self._edit_move("at", np.asarray(position, float), None)

    def move_tail(self, position: Any) -> bool:
        with self.poser.lock:
            return self._edit_move("tail", np.asarray(position, float), None)

    def set_roll(self, degrees: float) -> bool:
        if self.selected is None:
            return False
        return self.edit_joint(self.selected, "roll", round(float(degrees), LIMIT_DECIMALS) + 0.0)

    def _limits_from_page(self, axis: int) -> None:
        free = bool(self.free_boxes[axis].value)
        lo, hi = self.limit_sliders[axis].value
        self.set_limit(axis, (float(lo), float(hi)) if free else None)

    def set_limit(self, axis: int, limit: tuple[float, float] | None) -> bool:
        """An axis's [min, max] degrees, or None to lock it."""
        if self.selected is None:
            return False
        joint = self.poser.compiled.rig.joints[self.selected]
        limits = list(joint.limits)
        limits[axis] = (
            None
            if limit is None
            else (round(limit[0], LIMIT_DECIMALS) + 0.0, round(limit[1], LIMIT_DECIMALS) + 0.0)
        )
        return self.edit_joint(self.selected, "dof", tuple(limits))

    def edit_joint(self, joint: int, field: str, value: Any, merge: bool = False) -> bool:
        """One skeleton edit: the page's text changes, recompiles in this process, and the page
        shows the new mesh; an edit the front end refuses leaves everything as it was and shows
        its message. True if it took."""
        with self.poser.lock:
            doc = self.document
            if doc is None:
                self.say("Refused: this page is read-only.")
                return False
            path, written = joint_edit(self.poser.compiled.rig, joint, field, value)
            try:
                text = doc.preview(path, written)
            except EditError as exc:
                self.say(f"Refused: {exc}.")
                return False
            if not self._apply(text, merge=merge):
                return False
            self.say(f"{field} of {self.poser.compiled.rig.joints[joint].name} changed (not saved yet)")
            return True

    def _apply(self, text: str, merge: bool = False, note: str = "") -> bool:
        """Compile `text`; if it is good, make it the page's text and show it."""
        doc = self.document
        assert doc is not None
        if text == doc.text:
            return True
        result = build(self.spec, self.root, catch_bugs=True, source=doc.encode(text))
        if result.compiled is None:
            if result.bug is not None:
                self.poser.show_bug(result.bug)
            else:
                self.poser.show_problems(result.diagnostics)
            first = result.diagnostics[0].format_text() if result.diagnostics else "a bug in rigc"
            self.say(f"Refused (the last good state stays): {first}")
            self._show_joint()
            return False
        doc.commit(text, merge=merge)
        self.poser.load(result.compiled, note or "edited in the page")
        return True

    # ---- saving, undo, redo ------------------------------------------------------------------

    def _rounded_state(self) -> None:
        """The page's pose at the precision it will be saved with (the page shows it so)."""
        state = self.poser.state
        for i in range(len(state.rig.joints)):
            for a in range(3):
                state.set_rotation(
                    i, a, rounded_angle(state.rotations[i, a], state.limits(i, a), ANGLE_DECIMALS)
                )
        for a in range(3):
            state.set_translate(a, self._lengths(state.translate[a]))
        for i in range(len(state.rig.joints)):
            for a in range(3):
                state.set_slide(i, a, state.rounded_slide(i, a))
        self.poser.controls.sync()
        self.poser.refresh_now()

    def save_pose(self, name: str) -> bool:
        """Add or replace the pose `name` in the file (with the page's unsaved skeleton edits)."""
        with self.poser.lock:
            doc = self.document
            if doc is None:
                self.say("Refused: this page is read-only.")
                return False
            if not _NAME.match(name or "") or name == REST:
                self.say(f"Refused: '{name}' is not a pose name (letters, digits, _; not 'rest').")
                return False
            if self.mode == "edit":
                self.say("Refused: edit mode shows the rest pose; go back to pose mode to save a pose.")
                return False
            self._rounded_state()
            state = self.poser.state
            old = _poses_data(self.poser.compiled.rig.spec_path, doc.text)
            value = pose_value(state.rig, state.rotations, state.translate, old.get(name), state.slides)
            try:
                text = doc.preview(("poses", name), value if value else {})
            except EditError as exc:
                self.say(f"Refused: {exc}.")
                return False
            shown = (state.rotations.copy(), state.translate.copy(), state.slides.copy())
            if not self._apply(text, note=f"pose {name} saved"):
                return False
            if not self._write():
                return False
            self.poser.apply_pose(name)
            now = self.poser.state
            if not all(
                np.array_equal(a, b)
                for a, b in zip((now.rotations, now.translate, now.slides), shown, strict=True)
            ):
                raise AssertionError("the saved pose does not read back as the page showed it")
            self.say(f"Saved pose **{name}** into {doc.path.name}.")
            return True

    def save_skeleton(self) -> bool:
        """Write the page's skeleton edits into the file."""
        with self.poser.lock:
            doc = self.document
            if doc is None:
                self.say("Refused: this page is read-only.")
                return False
            if not doc.dirty:
                self.say("Nothing to save: the file holds what the page shows.")
                return True
            if self._write():
                self.say(f"Saved the skeleton into {doc.path.name}.")
                return True
            return False

    def _write(self) -> bool:
        doc = self.document
        assert doc is not None
        try:
            doc.save()
        except SaveRefused as exc:
            self.say(f"Refused: {exc}")
            return False
        except OutputError as exc:  # a full disk, a read-only file: the file stays as it was
            self.say(f"Not saved: {exc}; the file is as it was, the page keeps its edits.")
            return False
        return True

    def undo(self) -> bool:
        return self._step(back=True)

    def redo(self) -> bool:
        return self._step(back=False)

    def _step(self, back: bool) -> bool:
        """Undo or redo one page edit; while the file holds the page's text, the file follows."""
        with self.poser.lock:
            doc = self.document
            if doc is None:
                return False
            text = doc.step_back() if back else doc.step_forward()
            if text is None:
                self.say("Nothing to undo." if back else "Nothing to redo.")
                return False
            follow = not doc.dirty
            result = build(self.spec, self.root, catch_bugs=True, source=doc.encode(text))
            if result.compiled is None:
                self.say("Refused: that state no longer compiles (a mesh file changed?).")
                return False
            if follow and doc.changed_on_disk():
                self.say(f"Refused: {doc.path.name} changed on disk since the page read it.")
                return False
            doc.undo() if back else doc.redo()
            saved = follow and self._write()
            self.poser.load(result.compiled, "undone" if back else "redone")
            if follow and not saved:
                return True  # undone in the page; _write said why the file did not follow
            self.say(("Undone" if back else "Redone") + (" (and saved)." if follow else "."))
            return True

    def reloaded(self) -> None:
        """The live reload saw the spec change: if it was not the page's own save, the page takes
        the file as it is now and drops its unsaved edits."""
        doc = self.document
        if doc is not None and doc.reread():
            if doc.unreadable:
                self.say(f"{doc.path.name} cannot be read as it is now; the page keeps the last good rig.")
            else:
                self.say(f"{doc.path.name} changed on disk: the page shows it as it is now.")

    def source(self) -> bytes | None:
        """What the live reload compiles: the page's text (the file's unless edits are unsaved);
        None (the file itself, to say why) when the file cannot be read as it is."""
        doc = self.document
        return None if doc is None or doc.unreadable else doc.encode()


def _poses_data(spec_path: Any, text: str) -> dict:
    """The `poses:` mapping of the page's text as plain data (for keeping an entry's shape)."""
    try:
        data = yaml.load(text, Loader=_CoreSchemaLoader)
    except yaml.YAMLError:
        return {}  # the edit itself then says what is wrong with the text
    poses = data.get("poses") if isinstance(data, dict) else None
    return poses if isinstance(poses, dict) else {}
