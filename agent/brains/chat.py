"""The shared base of the chat-model brains (``openai``, ``hf``).

:class:`ChatBrain` turns a typed request into chat messages with the prompt templates of
:mod:`unimanip.prompts` (the command, the SOSG summary, the tools' JSON schemas, the
retrieved experience, the trace, the measured evidence, the refused-answer feedback and,
for a vision model, the wrist image as a PNG data URL), asks the model through
:meth:`ChatBrain._complete`, pulls the JSON object out of its answer and validates it
into a :class:`~unimanip.agent.ops.Plan`, :class:`~unimanip.agent.ops.Verdict` or
:class:`~unimanip.agent.ops.Reflection`. An answer that does not validate raises
:class:`~unimanip.agent.brains.base.BrainOutputError` with the raw text (the agent asks
again with the message as feedback); anything else that goes wrong is a
:class:`~unimanip.agent.brains.base.BrainError`, never a raw library exception.
"""

from __future__ import annotations

import base64
import dataclasses
import io
import json
import logging
import re
import time
from abc import ABC, abstractmethod
from enum import Enum
from typing import Any, Callable, Optional, Sequence, TypeVar

import numpy as np
from langchain_core.messages import BaseMessage, HumanMessage, SystemMessage
from pydantic import BaseModel, ValidationError

from unimanip.agent.brains.base import (BrainError, BrainOutputError, PlanRequest,
                                        ReflectRequest, ToolSpec, VerifyRequest)
from unimanip.agent.ops import Plan, Reflection, Verdict
from unimanip.prompts import PromptError, render_messages

log = logging.getLogger(__name__)
M = TypeVar("M", bound=BaseModel)

IMAGE_NOTE = "The attached image is the wrist camera's latest view of the scene."
MAX_TRACE_ENTRIES = 12
"""Reflection sees at most this many of the latest trace entries."""
MAX_ENTRY_CHARS = 600
"""Each trace entry is cut to this many characters of JSON."""
MAX_JSON_STARTS = 64
"""At most this many ``{`` of an answer are tried as the start of its JSON object."""

_KIND = {Plan: "plan", Verdict: "verdict", Reflection: "reflection"}
_THINK = re.compile(r"<think>.*?(</think>|$)", re.DOTALL)
_FENCE = re.compile(r"```[ \t]*(?:json|JSON)?[ \t]*\n?(.*?)```", re.DOTALL)


# ----------------------------------------------------------------------------- helpers

def _plain(obj: Any) -> Any:
    """A JSON-serialisable stand-in for values found in requests and traces."""
    if isinstance(obj, BaseModel):
        return obj.model_dump(mode="json", exclude_defaults=True)
    if isinstance(obj, np.ndarray):
        return np.round(obj, 4).tolist() if obj.dtype.kind == "f" else obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Enum):
        return obj.value
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    return str(obj)


def to_json(obj: Any) -> str:
    """Compact one-line JSON of ``obj`` (numpy arrays, enums and pydantic models allowed)."""
    return json.dumps(obj, default=_plain, ensure_ascii=False)


def tools_json(tools: Sequence[ToolSpec]) -> str:
    """The tools' specs as a JSON list, one tool a line."""
    if not tools:
        return "[]"
    return "[\n" + ",\n".join(to_json(t.to_dict()) for t in tools) + "\n]"


def bullet_lines(lines: Sequence[str]) -> str:
    return "\n".join(f"- {line.strip()}" for line in lines if str(line).strip())


def trace_lines(trace: Sequence[dict[str, Any]], limit: int = MAX_TRACE_ENTRIES,
                max_chars: int = MAX_ENTRY_CHARS) -> str:
    """The latest ``limit`` trace entries, one JSON line each, cut to ``max_chars``."""
    if not trace:
        return "(empty)"
    shown = list(trace)[-limit:]
    lines = [] if len(trace) <= limit else [f"(... {len(trace) - limit} earlier entries)"]
    for entry in shown:
        s = to_json(entry)
        lines.append(s if len(s) <= max_chars else s[:max_chars - 3] + "...")
    return "\n".join(lines)


