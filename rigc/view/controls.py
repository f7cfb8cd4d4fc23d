"""The joint sliders: one per free axis with exactly the spec's limits (a locked axis has none),
plus the root's translate, each writing into the PoseState.

Two layouts, chosen by the number of joints:
- Up to FOLDER_JOINTS_MAX joints, one collapsed folder per joint inside a "Joints" folder: every
  slider is one click away.
- Above it, a constant-size selector: a "Joint" dropdown and one slider per axis, re-ranged to
  the chosen joint's limits (a locked axis's slider is hidden). Measured with viser 1.1.1 and
  headless Chromium on a 501-joint rig: a folder per joint (about 1000 sliders) took the page
  5-7 s to first show and froze it for 15-27 s on every live reload (the client removes and adds
  GUI elements one by one), while the selector showed in under 2 s and reloaded in under 1 s.

viser runs the page's slider callbacks on a thread pool, concurrently and out of order, and the
page's number box sends a typed value (999) before clamping it: each callback takes the lock,
clamps into the state, writes a clamped value back to the slider, and asks for one coalesced
refresh. Values set from Python run the callback at once in the same thread; an EchoGuard keeps
that from echoing, without ever skipping a page event that another thread is handling.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

from rigc.model import AXES, SLIDES
from rigc.view.pose import ROTATION_STEP, PoseState, slide_step, translate_step

FOLDER_JOINTS_MAX = 50
TRANSLATE = tuple(f"translate {axis}" for axis in AXES)
_WIDE = 1e9


class EchoGuard:
    """Marks the thread that is writing a widget from Python (viser runs the widget's callback at
    once in that thread, which must not act on its own write)."""

    def __init__(self) -> None:
        self._local = threading.local()

    @contextlib.contextmanager
    def writing(self) -> Iterator[None]:
        depth = getattr(self._local, "depth", 0)
        self._local.depth = depth + 1
        try:
            yield
        finally:
            self._local.depth = depth

    @property
    def active(self) -> bool:
        return getattr(self._local, "depth", 0) > 0


class _Controls:
    """What both layouts share: the state, the lock, the callbacks and the clamp-and-write-back."""

    def __init__(self, server: Any, state: PoseState, lock: threading.RLock, on_change: Callable[[], None]):
        self.server, self.gui = server, server.gui
        self.state, self.lock, self.on_change = state, lock, on_change
        self.guard = EchoGuard()
        self.alive = True
        self.handles: list[Any] = []  # removed on remove(); a folder takes its contents with it

    def fits(self, state: PoseState) -> bool:
        """Whether these sliders serve another state once re-ranged (`sync`): the same joints
        with the same sliders. A reload that only changed limits keeps the page's folders open
        and its chosen joint (rebuilt, every folder came back collapsed, the selector on joint 0)."""
        return _layout(state) == _layout(self.state)

    def rebind(self, state: PoseState) -> None:
        """Serve a recompiled rig's state with the same sliders: a live reload that changed no
        joint keeps the GUI as it is, and the page has nothing to rebuild."""
        with self.lock:
            self.state = state
            self.sync()

    def sync(self) -> None:
        raise NotImplementedError

    def posable(self) -> list[int]:
        """Joints with a slider: a free axis, or the root (its translate)."""
        rig = self.state.rig
        return [
            i
            for i, joint in enumerate(rig.joints)
            if joint.parent < 0
            or any(self.state.limits(i, a) is not None for a in range(3))
            or joint.slides_any
        ]

    def _slider(self, label: str, lo: float, hi: float, step: float, value: float) -> Any:
        return self.gui.add_slider(label, min=lo, max=hi, step=step, initial_value=_shown(value, lo, hi))

    def _changed(self, handle: Any, store: Callable[[float], float]) -> None:
        """A slider moved (page or Python): clamp into the state, write back, refresh once."""
        if self.guard.active or not self.alive:
            return
        with self.lock:
            if not self.alive:
                return
            value = float(handle.value)
            clamped = store(value)
            if clamped != value:
                self._write(handle, clamped)
        self.on_change()

    def _write(self, handle: Any, value: float) -> None:
        with self.guard.writing():
            handle.value = value

    def _range(self, handle: Any, lo: float, hi: float, value: float) -> None:
        """Set a slider's range and value: widen, set, narrow, so a value is never outside it."""
        value = _shown(value, lo, hi)
        with self.guard.writing():
            if (handle.min, handle.max, handle.value) != (lo, hi, value):
                handle.min, handle.max = -_WIDE, _WIDE
                handle.value = value
                handle.min, handle.max = lo, hi

    def remove(self) -> None:
        with self.lock:
            self.alive = False
            for handle in reversed(self.handles):
                handle.remove()
            self.handles = []


