# SPDX-License-Identifier: Apache-2.0
"""A client for tachyd, the controller daemon of a robotic total station.

    import tachy
    with tachy.connect("127.0.0.1:7870") as t:
        shot = t.measure()
        scan = t.scan_circle(0.05, 12, progress=lambda s: print(s["step"], "/", s["total"]))

Standard library only; the wire protocol is PROTOCOL.md (JSON-RPC 2.0, one
JSON text per line over TCP). docs/python.md shows a whole session.
"""
from .client import CAD_UPLOAD_CHUNK_BYTES, Client, Subscription, connect
from .connection import Connection, Event, parse_address, read_token_file
from .errors import JobError, RpcError, TachyError, TransportError
from .jobs import job_result, wait_for_job

__all__ = [
    "CAD_UPLOAD_CHUNK_BYTES", "Client", "Connection", "Event", "JobError", "RpcError", "Subscription",
    "TachyError", "TransportError", "connect", "job_result", "parse_address", "read_token_file", "wait_for_job",
]
