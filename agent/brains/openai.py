"""The ``openai`` brain: any OpenAI-compatible chat server (vLLM, Ollama, llama.cpp, ...).

It talks to ``{base_url}/chat/completions`` through langchain-openai's ``ChatOpenAI``;
the wrist image goes along as an ``image_url`` part when the model takes images. Nothing
is downloaded: serve a model yourself, e.g.
``vllm serve Qwen/Qwen3-VL-4B-Instruct --port 8000``, and point the brain at it.

Configuration (arguments first, then the environment, then the default):

- ``base_url``: ``UNIMANIP_OPENAI_BASE_URL``, ``OPENAI_BASE_URL``, ``http://127.0.0.1:8000/v1``
- ``model``: ``UNIMANIP_OPENAI_MODEL``, ``Qwen/Qwen3-VL-4B-Instruct``
- ``api_key``: ``OPENAI_API_KEY``, ``"EMPTY"`` (local servers ignore it)
"""

from __future__ import annotations

import logging
import os
import re
from typing import Any, Optional

from langchain_core.messages import BaseMessage

from unimanip.agent.brains.base import BrainError
from unimanip.agent.brains.chat import ChatBrain

log = logging.getLogger(__name__)

DEFAULT_BASE_URL = "http://127.0.0.1:8000/v1"
DEFAULT_MODEL = "Qwen/Qwen3-VL-4B-Instruct"

_VISION_NAMES = re.compile(
    r"(^|[^a-z])(vlm?([^a-z]|$)|vision|llava|pixtral|gpt-4o|gpt-4\.1|gpt-5|gemma-?3|omni|"
    r"minicpm-v|internvl|molmo|smolvlm|idefics|llama-?4)", re.IGNORECASE)


def looks_like_vision_model(model: str) -> bool:
    """Whether a model name suggests it takes images (``Qwen3-VL``, ``llava``, ``gpt-4o``)."""
    return bool(_VISION_NAMES.search(model))


class OpenAIBrain(ChatBrain):
    """Plans, verifies and reflects with a model behind an OpenAI-compatible endpoint.

    ``vision`` None guesses from the model name (:func:`looks_like_vision_model`).
    ``timeout_s`` bounds one request; a server that refuses the connection fails at once.
    """

    name = "openai"

    def __init__(self, base_url: Optional[str] = None, model: Optional[str] = None,
                 api_key: Optional[str] = None, temperature: float = 0.0,
                 timeout_s: float = 60.0, vision: Optional[bool] = None,
                 max_tokens: int = 1024) -> None:
        self.base_url = (base_url or os.environ.get("UNIMANIP_OPENAI_BASE_URL")
                         or os.environ.get("OPENAI_BASE_URL") or DEFAULT_BASE_URL).rstrip("/")
        self.model = model or os.environ.get("UNIMANIP_OPENAI_MODEL") or DEFAULT_MODEL
        self.temperature = float(temperature)
        self.timeout_s = float(timeout_s)
        self.max_tokens = int(max_tokens)
        self.vision = looks_like_vision_model(self.model) if vision is None else bool(vision)
        if self.timeout_s <= 0 or self.max_tokens <= 0:
            raise BrainError("the openai brain needs timeout_s > 0 and max_tokens > 0, got "
                             f"{timeout_s} and {max_tokens}")
        try:
            from langchain_openai import ChatOpenAI
        except ImportError as e:
            raise BrainError(f"the openai brain needs langchain-openai ({e}): "
                             "pip install 'unimanip[openai]'") from None
        self._chat = ChatOpenAI(
            model=self.model,
            base_url=self.base_url,
            api_key=api_key or os.environ.get("OPENAI_API_KEY") or "EMPTY",
            temperature=self.temperature,
            max_tokens=self.max_tokens,
            timeout=self.timeout_s,
            max_retries=1,
            use_responses_api=False,
        )
        log.debug("openai brain: model %s at %s (vision %s)", self.model, self.base_url,
                  self.vision)

    def __repr__(self) -> str:
        return f"OpenAIBrain(model={self.model!r}, base_url={self.base_url!r})"

    def _complete(self, messages: list[BaseMessage]) -> str:
        try:
            answer = self._chat.invoke(messages)
        except Exception as e:  # translated below, never re-raised raw
            raise self._translate(e) from e
        return _text(answer.content)

    def _translate(self, e: Exception) -> BrainError:
        """A :class:`BrainError` that says what went wrong with the server and what to do."""
        import openai

        where = f"at {self.base_url}"
        if isinstance(e, openai.APITimeoutError):
            return BrainError(f"the OpenAI-compatible server {where} did not answer within "
                              f"{self.timeout_s:g} s: check that it is up and not overloaded, "
                              "or raise the timeout")
        if isinstance(e, openai.APIConnectionError):
            return BrainError(f"no OpenAI-compatible server answered {where}: start "
                              "vLLM/Ollama (e.g. 'vllm serve Qwen/Qwen3-VL-4B-Instruct "
                              "--port 8000') or pass --brain-url")
        if isinstance(e, openai.AuthenticationError):
            return BrainError(f"the server {where} refused the API key: set OPENAI_API_KEY")
        if isinstance(e, openai.NotFoundError):
            return BrainError(f"the server {where} has no model {self.model!r} (or no "
                              "/chat/completions route): pass --brain-model with a model it "
                              "serves, and a base URL ending in /v1")
        if isinstance(e, openai.BadRequestError):
            hint = (" (if the model does not take images, turn vision off)"
                    if self.vision else "")
            return BrainError(f"the server {where} refused the request{hint}: "
                              f"{_short(e)}")
        if isinstance(e, openai.APIStatusError):
            return BrainError(f"the server {where} answered HTTP {e.status_code}: {_short(e)}")
        return BrainError(f"the openai brain failed talking to {where}: "
                          f"{type(e).__name__}: {_short(e)}")


def _short(e: Exception, limit: int = 300) -> str:
    s = " ".join(str(e).split())
    return s if len(s) <= limit else s[:limit - 3] + "..."


def _text(content: Any) -> str:
    """The text of a chat answer's content (a string, or a list of content parts)."""
    if isinstance(content, str):
        return content
    if isinstance(content, list):
        parts = []
        for p in content:
            if isinstance(p, str):
                parts.append(p)
            elif isinstance(p, dict) and isinstance(p.get("text"), str):
                parts.append(p["text"])
        return "".join(parts)
    return "" if content is None else str(content)
