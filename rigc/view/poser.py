"""The Poser page: the rig's scene, the joint sliders, and the controls above them (pose dropdown,
reset, colouring, skeleton, "Copy pose as YAML", the status with any diagnostics), with a live
reload that swaps in a recompiled rig and keeps the pose.

Threads: viser runs page callbacks on a pool, the live reload runs in the command's main thread,
and one worker applies slider moves. One re-entrant lock guards the state and the scene. Slider
moves only mark the pose dirty; the worker recomputes from the current state, so a burst of drag
events costs one or two bone updates, not one each (on a 500-joint rig a drag otherwise left
Python busy for seconds after the mouse stopped).
"""

from __future__ import annotations

import html
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from rigc.compiler import CompiledRig
from rigc.diagnostics import Diagnostic
from rigc.model import REST
from rigc.view.controls import EchoGuard, FolderControls, SelectorControls, make_controls
from rigc.view.layout import COLOR_BY, Framing, frame_all_poses
from rigc.view.manipulate import Manipulator
from rigc.view.pose import PoseState
from rigc.view.scene import ViewScene


class Poser:
    """The page for one spec; `load` replaces the rig (live reload), `show_problems` keeps it."""

    def __init__(
        self,
        server: Any,
        compiled: CompiledRig,
        *,
        pose: str = REST,
        color_by: str = "part",
        layout: str = "auto",
        echo: Callable[[str], None] = print,
        spec: str | None = None,
        root: str | None = None,
        editable: bool = False,
        token: str | None = None,
        client_path: Callable[[int], str | None] | None = None,
    ):
        """`spec` (and `root`): the file the page edits (rigc.view.manipulate); editing needs
        `editable` and, with a `token`, a page whose websocket path (`client_path`) carries it."""
        self.server, self.layout, self.color_by, self.echo = server, layout, color_by, echo
        # The server is already listening: a page event may arrive while the GUI is being built.
        # Everything a callback touches exists before the first callback is registered, and
        # callbacks take the lock, held here until the page is complete.
        self.lock = threading.RLock()
        self._wake = threading.Condition()
        self._requested = self._served = 0
        self._stopped = False
        with self.lock:
            self.compiled = compiled
            self.state = PoseState.at_rest(compiled.rig, compiled.skeleton)
            self.state.set_pose(compiled.rig.pose(pose))
            self.pose_name = pose
            self.guard = EchoGuard()
            self.framing: Framing = frame_all_poses(compiled)
            self.scene = ViewScene(server)
            # Clicks anywhere in the view, picked by their ray (rigc.view.layout.pick_joint): a
            # per-mesh on_click makes viser's client take the pointer from a gizmo drawn over
            # the mesh, so a ring over a leg could not be grabbed.
            server.scene.on_click()(self._clicked)
            self._build_top(compiled)
            self.manip = Manipulator(self, spec, root, editable, token, client_path)
            self.controls: FolderControls | SelectorControls = make_controls(
                server, self.state, self.lock, self.request_refresh, layout
            )
            self.scene.show(compiled, color_by, self.state.world(compiled.skeleton))
            self.scene.frame(self.framing, clients=True)
            self._show_status(compiled, compiled.warnings, "")
            self.manip.place()
        self._worker = threading.Thread(target=self._refresh_loop, name="rigc-view-refresh", daemon=True)
        self._worker.start()

    def _build_top(self, compiled: CompiledRig) -> None:
        gui = self.server.gui
        self.status = gui.add_markdown("")
        self.problems = gui.add_html("", visible=False)
        self.pose_dropdown = gui.add_dropdown("Pose", compiled.rig.pose_names(), initial_value=self.pose_name)
        self.reset_button = gui.add_button("Reset")
        self.color_dropdown = gui.add_dropdown("Colour by", COLOR_BY, initial_value=self.color_by)
        self.skeleton_checkbox = gui.add_checkbox("Show skeleton", initial_value=False)
        self.copy_button = gui.add_button("Copy pose as YAML")
        self.yaml_text = gui.add_markdown("")
        self.pose_dropdown.on_update(
            lambda _e: None if self.guard.active else self.apply_pose(self.pose_dropdown.value)
        )
        self.reset_button.on_click(lambda _e: self.apply_pose(REST))
        self.color_dropdown.on_update(lambda _e: self.set_color_by(self.color_dropdown.value))
        self.skeleton_checkbox.on_update(lambda _e: self.show_skeleton(self.skeleton_checkbox.value))
        self.copy_button.on_click(lambda _e: self.copy_pose())

    # ---- posing ----------------------------------------------------------------------------

    def apply_pose(self, name: str) -> None:
        """Set every slider to a named pose (the dropdown, Reset, or Python)."""
        with self.lock:
            if name not in self.compiled.rig.pose_names():  # a page still showing the old spec's list
                return
            self.state.set_pose(self.compiled.rig.pose(name))
            self.pose_name = name
            self._set_dropdown(name)
            self.controls.sync()
            self.refresh_now()

    def _set_dropdown(self, name: str, options: Sequence[str] | None = None) -> None:
        with self.guard.writing():
            if options is not None:
                self.pose_dropdown.value = REST
                self.pose_dropdown.options = list(options)
            if self.pose_dropdown.value != name:
                self.pose_dropdown.value = name

    def world(self) -> np.ndarray:
        """The posed world matrices (J, 4, 4) of the page's pose."""
        with self.lock:
            return self.state.world(self.compiled.skeleton)

    def refresh_now(self) -> int:
        """Pose the scene from the state (and the gizmos); returns the number of bones sent."""
        with self.lock:
            sent = self.scene.set_world(self.state.world(self.compiled.skeleton))
            manip = getattr(self, "manip", None)
            if manip is not None and sent:
                manip.place()
            return sent

    def _clicked(self, event: Any) -> None:
        if getattr(self, "manip", None) is not None:
            self.manip.clicked(event.ray_origin, event.ray_direction)

    def request_refresh(self) -> None:
        """Coalesced: the worker poses the scene from the state as it is when it gets there."""
        with self._wake:
            self._requested += 1
            self._wake.notify()

    def settle(self, timeout: float = 10.0) -> bool:
        """Wait until every refresh asked for so far has been applied (for tests and benches)."""
        with self._wake:
            target = self._requested
            return self._wake.wait_for(lambda: self._served >= target, timeout)

    def _refresh_loop(self) -> None:
        while True:
            with self._wake:
                self._wake.wait_for(lambda: self._requested > self._served or self._stopped)
                if self._stopped:
                    return
                target = self._requested
            try:
                self.refresh_now()
            except Exception:  # keep posing after a bug: say it on the terminal, never go silent
                traceback.print_exc()
            with self._wake:
                self._served = target
                self._wake.notify_all()

    def stop(self) -> None:
        """End the worker (after the refresh it may be doing) before the server stops."""
        with self._wake:
            self._stopped = True
            self._wake.notify_all()
        if self._worker is not threading.current_thread():
            self._worker.join(timeout=5.0)

    # ---- the other controls ----------------------------------------------------------------

    def set_color_by(self, color_by: str) -> None:
        """Colour by part or by bone (the page's dropdown, or Python)."""
        with self.lock:
            if color_by == self.color_by:
                return
            self.color_by = color_by
            if self.color_dropdown.value != color_by:
                self.color_dropdown.value = color_by  # runs this again, which returns at once
            self.scene.show(self.compiled, color_by, self.state.world(self.compiled.skeleton))

    def show_skeleton(self, visible: bool) -> None:
        with self.lock:
            self.scene.set_skeleton_visible(visible)

    def copy_pose(self, name: str = "my_pose") -> str:
        """The current pose as a `poses:` entry, in the page and on the terminal."""
        with self.lock:
            text = self.state.as_yaml(name)
        self.yaml_text.content = "Add this to the spec's `poses:`\n\n```yaml\n" + text + "```"
        self.echo(text.rstrip("\n"))
        return text

    # ---- live reload -----------------------------------------------------------------------

    def load(self, compiled: CompiledRig, note: str = "") -> None:
        """Show a recompiled rig: the same sliders' values for joints that still exist (clamped
        to their new limits), or, if the pose chosen last is untouched, its new definition."""
        with self.lock, self.server.atomic():
            names = compiled.rig.pose_names()
            follow = self.pose_name in names and self.state.matches(self.compiled.rig.pose(self.pose_name))
            state = self.state.carried_to(compiled.rig, compiled.skeleton)
            if follow:
                state.set_pose(compiled.rig.pose(self.pose_name))
            self.pose_name = self.pose_name if self.pose_name in names else REST
            self.compiled, self.state = compiled, state
            self._set_dropdown(self.pose_name, names)
            if self.controls.fits(state):
                self.controls.rebind(state)
            else:
                chosen = getattr(self.controls, "current", None)
                chosen_name = self.controls.state.rig.joints[chosen].name if chosen is not None else None
                self.controls.remove()
                self.controls = make_controls(
                    self.server, state, self.lock, self.request_refresh, self.layout
                )
                names = [j.name for j in compiled.rig.joints]
                if chosen_name in names and hasattr(self.controls, "select"):  # the selector keeps its joint
                    joint = names.index(chosen_name)
                    if joint in getattr(self.controls, "joints", ()):
                        self.controls.select(joint)
            self.scene.show(compiled, self.color_by, state.world(compiled.skeleton))
            framing = frame_all_poses(compiled)
            self.scene.frame(framing, clients=_moved(self.framing, framing))
            self.framing = framing
            self._show_status(compiled, compiled.warnings, note)
            self.manip.rebind()

    def show_problems(self, diagnostics: Sequence[Diagnostic]) -> None:
        """A spec that no longer compiles: its diagnostics in the page; the last good rig stays."""
        with self.lock:
            self._show_status(self.compiled, diagnostics, "")

    def show_bug(self, trace: str) -> None:
        """A bug in rigc while recompiling: its traceback in the page; the last good rig stays."""
        with self.lock:
            self._show_status(self.compiled, (), "")
            self.problems.content = _bug_html(trace)
            self.problems.visible = True

    def _show_status(self, compiled: CompiledRig, problems: Sequence[Diagnostic], note: str) -> None:
        rig = compiled.rig
        text = (
            f"**{rig.name}** ({rig.display_path}): {len(rig.joints)} joints, {len(rig.parts)} parts, "
            f"{len(compiled.faces)} triangles"
        )
        self.status.content = text + (f"  \n{note}" if note else "")
        self.problems.content = _problems_html(problems)
        self.problems.visible = bool(problems)


