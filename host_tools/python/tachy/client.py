# SPDX-License-Identifier: Apache-2.0
"""The tachy client: a Connection plus control, event subscriptions, jobs and
the common workflows (measure, scan, corner, register, journal export).

Angles are radians and lengths metres, as on the wire (PROTOCOL.md §3);
``math.radians`` converts degrees. Every result is the daemon's JSON result
as a dict, described in PROTOCOL.md §4 under the method named in each
docstring.
"""
from __future__ import annotations

import base64
import json
import os
from typing import Any, Iterable, Iterator, List, Literal, Mapping, Optional, Sequence, Set, Tuple, Union, overload

from .connection import DEFAULT_ADDRESS, DEFAULT_TIMEOUT_S, Connection, Event, JsonObject
from .jobs import ProgressCallback, job_result, raise_unless_done, wait_for_job

Direction = Union[Tuple[float, float], Mapping[str, float]]
"""(hz, v) in radians, or a {"hz": …, "v": …} mapping."""

# Decoded bytes per cad.upload chunk: its base64 (4/3 larger) and the JSON
# around it stay well inside the daemon's 64 KiB line limit (PROTOCOL.md §4.9).
CAD_UPLOAD_CHUNK_BYTES = 36 * 1024


def connect(address: str = DEFAULT_ADDRESS, *, token: Optional[str] = None, token_file: Optional[str] = None,
            timeout_s: float = DEFAULT_TIMEOUT_S) -> "Client":
    """Opens a connection to tachyd at ``HOST:PORT``, authenticating with the
    token (or the first line of ``token_file``) when one is given."""
    return Client(address, token=token, token_file=token_file, timeout_s=timeout_s)


def _direction(target: Direction) -> JsonObject:
    if isinstance(target, Mapping):
        return dict(target)
    hz, v = target
    return {"hz": hz, "v": v}


def _given(**params: Any) -> JsonObject:
    """The params that were given (None means "use the daemon's default")."""
    return {name: value for name, value in params.items() if value is not None}


