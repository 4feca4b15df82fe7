# SPDX-License-Identifier: Apache-2.0
"""Exceptions of the tachy client.

Match on ``code`` (the stable snake_case string of PROTOCOL.md §7.2) or on
``number`` (the JSON-RPC error number), never on the message text, whose
wording may change.
"""
from __future__ import annotations

from typing import Any, Dict, Optional


class TachyError(Exception):
    """Base of every error this package raises."""


class TransportError(TachyError, ConnectionError):
    """The connection could not be opened, broke, or an answer did not arrive in time."""


class RpcError(TachyError):
    """The daemon answered a request with a JSON-RPC error object.

    ``number`` is ``error.code`` (e.g. -32602), ``code`` is ``error.data.code``
    (e.g. ``"invalid_params"``) and ``data`` the whole ``error.data`` object,
    which holds the case's details (``errors`` of invalid_params, ``state`` of
    busy, ``advice`` where the daemon gives one, PROTOCOL.md §7.1).
    """

    def __init__(self, method: str, number: int, message: str, data: Optional[Dict[str, Any]] = None) -> None:
        self.method = method
        self.number = number
        self.message = message
        self.data: Dict[str, Any] = dict(data or {})
        self.code: str = str(self.data.get("code", ""))
        super().__init__(self._text())

    @property
    def advice(self) -> Optional[str]:
        """What the user can do, when the daemon says so."""
        advice = self.data.get("advice")
        return advice if isinstance(advice, str) else None

    def _text(self) -> str:
        text = f"{self.method}: {self.message}"
        if self.code:
            text += f" [{self.code}]"
        if self.advice:
            text += f" (advice: {self.advice})"
        return text


class JobError(TachyError):
    """A job ended ``failed`` or ``cancelled``.

    ``code`` is the job's ``error.code`` (a stable string such as
    ``"motor_error"``, ``"not_a_corner"`` or ``"cancelled"``; job errors carry
    no number), ``data`` its ``error_data`` (``integrity``, ``failed``,
    ``advice`` … where the job gives them) and ``result`` the whole partial
    result, points measured before the end included.
    """

    def __init__(self, job_id: int, kind: str, state: str, code: str, message: str,
                 data: Optional[Dict[str, Any]], result: Dict[str, Any]) -> None:
        self.job_id = job_id
        self.kind = kind
        self.state = state
        self.code = code
        self.message = message
        self.data: Dict[str, Any] = dict(data or {})
        self.result = result
        text = f"job {job_id} ({kind}) {state}: {message} [{code}]"
        advice = self.data.get("advice")
        if isinstance(advice, str):
            text += f" (advice: {advice})"
        super().__init__(text)
