"""The control step as CUDA graphs: captured once after a few eager steps, then replayed, so a step costs three
launches (torch before the physics, MuJoCo Warp's own graph, torch after) instead of hundreds of small kernels.

Each part is a callable of the task that updates its buffers in place; a replay rewrites the same tensors. With
`sim.whole_step_graph` it first tries one graph for the whole step; with cameras whose rendering cannot be captured
in torch's graph it renders between graphs. Any failure falls back to eager stepping with one warning.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class StepParts:
    """The task's step, in the pieces a capture needs. `post_until_render` / `post_after_render` are `post` split
    around `render` (cameras only; None without cameras)."""

    pre: Callable[[], None]
    physics: Callable[[], None]
    post: Callable[[], None]
    whole: Callable[[], None]
    render: Callable[[], None] | None = None
    post_until_render: Callable[[], None] | None = None
    post_after_render: Callable[[], None] | None = None


class StepGraphs:
    """Captured step graphs replayed in order; `mode` says how the step runs (benchmarks and `check` print it)."""

    def __init__(self, parts: StepParts, generator: torch.Generator, sim, *, whole_step_graph: bool,
                 capture_render: bool) -> None:
        self.parts = parts
        self.generator = generator
        self.sim = sim  # its `capture_stream` tells MuJoCo Warp about torch's capture (whole-step graph)
        self.whole_step_graph = whole_step_graph
        self.capture_render = capture_render
        self.graphs: list | None = None  # CUDA graphs (and callables) replayed in order by `replay`
        self._warp_capture = None  # keeps Warp's allocations made inside the whole-step capture alive
        self.mode = "eager"

    @property
    def captured(self) -> bool:
        return self.graphs is not None

    def replay(self) -> None:
        for graph in self.graphs:
            graph.replay() if isinstance(graph, torch.cuda.CUDAGraph) else graph()

    def _new_graph(self) -> torch.cuda.CUDAGraph:
        graph = torch.cuda.CUDAGraph()
        # Each replay must draw fresh reset noise from the task's generator, not repeat the captured draw.
        graph.register_generator_state(self.generator)
        return graph

    def capture(self) -> bool:
        """Capture the step as torch CUDA graphs around the Warp physics graph; False when it failed (eager then).

        With `whole_step_graph` it first tries one graph for the whole step, telling Warp about torch's capture
        (`capture_begin(external=True)`, on the very Stream object the physics then launches on: Warp finds the
        capture of its conditional solver loops by that object) so MuJoCo Warp's temporaries become graph
        allocations. It is opt-in: it captures and matches eager stepping on an H100
        (`python -m benchmarks steps variants=whole check_steps=30`); its speed is not measured yet.
        """
        if self.whole_step_graph and self._capture_whole():
            return True
        parts = self.parts
        try:
            pre = self._new_graph()
            with torch.cuda.graph(pre):
                parts.pre()
            render_in_graph = parts.render is None or self.capture_render
            if render_in_graph:
                try:
                    post = self._new_graph()
                    with torch.cuda.graph(post):
                        parts.post()
                    self.graphs = [pre, parts.physics, post]
                    self.mode = "torch graphs around the physics graph" + (
                        " (cameras rendered inside)" if parts.render is not None else "")
                except Exception as error:
                    if parts.render is None:
                        raise
                    warnings.warn(f"capturing the camera rendering in the step's CUDA graph failed ({error}); "
                                  f"rendering between graphs")
                    render_in_graph = False
            if not render_in_graph:
                before, after = self._new_graph(), self._new_graph()
                with torch.cuda.graph(before):
                    parts.post_until_render()
                with torch.cuda.graph(after):
                    parts.post_after_render()
                self.graphs = [pre, parts.physics, before, parts.render, after]
                self.mode = "torch graphs around the physics graph and the camera rendering"
        except Exception as error:
            self.graphs = None
            self.mode = "eager"
            warnings.warn(f"CUDA graph capture of the step failed ({error}); stepping eagerly")
            return False
        return True

    def _capture_whole(self) -> bool:
        import warp as wp

        try:
            whole = self._new_graph()
            with torch.cuda.graph(whole):
                stream = wp.stream_from_torch(torch.cuda.current_stream(self.generator.device))
                wp.capture_begin(stream=stream, external=True)
                self.sim.capture_stream = stream
                try:
                    self.parts.whole()
                finally:
                    self.sim.capture_stream = None
                    self._warp_capture = wp.capture_end(stream=stream)
            self.graphs = [whole]
            self.mode = "whole step"
            return True
        except Exception as error:
            warnings.warn(f"whole-step CUDA graph failed ({error}); capturing around the physics instead")
            return False
