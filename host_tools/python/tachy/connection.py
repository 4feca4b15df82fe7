# SPDX-License-Identifier: Apache-2.0
"""One TCP connection to tachyd: JSON-RPC 2.0, one JSON text per line (PROTOCOL.md §1).

Single-threaded: answers are matched to requests by id (immediate methods may
overtake earlier answers, PROTOCOL.md §2.4), and event notifications that
arrive meanwhile are kept, in order, for whoever asks for events next.
A Connection is not safe to share between threads.
"""
from __future__ import annotations

import collections
import json
import socket
import time
from typing import Any, Callable, Deque, Dict, Optional, Tuple, TypeVar

from .errors import RpcError, TransportError

JsonObject = Dict[str, Any]
Self = TypeVar("Self", bound="Connection")

DEFAULT_ADDRESS = "127.0.0.1:7870"
DEFAULT_TIMEOUT_S = 120.0
# Events kept for a reader that does not ask for them (e.g. measurements
# during a long scan whose progress is being waited for); older ones are
# dropped and counted in Connection.events_discarded.
MAX_PENDING_EVENTS = 100_000


def parse_address(address: str) -> Tuple[str, int]:
    """``HOST:PORT`` (IPv6 as ``[::1]:7870``) into host and port."""
    host, colon, port_text = address.rpartition(":")
    if not colon or not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise ValueError(f"expected HOST:PORT, got {address!r}")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    return host, int(port_text)


def read_token_file(path: str) -> str:
    """The token as tachyd reads it: the first line without trailing CR, space and tab."""
    with open(path, encoding="utf-8") as f:
        return f.readline().rstrip("\n").rstrip("\r \t")


class Event:
    """One event notification: ``topic`` is the method without ``event.``
    (``state``, ``progress``, ``measurements``, ``angles``, ``dropped``)."""

    __slots__ = ("method", "params")

    def __init__(self, method: str, params: JsonObject) -> None:
        self.method = method
        self.params = params

    @property
    def topic(self) -> str:
        return self.method[len("event."):] if self.method.startswith("event.") else self.method

    def __repr__(self) -> str:
        return f"Event({self.method!r}, {self.params!r})"