def png_data_url(image: np.ndarray) -> str:
    """A ``data:image/png;base64,...`` URL of an (H, W, 3) uint8 image (grey, RGBA and
    float images in [0, 1] are accepted too)."""
    from PIL import Image

    a = np.asarray(image)
    if a.dtype.kind == "f":
        a = np.clip(a * 255.0 if a.size and a.max() <= 1.0 else a, 0, 255).astype(np.uint8)
    elif a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    if not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] in (3, 4))) or min(a.shape[:2]) == 0:
        raise BrainError(f"the request's image has shape {a.shape}; a brain takes an "
                         "(H, W, 3) uint8 RGB image")
    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def decode_data_url(url: str):
    """The PIL image of a base64 data URL (the inverse of :func:`png_data_url`)."""
    from PIL import Image

    try:
        head, data = url.split(",", 1)
        if not head.startswith("data:") or ";base64" not in head:
            raise ValueError("not a base64 data URL")
        return Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")
    except Exception as e:  # any decoding problem is the same error
        raise BrainError(f"cannot decode the prompt's image ({e}); pass an (H, W, 3) "
                         "uint8 image") from e


def _balanced_end(text: str, start: int) -> int:
    """Index of the ``}`` closing the ``{`` at ``start`` (strings respected), or -1."""
    depth, in_str, esc = 0, False, False
    for i in range(start, len(text)):
        c = text[i]
        if in_str:
            if esc:
                esc = False
            elif c == "\\":
                esc = True
            elif c == '"':
                in_str = False
        elif c == '"':
            in_str = True
        elif c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                return i
    return -1


def extract_json(text: str) -> dict[str, Any]:
    """The JSON object of a model's answer: a ```json fence, else the first balanced
    ``{...}`` that parses. Raises :class:`BrainOutputError` saying what was wrong."""
    body = _THINK.sub("", text or "")
    error: Optional[str] = None
    for m in _FENCE.finditer(body):
        try:
            obj = json.loads(m.group(1))
        except json.JSONDecodeError as e:
            error = error or f"the JSON in the ```json block does not parse ({e})"
            continue
        if isinstance(obj, dict):
            return obj
        error = error or f"the ```json block holds a {type(obj).__name__}, not an object"
    unclosed = False
    starts = [i for i, c in enumerate(body) if c == "{"][:MAX_JSON_STARTS]
    for start in starts:
        end = _balanced_end(body, start)
        if end < 0:
            unclosed = True
            continue
        try:
            obj = json.loads(body[start:end + 1])
        except json.JSONDecodeError as e:
            error = error or f"the answer's JSON does not parse ({e})"
            continue
        if isinstance(obj, dict):
            return obj
    if error:
        raise BrainOutputError(error + "; answer with one valid JSON object", raw=text)
    if unclosed:
        raise BrainOutputError("the answer's JSON object is not closed (was the answer cut "
                               "off?); answer with one complete, shorter JSON object",
                               raw=text)
    raise BrainOutputError("the answer contains no JSON object; answer with one JSON "
                           "object of the shape shown, and nothing else", raw=text)


def summarise_validation_error(e: ValidationError, limit: int = 4) -> str:
    """A few lines of a pydantic error: where, what, and the offending value."""
    parts = []
    for err in e.errors()[:limit]:
        loc = ".".join(str(x) for x in err.get("loc", ())) or "top level"
        msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        got = err.get("input")
        if err.get("type") not in ("missing", "value_error") and \
                isinstance(got, (str, int, float, bool)) and len(repr(got)) <= 60:
            msg += f" (got {got!r})"
        parts.append(f"{loc}: {msg}")
    more = e.error_count() - limit
    if more > 0:
        parts.append(f"and {more} more error(s)")
    return "; ".join(parts)


def parse_answer(text: str, model: type[M]) -> M:
    """Validate a model's raw answer into ``model`` or raise :class:`BrainOutputError`."""
    data = extract_json(text)
    kind = _KIND.get(model, model.__name__)
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise BrainOutputError(f"the answer is not a valid {kind}: "
                               f"{summarise_validation_error(e)}", raw=text) from None
    except (ValueError, TypeError) as e:
        raise BrainOutputError(f"the answer is not a valid {kind}: {e}", raw=text) from None


# ----------------------------------------------------------------------------- the brain

