# SPDX-License-Identifier: Apache-2.0
"""Waiting for jobs and reading their results (PROTOCOL.md §4.5).

A job is waited for on its ``event.progress`` notifications; when none
arrives for ``poll_interval_s`` the job's status is polled with
``job.status``, so a lost or dropped event (PROTOCOL.md §5.5) cannot hang
the wait.
"""
from __future__ import annotations

import time
from typing import Callable, Optional

from .connection import Connection, Event, JsonObject
from .errors import JobError, TransportError

ProgressCallback = Callable[[JsonObject], None]
"""Called with each job status object seen (``job_id``, ``kind``, ``state``,
``step``, ``total``, ``instrument_time_s``, and ``eta_s`` when it came as an event)."""

FINAL_STATES = ("done", "failed", "cancelled")


def wait_for_job(connection: Connection, job_id: int, *, progress: Optional[ProgressCallback] = None,
                 timeout_s: Optional[float] = None, poll_interval_s: float = 1.0) -> JsonObject:
    """Waits until the job ends and returns its final status object.

    The connection should be subscribed to ``progress``; without events this
    still ends, by polling. ``timeout_s`` (None: no limit) bounds the wall time.
    """
    deadline = None if timeout_s is None else time.monotonic() + timeout_s

    def ours(event: Event) -> bool:
        return event.method == "event.progress" and event.params.get("job_id") == job_id

    while True:
        wait_s = poll_interval_s if deadline is None else max(0.0, min(poll_interval_s, deadline - time.monotonic()))
        event = connection.next_event(wait_s, ours)
        status = event.params if event is not None else connection.call_object("job.status", {"job_id": job_id})
        if progress is not None:
            progress(status)
        if status.get("state") in FINAL_STATES:
            return status
        if deadline is not None and time.monotonic() >= deadline:
            raise TransportError(f"job {job_id} did not end within {timeout_s} s (it is {status.get('state')})")


def job_result(connection: Connection, job_id: int, *, page_limit: Optional[int] = None) -> JsonObject:
    """The whole result of an ended job: every page of ``points`` joined
    (``job.result`` pages by ``next_offset``), without the paging members."""
    params: JsonObject = {"job_id": job_id}
    if page_limit is not None:
        params["limit"] = page_limit
    result = connection.call_object("job.result", params)
    while isinstance(result.get("next_offset"), int):
        page = connection.call_object("job.result", {**params, "offset": result["next_offset"]})
        result["points"].extend(page.get("points", []))
        result.pop("next_offset")
        if "next_offset" in page:
            result["next_offset"] = page["next_offset"]
    result.pop("points_offset", None)
    return result


def raise_unless_done(result: JsonObject) -> JsonObject:
    """The result of a job that ended ``done``; JobError for ``failed`` or ``cancelled``."""
    if result.get("state") == "done":
        return result
    error = result.get("error") or {}
    raise JobError(int(result.get("job_id", 0)), str(result.get("kind", "")), str(result.get("state", "")),
                   str(error.get("code", "")), str(error.get("message", "")), result.get("error_data"), result)