class FolderControls(_Controls):
    """A collapsed folder per joint with its sliders."""

    def __init__(self, server: Any, state: PoseState, lock: threading.RLock, on_change: Callable[[], None]):
        super().__init__(server, state, lock, on_change)
        gui = self.gui
        self.sliders: dict[int, dict[str, Any]] = {}
        span = state.span
        root = gui.add_folder("Joints", expand_by_default=True)
        self.handles.append(root)
        with root:
            for i in self.posable():
                joint = state.rig.joints[i]
                with gui.add_folder(joint.name, expand_by_default=False):
                    own: dict[str, Any] = {}
                    for a, axis in enumerate(AXES):
                        lim = state.limits(i, a)
                        if lim is not None:
                            own[axis] = self._slider(
                                axis, lim[0], lim[1], ROTATION_STEP, state.rotations[i, a]
                            )
                            own[axis].on_update(self._rotation_callback(i, a))
                    for a, axis in enumerate(SLIDES):
                        lim = state.slide_limits(i, a)
                        if lim is not None:
                            own[axis] = self._slider(
                                axis, lim[0], lim[1], slide_step(lim), state.slides[i, a]
                            )
                            own[axis].on_update(self._slide_callback(i, a))
                    if joint.parent < 0:
                        for a, label in enumerate(TRANSLATE):
                            own[label] = self._slider(
                                label, -span, span, translate_step(span), state.translate[a]
                            )
                            own[label].on_update(self._translate_callback(a))
                    self.sliders[i] = own

    def _rotation_callback(self, joint: int, axis: int) -> Callable[[Any], None]:
        return lambda event: self._changed(event.target, lambda v: self.state.set_rotation(joint, axis, v))

    def _slide_callback(self, joint: int, axis: int) -> Callable[[Any], None]:
        return lambda event: self._changed(event.target, lambda v: self.state.set_slide(joint, axis, v))

    def _translate_callback(self, axis: int) -> Callable[[Any], None]:
        return lambda event: self._changed(event.target, lambda v: self.state.set_translate(axis, v))

    def sliders_of(self, joint: int) -> dict[str, Any]:
        """The sliders of one joint by label ("x", "translate y", ...)."""
        return dict(self.sliders.get(joint, {}))

    def sync(self) -> None:
        """Sliders follow the state (after a pose is chosen), on their joint's current limits."""
        with self.lock, self.server.atomic():
            span = self.state.span
            for i, own in self.sliders.items():
                for label, handle in own.items():
                    step = handle.step
                    if label in TRANSLATE:
                        lo, hi = -span, span
                        step = translate_step(span)
                    elif label in SLIDES:
                        lo, hi = self.state.slide_limits(i, SLIDES.index(label))  # type: ignore[misc]
                        step = slide_step((lo, hi))
                    else:
                        lo, hi = self.state.limits(i, AXES.index(label))  # type: ignore[misc]
                    if handle.step != step:
                        handle.step = step
                    self._range(handle, lo, hi, self._state_value(i, label))

    def _state_value(self, joint: int, label: str) -> float:
        if label in TRANSLATE:
            return float(self.state.translate[TRANSLATE.index(label)])
        if label in SLIDES:
            return float(self.state.slides[joint, SLIDES.index(label)])
        return float(self.state.rotations[joint, AXES.index(label)])


