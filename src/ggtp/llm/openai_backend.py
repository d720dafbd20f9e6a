"""``openai:MODEL``: any OpenAI-compatible chat-completions server through the official SDK.

``OPENAI_BASE_URL`` and ``OPENAI_API_KEY`` come from the environment, so the same code
reaches OpenAI, vLLM, Ollama, LM Studio and llama.cpp's server. Structured output is
requested as a JSON Schema (``response_format={"type": "json_schema", ...}``); a server
that rejects that gets JSON mode, and one that rejects JSON mode gets plain text with the
schema in the prompt. Validation happens in :class:`~ggtp.llm.base.BaseClient` either way.
The SDK's own retries are off: :class:`~ggtp.llm.base.RetryPolicy` is the one that runs.
"""

from __future__ import annotations

import os
import threading
from typing import Any

import openai

from ggtp.llm.base import BaseClient, Message, RawReply, RetryPolicy, schema_instruction
from ggtp.llm.errors import LLMConfigError, LLMError, TransientError

MODES = ("json_schema", "json_object", "text")
"""Structured-output modes, most to least strict; a client steps down on a 400/422."""

OPENAI_URL = "https://api.openai.com/v1"


class OpenAIClient(BaseClient):
    """Chat completions over HTTP; temperature 0 and a fixed seed for repeatable answers."""

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout: float = 60.0,
        retry: RetryPolicy | None = None,
        temperature: float | None = 0.0,
        seed: int | None = 0,
        max_tokens: int | None = None,
        max_string: int | None = None,
        max_items: int | None = None,
        concurrency: int | None = None,
    ) -> None:
        if not model:
            raise LLMConfigError("openai:MODEL needs a model name, e.g. openai:gpt-4o-mini")
        super().__init__(model, retry)
        self.base_url = (base_url or os.environ.get("OPENAI_BASE_URL") or OPENAI_URL).rstrip("/")
        key = api_key or os.environ.get("OPENAI_API_KEY")
        if not key:
            if self.base_url == OPENAI_URL:
                raise LLMConfigError(
                    "openai: OPENAI_API_KEY is not set (for a local server such as vLLM or "
                    "Ollama set OPENAI_BASE_URL, e.g. http://localhost:11434/v1)"
                )
            key = "not-needed"  # local servers accept any key
        self.timeout = timeout
        self.temperature = temperature
        self.seed = seed
        self.max_tokens = max_tokens
        self.max_string = max_string
        self.max_items = max_items
        self.mode = MODES[0]
        self.concurrency = concurrency
        self._slots = threading.BoundedSemaphore(concurrency) if concurrency else None
        self._client = openai.OpenAI(
            api_key=key, base_url=self.base_url, timeout=timeout, max_retries=0
        )

    def _describe(self) -> str:
        return f"openai:{self.model} at {self.base_url}"

    def sampling(self) -> dict[str, Any]:
        """What besides the model and messages decides an answer (the call cache's key)."""
        return {
            "backend": "openai",
            "temperature": self.temperature,
            "seed": self.seed,
            "max_tokens": self.max_tokens,
            "max_string": self.max_string,
            "max_items": self.max_items,
        }

    def _generate(self, messages: list[Message], schema: dict[str, Any] | None) -> RawReply:
        """One request; with ``concurrency``, at most that many of this process's threads
        wait on the server at once (the rest queue here, not in the server's 429s)."""
        if self._slots is None:
            return self._generate_now(messages, schema)
        with self._slots:
            return self._generate_now(messages, schema)

    def _request(self, messages: list[Message], schema: dict[str, Any] | None) -> dict[str, Any]:
        kwargs: dict[str, Any] = {"model": self.model}
        if self.temperature is not None:
            kwargs["temperature"] = self.temperature
        if self.seed is not None:
            kwargs["seed"] = self.seed
        if self.max_tokens is not None:
            kwargs["max_tokens"] = self.max_tokens
        if schema is not None and (self.max_string or self.max_items):
            # Bounds for a grammar-constrained server (llama.cpp): the object then closes
            # within max_tokens. Answers are still validated against the caller's schema.
            from ggtp.llm.llamacpp_backend import bounded

            schema = bounded(schema, self.max_string or 10**6, self.max_items or 10**6)
        if schema is not None and self.mode != "json_schema":
            messages = [*messages, {"role": "user", "content": schema_instruction(schema)}]
        if schema is not None and self.mode == "json_schema":
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "answer", "schema": schema, "strict": True},
            }
        elif schema is not None and self.mode == "json_object":
            # "schema" is llama.cpp's extension of JSON mode (its server compiles it to a
            # grammar); other servers ignore it.
            kwargs["response_format"] = {"type": "json_object", "schema": schema}
        kwargs["messages"] = messages
        return kwargs

    def _generate_now(self, messages: list[Message], schema: dict[str, Any] | None) -> RawReply:
        while True:
            try:
                response = self._client.chat.completions.create(**self._request(messages, schema))
                break
            except (openai.BadRequestError, openai.UnprocessableEntityError) as exc:
                # Some models (reasoning models) refuse a fixed temperature or a seed:
                # drop the parameter the server names and ask again.
                if exc.param in ("temperature", "seed") and getattr(self, exc.param) is not None:
                    setattr(self, exc.param, None)
                    continue
                if schema is None or self.mode == MODES[-1]:
                    raise LLMError(
                        f"{self._describe()}: request rejected: {_reason(exc)}"
                    ) from None
                # The server does not take this response_format: step down and try again.
                self.mode = MODES[MODES.index(self.mode) + 1]
            except openai.InternalServerError as exc:
                # llama-cpp-python's server answers 500 to a response_format it does not
                # take (its validation error names the field): step down, as for a 400.
                if schema is not None and self.mode != MODES[-1] and _names_format(exc):
                    self.mode = MODES[MODES.index(self.mode) + 1]
                    continue
                raise TransientError(
                    f"HTTP {exc.status_code}: {_reason(exc)}", _retry_after(exc)
                ) from None
            except openai.APITimeoutError:
                raise TransientError(f"no answer within {self.timeout:g} s") from None
            except openai.APIConnectionError as exc:
                cause = exc.__cause__
                raise TransientError(f"cannot connect ({cause or exc})") from None
            except openai.AuthenticationError as exc:
                raise LLMConfigError(
                    f"{self._describe()}: the API key was refused (401): {_reason(exc)}"
                ) from None
            except openai.PermissionDeniedError as exc:
                raise LLMConfigError(
                    f"{self._describe()}: access denied (403): {_reason(exc)}"
                ) from None
            except openai.NotFoundError as exc:
                raise LLMConfigError(
                    f"{self._describe()}: not found (404; wrong model name or base URL?): "
                    f"{_reason(exc)}"
                ) from None
            except openai.APIStatusError as exc:
                if exc.status_code == 429 or exc.status_code >= 500 or exc.status_code == 408:
                    raise TransientError(
                        f"HTTP {exc.status_code}: {_reason(exc)}", _retry_after(exc)
                    ) from None
                raise LLMError(
                    f"{self._describe()}: HTTP {exc.status_code}: {_reason(exc)}"
                ) from None
            except ValueError as exc:  # the body was not JSON at all
                raise LLMError(
                    f"{self._describe()}: the answer is not an OpenAI chat completion "
                    f"(body is not JSON: {exc})"
                ) from None
            except openai.OpenAIError as exc:
                raise LLMError(f"{self._describe()}: {exc}") from None
        choices = getattr(response, "choices", None)
        if not choices or getattr(choices[0], "message", None) is None:
            raise LLMError(
                f"{self._describe()}: the answer is not an OpenAI chat completion (no choices)"
            )
        usage = getattr(response, "usage", None)
        return RawReply(
            # A refusal has no content; its text goes to the re-ask and the error message.
            text=choices[0].message.content or getattr(choices[0].message, "refusal", None) or "",
            prompt_tokens=getattr(usage, "prompt_tokens", None),
            completion_tokens=getattr(usage, "completion_tokens", None),
        )


def _reason(exc: openai.APIError) -> str:
    """The server's own message when it sent one, else the SDK's, on one line."""
    body = exc.body
    if isinstance(body, dict):
        err = body.get("error", body)
        msg = err.get("message") if isinstance(err, dict) else err
        if msg:
            return " ".join(str(msg).split())[:300]
    return " ".join(str(exc.message).split())[:300]


def _names_format(exc: openai.APIStatusError) -> bool:
    """A server error that is really a rejected ``response_format`` (a validation error)."""
    text = f"{exc.body} {exc.message}"
    return "response_format" in text and ("literal_error" in text or "json_schema" in text)


def _retry_after(exc: openai.APIStatusError) -> float | None:
    value = exc.response.headers.get("retry-after")
    try:
        return float(value) if value is not None else None
    except ValueError:
        return None
