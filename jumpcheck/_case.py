"""What the engine and its callers outside it (:mod:`jumpcheck.resolution`'s scales) share about a
case: the block describing its discontinuity, and its agent (who applies -P,
docs/reference/spec.md §7)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import JumpcheckError

if TYPE_CHECKING:
    from .bodies import Body
    from .engine import Options

__all__ = ["case_agent", "discontinuity", "first_given"]


def first_given(*values: Any) -> Any:
    """The first of ``values`` that is not None (None if none is)."""
    return next((v for v in values if v is not None), None)


def case_agent(body: type[Body], state: Any, document: Any, options: Options) -> tuple[str, Any]:
    """The case's agent (command line > the file's jump.agent > configuration > the reservoir
    side > mean), and the state with the agent's velocity in it when one is given."""
    block = discontinuity(body, document)
    agent = first_given(options.agent, getattr(block, "agent", None), options.config_agent)
    if isinstance(agent, np.ndarray):
        return "velocity", dataclasses.replace(state, V_agent=agent)
    if agent is not None and agent == body.void(state):
        raise JumpcheckError(
            f"the {agent} side is void (a free or driven end): it has no material to move with; "
            "the end's own material is 'mean'",
            field="agent",
        )
    return agent or body.default_agent(state), state


def discontinuity(body: type[Body], document: Any) -> Any:
    """The document's block that describes the discontinuity (``jump``; a tip's ``tip``)."""
    return getattr(document, body.discontinuity, None)