def _moved(old: Framing, new: Framing) -> bool:
    """Whether a reload changed the rig's extent enough to re-aim open tabs' cameras (a small
    edit keeps the view the user has orbited to)."""
    shift = sum((a - b) ** 2 for a, b in zip(old.look_at, new.look_at, strict=True)) ** 0.5
    return shift > 0.25 * old.radius or not 0.8 <= new.radius / old.radius <= 1.25


def _panel_html(head: str, text: str, color: str) -> str:
    """A titled, timestamped block of preformatted lines wrapped to the panel's width (a markdown
    code block would cut them off at its edge)."""
    lines = html.escape(text, quote=False)
    return (
        f'<div style="font-size: 0.85em; padding: 0 0.75em"><b>{head}</b> ({time.strftime("%H:%M:%S")})'
        f'<pre style="white-space: pre-wrap; overflow-wrap: anywhere; color: {color}; margin: 0.3em 0">'
        f"{lines}</pre></div>"
    )


def _bug_html(trace: str) -> str:
    head = "A bug in rigc stopped the recompile (please report it); the page keeps the last good rig."
    return _panel_html(head, trace.rstrip("\n"), "#b00020")


def _problems_html(problems: Sequence[Diagnostic]) -> str:
    """A failing spec's diagnostics (or a good one's warnings), the same PATH:LINE:COL lines as
    on the terminal, wrapped to the panel's width (a markdown code block would cut them off)."""
    if not problems:
        return ""
    failed = any(d.severity == "error" for d in problems)
    head = "The spec does not compile; the page keeps the last good rig." if failed else "Warnings:"
    text = "\n".join(d.format_text() for d in problems)
    return _panel_html(head, text, "#b00020" if failed else "#8a5a00")