class Connection:
    """A connection to tachyd; see ``connect``."""

    def __init__(self, address: str = DEFAULT_ADDRESS, *, token: Optional[str] = None,
                 token_file: Optional[str] = None, timeout_s: float = DEFAULT_TIMEOUT_S,
                 connect_timeout_s: float = 5.0) -> None:
        self.address = address
        self.timeout_s = timeout_s
        self._connect_timeout_s = connect_timeout_s
        self._token = read_token_file(token_file) if token_file is not None else token
        self._next_id = 1
        self._events: Deque[Event] = collections.deque()
        self.events_discarded = 0
        self.reconnects = 0
        self._open()

    def _open(self) -> None:
        host, port = parse_address(self.address)
        try:
            self._socket = socket.create_connection((host, port), timeout=self._connect_timeout_s)
        except OSError as error:
            raise TransportError(
                f"cannot connect to {self.address}: {error.strerror or error} "
                "(is tachyd running there? give the address it listens on)") from error
        self._socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._buffer = b""
        self._answers: Dict[Any, JsonObject] = {}
        if self._token is not None:
            try:
                self.call("system.auth", {"token": self._token})
            except BaseException:
                self.close()
                raise

    def _closed_by_daemon(self) -> bool:
        """True when the daemon has closed the connection and nothing is left to read
        (tachyd closes connections idle for 300 s, PROTOCOL.md §2.5)."""
        timeout = self._socket.gettimeout()
        self._socket.setblocking(False)  # a socket with a timeout would wait for data
        try:
            return self._socket.recv(1, socket.MSG_PEEK) == b""
        except (BlockingIOError, InterruptedError):
            return False
        except OSError:
            return True
        finally:
            self._socket.settimeout(timeout)

    def _restore(self) -> None:
        """Called after a reconnection, to set up again what the old connection had."""

    # -- lifetime --------------------------------------------------------
    def close(self) -> None:
        """Closes the connection; control is released by the daemon (PROTOCOL.md §2.3)."""
        try:
            self._socket.close()
        except OSError:
            pass

    def __enter__(self: Self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- requests --------------------------------------------------------
    def call(self, method: str, params: Optional[JsonObject] = None, *, timeout_s: Optional[float] = None) -> Any:
        """Sends one request and returns its ``result``; raises RpcError for an error answer.

        A connection the daemon closed while it was idle (a notebook left
        alone for a while) is opened again before the request is sent, with
        the token, and control and subscriptions as they were; a request
        already sent is never sent twice."""
        if not self._buffer and not self._answers and self._closed_by_daemon():
            self.close()
            self._open()
            self.reconnects += 1
            self._restore()
        request_id = self._next_id
        self._next_id += 1
        request: JsonObject = {"jsonrpc": "2.0", "method": method, "id": request_id}
        if params:
            request["params"] = params
        self._send(request)
        deadline = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        while request_id not in self._answers:
            if None in self._answers:  # an error sent before the daemon read our line (too_many_clients)
                self._answers[request_id] = self._answers.pop(None)
                break
            if not self._read_message(deadline):
                raise TransportError(f"{method}: no answer within {self.timeout_s if timeout_s is None else timeout_s} s")
        answer = self._answers.pop(request_id)
        if "error" in answer:
            error = answer["error"]
            raise RpcError(method, int(error.get("code", 0)), str(error.get("message", "")), error.get("data"))
        return answer.get("result")

    def call_object(self, method: str, params: Optional[JsonObject] = None, *,
                    timeout_s: Optional[float] = None) -> JsonObject:
        """``call`` for the methods whose result is an object (all but a few)."""
        result = self.call(method, params, timeout_s=timeout_s)
        if not isinstance(result, dict):
            raise TransportError(f"{method}: expected an object as the result, got {type(result).__name__}")
        return result

    def next_event(self, timeout_s: Optional[float] = None,
                   accept: Optional[Callable[[Event], bool]] = None) -> Optional[Event]:
        """The oldest event ``accept`` takes (any event without it), waiting up to
        ``timeout_s`` (None: forever); None when none came. Events it does not
        take stay queued for later readers."""
        for event in self._events:
            if accept is None or accept(event):
                self._events.remove(event)
                return event
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        seen = len(self._events)
        while True:
            discarded = self.events_discarded
            if not self._read_message(deadline):
                return None
            seen = max(0, seen - (self.events_discarded - discarded))  # the queue's oldest went
            while seen < len(self._events):
                event = self._events[seen]
                if accept is None or accept(event):
                    del self._events[seen]
                    return event
                seen += 1

    # -- wire --------------------------------------------------------------
    def _send(self, message: JsonObject) -> None:
        line = json.dumps(message, ensure_ascii=False, separators=(",", ":"), allow_nan=False) + "\n"
        try:
            self._socket.sendall(line.encode("utf-8"))
        except OSError as error:
            raise TransportError(f"{message.get('method')}: cannot send: {error}") from error

    def _read_message(self, deadline: Optional[float]) -> bool:
        """Reads one line and files it (answer or event); False at the deadline."""
        while b"\n" not in self._buffer:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                return False
            self._socket.settimeout(remaining)
            try:
                chunk = self._socket.recv(65536)
            except socket.timeout:
                return False
            except OSError as error:
                raise TransportError(f"connection to {self.address} broke: {error}") from error
            if not chunk:
                raise TransportError(f"tachyd at {self.address} closed the connection")
            self._buffer += chunk
        line, _, self._buffer = self._buffer.partition(b"\n")
        if not line.strip():
            return True
        message = json.loads(line.decode("utf-8"))
        if isinstance(message, list):  # a batch answer; this client sends none
            for member in message:
                self._answers[member.get("id")] = member
        elif "method" in message and "id" not in message:
            if len(self._events) >= MAX_PENDING_EVENTS:
                self._events.popleft()
                self.events_discarded += 1
            self._events.append(Event(message["method"], message.get("params", {})))
        else:
            self._answers[message.get("id")] = message
        return True