class Subscription:
    """Events of some topics, as an iterator; a context manager that
    unsubscribes the topics it added when it ends."""

    def __init__(self, client: "Client", topics: Sequence[str], added: Sequence[str]) -> None:
        self._client = client
        self.topics = list(topics)
        self._added = list(added)

    def _ours(self, event: Event) -> bool:
        return event.topic in self.topics or event.topic == "dropped"

    def next(self, timeout_s: Optional[float] = None) -> Optional[Event]:
        """The next event of these topics (or ``event.dropped``); None after ``timeout_s``."""
        return self._client.next_event(timeout_s, self._ours)

    def iter(self, timeout_s: Optional[float] = None) -> Iterator[Event]:
        """The events as they come; ends when none came for ``timeout_s`` (None: never)."""
        while True:
            event = self.next(timeout_s)
            if event is None:
                return
            yield event

    def __iter__(self) -> Iterator[Event]:
        return self.iter()

    def close(self) -> None:
        self._client.unsubscribe(*self._added)
        self._added = []

    def __enter__(self) -> "Subscription":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Client(Connection):
    """A connection to tachyd with the protocol's workflows; see ``connect``."""

    def __init__(self, address: str = DEFAULT_ADDRESS, **options: Any) -> None:
        self._controller = False
        self._topics: Set[str] = set()
        super().__init__(address, **options)

    def _restore(self) -> None:
        # Control and subscriptions belonged to the closed connection.
        if self._controller:
            self._controller = False
            self.acquire()
        if self._topics:
            self.call("events.subscribe", {"topics": sorted(self._topics)})

    # -- system, control ---------------------------------------------------
    def ping(self) -> bool:
        return bool(self.call("system.ping")["pong"])

    def version(self) -> JsonObject:
        """system.version: ``{version, protocol}``."""
        return self.call_object("system.version")

    def status(self) -> JsonObject:
        """system.status."""
        return self.call_object("system.status")

    def acquire(self) -> None:
        """control.acquire (once per connection; the workflows below call it)."""
        if not self._controller:
            self.call("control.acquire")
            self._controller = True

    def release(self) -> None:
        """control.release."""
        self.call("control.release")
        self._controller = False

    # -- events --------------------------------------------------------------
    def subscribe(self, *topics: str, rate_hz: Optional[float] = None) -> Subscription:
        """events.subscribe; the Subscription iterates over these topics' events."""
        added = [topic for topic in topics if topic not in self._topics]
        self.call("events.subscribe", _given(topics=list(topics), rate_hz=rate_hz))
        self._topics.update(topics)
        return Subscription(self, topics, added)

    def unsubscribe(self, *topics: str) -> None:
        """events.unsubscribe (a later job subscribes to progress again)."""
        if topics:
            self.call("events.unsubscribe", {"topics": list(topics)})
            self._topics.difference_update(topics)

    # -- jobs ---------------------------------------------------------------
    def start_job(self, method: str, params: Optional[JsonObject] = None) -> int:
        """Takes control, subscribes to progress and starts a job; returns its id."""
        self.acquire()
        if "progress" not in self._topics:
            self.call("events.subscribe", {"topics": ["progress"]})
            self._topics.add("progress")
        return int(self.call_object(method, params)["job_id"])

    def wait_for_job(self, job_id: int, *, progress: Optional[ProgressCallback] = None,
                     timeout_s: Optional[float] = None, poll_interval_s: float = 1.0) -> JsonObject:
        """Waits for the job to end; returns its final status (see jobs.wait_for_job)."""
        return wait_for_job(self, job_id, progress=progress, timeout_s=timeout_s, poll_interval_s=poll_interval_s)

    def job_result(self, job_id: int, *, page_limit: Optional[int] = None) -> JsonObject:
        """job.result with every page of points joined."""
        return job_result(self, job_id, page_limit=page_limit)

    def run_job(self, method: str, params: Optional[JsonObject] = None, *,
                progress: Optional[ProgressCallback] = None, timeout_s: Optional[float] = None,
                poll_interval_s: float = 1.0) -> JsonObject:
        """Starts a job, waits for it and returns its whole result; raises
        JobError when it ended failed or cancelled (the partial result is in the error)."""
        job_id = self.start_job(method, params)
        self.wait_for_job(job_id, progress=progress, timeout_s=timeout_s, poll_interval_s=poll_interval_s)
        return raise_unless_done(self.job_result(job_id))

    # -- instrument -------------------------------------------------------------
    def angles(self) -> JsonObject:
        """instrument.angles: ``{hz, v}`` rad."""
        return self.call_object("instrument.angles")

    def move(self, hz: float, v: float) -> JsonObject:
        """instrument.move to (hz, v) rad, face I (v in [0, π])."""
        self.acquire()
        return self.call_object("instrument.move", {"hz": hz, "v": v})

    def measure(self, mode: Optional[str] = None) -> JsonObject:
        """instrument.measure: one journalled shot, a measurement object (PROTOCOL.md §4.3)."""
        self.acquire()
        return self.call_object("instrument.measure", _given(mode=mode))

    def stop(self) -> JsonObject:
        """instrument.stop (needs no control)."""
        return self.call_object("instrument.stop")

    # -- scans ------------------------------------------------------------------
    def scan_circle(self, radius_rad: float, points: int, *, center: Optional[Direction] = None,
                    mode: Optional[str] = None, **wait: Any) -> JsonObject:
        """scan.circle around ``center`` (default: the current pointing); the job's result."""
        params = _given(radius_rad=radius_rad, points=points, mode=mode)
        if center is not None:
            c = _direction(center)
            params.update(center_hz=c["hz"], center_v=c["v"])
        return self.run_job("scan.circle", params, **wait)

    def scan_points(self, targets: Iterable[Direction], *, order: Optional[str] = None,
                    mode: Optional[str] = None, **wait: Any) -> JsonObject:
        """scan.points over the directions (``order="tsp"`` reorders them); the job's result."""
        return self.run_job("scan.points", _given(targets=[_direction(t) for t in targets], order=order, mode=mode),
                            **wait)

    def scan_grid(self, hz_min: float, hz_max: float, v_min: float, v_max: float, step_rad: float, *,
                  mode: Optional[str] = None, **wait: Any) -> JsonObject:
        """scan.grid over an Hz × V window; the job's result."""
        return self.run_job("scan.grid", _given(hz_min=hz_min, hz_max=hz_max, v_min=v_min, v_max=v_max,
                                                step_rad=step_rad, mode=mode), **wait)

    # -- corner, CAD, registration ------------------------------------------------
    def corner(self, method: str, target: Direction, *, face: Optional[str] = None,
               support: Optional[Iterable[Direction]] = None, progress: Optional[ProgressCallback] = None,
               timeout_s: Optional[float] = None, **options: Any) -> JsonObject:
        """corner.measure (thesis ch. 5) with ``method`` ("direct", "support_plane",
        "robust_plane", …) at ``target``; ``options`` are its other params
        (``mode``, ``support_count``, ``roi_radius_m``, …). The job's result."""
        params = _given(method=method, target=_direction(target), face=face, **options)
        if support is not None:
            params["support"] = [_direction(s) for s in support]
        return self.run_job("corner.measure", params, progress=progress, timeout_s=timeout_s)

    def cad_load(self, path: str, **options: Any) -> JsonObject:
        """cad.load of a mesh file on the controller (``unit_scale``, ``up_axis``, ``format``)."""
        self.acquire()
        return self.call_object("cad.load", _given(path=path, **options))

    def cad_upload(self, mesh: Union[str, "os.PathLike[str]", bytes], *, format: Optional[str] = None,
                   chunk_bytes: int = CAD_UPLOAD_CHUNK_BYTES, **options: Any) -> JsonObject:
        """cad.upload of a mesh from this machine (a path or the file's bytes), in
        chunks; ``format`` defaults to the file's extension. The last chunk's answer."""
        if isinstance(mesh, bytes):
            data = mesh
            if format is None:
                raise ValueError("cad_upload: give format= (obj, stl or ply) with bytes")
        else:
            with open(mesh, "rb") as f:
                data = f.read()
            format = format or os.path.splitext(os.fspath(mesh))[1].lstrip(".").lower()
        self.acquire()
        upload_id: Optional[int] = None
        offset = 0
        while True:
            chunk = data[offset:offset + chunk_bytes]
            offset += len(chunk)
            more = offset < len(data)
            params = _given(format=format, data_base64=base64.b64encode(chunk).decode("ascii"),
                            more=more, upload_id=upload_id)
            if not more:
                params.update(_given(**options))
            answer = self.call_object("cad.upload", params)
            if not more:
                return answer
            upload_id = int(answer["upload_id"])

    def cad_info(self, polygons: Optional[int] = None) -> JsonObject:
        """cad.info: the loaded model and (the first ``polygons`` of) its polygons."""
        return self.call_object("cad.info", _given(polygons=polygons))

    def register_points(self, pairs: Iterable[Tuple[Direction, Sequence[float]]], **options: Any) -> JsonObject:
        """register.points from (direction, CAD point [x, y, z]) pairs (``dof``, ``mode``); the job's result."""
        wire = [{**_direction(d), "cad": {"x": p[0], "y": p[1], "z": p[2]}} for d, p in pairs]
        return self.run_job("register.points", _given(pairs=wire, **options))

    def register_corner(self, target: Direction, cad_corner: JsonObject, *,
                        progress: Optional[ProgressCallback] = None, **options: Any) -> JsonObject:
        """register.corner: a corner scan at ``target`` matched to ``cad_corner``
        (``{"vertex": {x, y, z}}``, ``{"near": …}`` or ``{"faces": [a, b, c]}``); the job's result."""
        return self.run_job("register.corner", _given(target=_direction(target), cad_corner=cad_corner, **options),
                            progress=progress)

    def register_refine(self, *, progress: Optional[ProgressCallback] = None, **options: Any) -> JsonObject:
        """register.refine: CAD-guided samples and ICP (``samples``, ``loss``, ``dof``, …); the job's result."""
        return self.run_job("register.refine", _given(**options), progress=progress)

    def station(self) -> JsonObject:
        """station.get: the station pose in the CAD frame, when registered."""
        return self.call_object("station.get")

    # -- journal --------------------------------------------------------------
    @overload
    def journal_export(self, format: Literal["csv"] = "csv", *, from_id: int = 1) -> str: ...

    @overload
    def journal_export(self, format: Literal["json"], *, from_id: int = 1) -> List[JsonObject]: ...

    def journal_export(self, format: str = "csv", *, from_id: int = 1) -> Union[str, List[JsonObject]]:
        """journal.export, every page: one CSV document (header once, CRLF line
        ends) or the list of record objects (``format="json"``)."""
        csv_text = ""
        records: List[JsonObject] = []
        next_from: Optional[int] = from_id
        while next_from is not None:
            page = self.call_object("journal.export", {"format": format, "from_id": next_from})
            if format == "json":
                records.extend(json.loads(page["data"]))
            elif not csv_text:
                csv_text = page["data"]
            else:
                csv_text += page["data"].split("\r\n", 1)[1]  # the header is there once
            next_from = page["next_from_id"]
        return records if format == "json" else csv_text

    def journal_export_to(self, path: Union[str, "os.PathLike[str]"], format: Literal["csv", "json"] = "csv", *,
                          from_id: int = 1) -> int:
        """Writes journal_export's document to ``path``; returns the number of records."""
        if format == "json":
            records = self.journal_export("json", from_id=from_id)
            with open(path, "w", encoding="utf-8") as f:
                json.dump(records, f, indent=1)
            return len(records)
        csv_text = self.journal_export("csv", from_id=from_id)
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(csv_text)
        return max(0, csv_text.count("\r\n") - 1)