class ChatBrain(ABC):
    """A brain backed by a chat model; subclasses implement :meth:`_complete`.

    ``vision`` says whether the model is shown the request's image.
    """

    name: str = "chat"
    vision: bool = False

    # -- what a subclass provides ------------------------------------------------------
    @abstractmethod
    def _complete(self, messages: list[BaseMessage]) -> str:
        """The model's raw text answer to ``messages``. Raise :class:`BrainError` for a
        model that cannot answer (server down, weights missing)."""

    # -- the Brain protocol ------------------------------------------------------------
    def plan(self, request: PlanRequest) -> Plan:
        return self._answer("plan", lambda: self.plan_values(request), request.image, Plan)

    def verify(self, request: VerifyRequest) -> Verdict:
        return self._answer("verify", lambda: self.verify_values(request), request.image,
                            Verdict)

    def reflect(self, request: ReflectRequest) -> Reflection:
        return self._answer("reflect", lambda: self.reflect_values(request), request.image,
                            Reflection)

    # -- what each template is filled with ---------------------------------------------
    def plan_values(self, request: PlanRequest) -> dict[str, str]:
        return {
            "command": request.command,
            "sosg": request.sosg.summary_text(),
            "tools": tools_json(request.tools),
            "experience": bullet_lines(request.experience),
            "image_note": self._image_note(request.image),
            "feedback": (request.feedback or "").strip(),
        }

    def verify_values(self, request: VerifyRequest) -> dict[str, str]:
        return {
            "command": request.command,
            "op": to_json(request.op),
            "expect": bullet_lines([e.text() for e in request.op.expect]) or "(none given)",
            "evidence": to_json(request.evidence.model_dump(mode="json")),
            "sosg": request.sosg.summary_text(),
            "image_note": self._image_note(request.image),
            "feedback": (request.feedback or "").strip(),
        }

    def reflect_values(self, request: ReflectRequest) -> dict[str, str]:
        return {
            "command": request.command,
            "op": to_json(request.op),
            "verdict": to_json(request.verdict.model_dump(mode="json")),
            "tool_output": to_json(request.tool_output) if request.tool_output else "(none)",
            "attempts": str(request.attempts),
            "trace": trace_lines(request.trace),
            "sosg": request.sosg.summary_text(),
            "tools": tools_json(request.tools),
            "experience": bullet_lines(request.experience),
            "image_note": self._image_note(request.image),
            "feedback": (request.feedback or "").strip(),
        }

    # -- the machinery -----------------------------------------------------------------
    def _image_note(self, image: Optional[np.ndarray]) -> str:
        return IMAGE_NOTE if self.vision and image is not None else ""

    def build_messages(self, step: str, values: dict[str, Any],
                       image: Optional[np.ndarray] = None) -> list[BaseMessage]:
        """System and user messages of ``step`` (``"plan"``, ``"verify"``, ``"reflect"``);
        with ``vision`` and an image, the user message carries it as an image_url part."""
        try:
            system, user = render_messages(step, values)
        except PromptError as e:
            raise BrainError(f"{self.name} brain: {e}") from None
        if self.vision and image is not None:
            content: Any = [{"type": "image_url", "image_url": {"url": png_data_url(image)}},
                            {"type": "text", "text": user}]
        else:
            content = user
        return [SystemMessage(content=system), HumanMessage(content=content)]

    def _answer(self, step: str, values: Callable[[], dict[str, Any]],
                image: Optional[np.ndarray], model: type[M]) -> M:
        """Render, ask, parse. Only :class:`BrainError` (or its BrainOutputError) leaves."""
        try:
            messages = self.build_messages(step, values(), image)
            t0 = time.perf_counter()
            raw = self._complete(messages)
            dt = time.perf_counter() - t0
        except BrainError:
            raise
        except Exception as e:  # no library exception leaves a brain
            raise BrainError(f"{self.name} brain failed on the {step} request: "
                             f"{type(e).__name__}: {e}") from e
        raw = raw if isinstance(raw, str) else str(raw)
        log.info("%s brain: %s answered in %.2f s (%d chars)", self.name, step, dt, len(raw))
        log.debug("%s brain: raw %s answer: %s", self.name, step, raw)
        try:
            return parse_answer(raw, model)
        except BrainOutputError as e:
            log.info("%s brain: %s answer refused: %s", self.name, step, e)
            raise