class SelectorControls(_Controls):
    """A "Joint" dropdown and one slider per axis, re-ranged to the chosen joint."""

    def __init__(self, server: Any, state: PoseState, lock: threading.RLock, on_change: Callable[[], None]):
        super().__init__(server, state, lock, on_change)
        gui = self.gui
        self.joints = self.posable()
        names = [state.rig.joints[i].name for i in self.joints]
        self.current = self.joints[0]
        self.dropdown = gui.add_dropdown("Joint", names, initial_value=names[0])
        self.handles.append(self.dropdown)
        self.rotation = [self._slider(axis, -180.0, 180.0, ROTATION_STEP, 0.0) for axis in AXES]
        span = state.span
        self.translation = [
            self._slider(label, -span, span, translate_step(span), 0.0) for label in TRANSLATE
        ]
        self.sliding = [self._slider(axis, -1.0, 1.0, 1e-3, 0.0) for axis in SLIDES]
        self.handles += [*self.rotation, *self.translation, *self.sliding]
        for a, handle in enumerate(self.rotation):
            handle.on_update(lambda event, a=a: self._changed(event.target, self._rotation_store(a)))
        for a, handle in enumerate(self.sliding):
            handle.on_update(
                lambda event, a=a: self._changed(
                    event.target, lambda v: self.state.set_slide(self.current, a, v)
                )
            )
        for a, handle in enumerate(self.translation):
            handle.on_update(lambda event, a=a: self._changed(event.target, self._translate_store(a)))
        self.dropdown.on_update(lambda _event: self._chosen())
        self.sync()

    def _rotation_store(self, axis: int) -> Callable[[float], float]:
        return lambda v: self.state.set_rotation(self.current, axis, v)

    def _translate_store(self, axis: int) -> Callable[[float], float]:
        return lambda v: self.state.set_translate(axis, v)

    def _chosen(self) -> None:
        if self.guard.active or not self.alive:
            return
        with self.lock:
            names = [self.state.rig.joints[i].name for i in self.joints]
            self.current = self.joints[names.index(self.dropdown.value)]
            self.sync()

    def select(self, joint: int) -> None:
        """Choose a joint as the page's dropdown does."""
        self.dropdown.value = self.state.rig.joints[joint].name

    def sliders_of(self, joint: int) -> dict[str, Any]:
        """Selects the joint, then its visible sliders by label."""
        self.select(joint)
        shown = {axis: h for axis, h in zip(AXES, self.rotation, strict=True) if h.visible}
        shown.update({label: h for label, h in zip(TRANSLATE, self.translation, strict=True) if h.visible})
        shown.update({axis: h for axis, h in zip(SLIDES, self.sliding, strict=True) if h.visible})
        return shown

    def sync(self) -> None:
        """Re-range the sliders to the current joint and show its values: widen, set, narrow, so a
        value is never outside its slider's range."""
        with self.lock, self.server.atomic():
            i = self.current
            for a, handle in enumerate(self.rotation):
                lim = self.state.limits(i, a)
                handle.visible = lim is not None
                if lim is not None:
                    self._range(handle, lim[0], lim[1], float(self.state.rotations[i, a]))
            for a, handle in enumerate(self.sliding):
                lim = self.state.slide_limits(i, a)
                handle.visible = lim is not None
                if lim is not None:
                    handle.step = slide_step(lim)
                    self._range(handle, lim[0], lim[1], float(self.state.slides[i, a]))
            root = self.state.rig.joints[i].parent < 0
            for a, handle in enumerate(self.translation):
                handle.visible = root
                if root:
                    self._range(handle, -self.state.span, self.state.span, float(self.state.translate[a]))


def _shown(value: float, lo: float, hi: float) -> float:
    """What a slider can show of a value: the rest pose's 0 may lie outside a limit like [5, 10]."""
    return float(min(max(value, lo), hi))


def _layout(state: PoseState) -> tuple:
    """The sliders a state needs, not their ranges: per joint its name, root or not, and which
    rotation and sliding axes are free."""
    return tuple(
        (
            j.name,
            j.parent < 0,
            tuple(lim is not None for lim in j.limits),
            tuple(lim is not None for lim in j.slides),
        )
        for j in state.rig.joints
    )


def make_controls(
    server: Any, state: PoseState, lock: threading.RLock, on_change: Callable[[], None], layout: str = "auto"
) -> FolderControls | SelectorControls:
    """Folders for up to FOLDER_JOINTS_MAX joints, else the selector (layout "folders",
    "selector" or "auto")."""
    if layout == "auto":
        layout = "folders" if len(state.rig.joints) <= FOLDER_JOINTS_MAX else "selector"
    cls = FolderControls if layout == "folders" else SelectorControls
    return cls(server, state, lock, on_change)
