# SPDX-License-Identifier: Apache-2.0
"""Every job kind's job.result against its own shape in docs/protocol.schema.json.

Each kind runs to `done` on a real tachyd (lab scene), and where a job can
fail or be cancelled it does so as well; every answer must match the schema,
and the schema must refuse a result that lacks a member of its kind, carries
a member of no kind, or is given another kind's name.
"""
from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path
from typing import Any, Dict, List, Tuple

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import tachy  # noqa: E402
from protocol_schema import ProtocolSchema  # noqa: E402
from tachyd_process import TachydProcess, tachy_lab_path  # noqa: E402

RESULT = "method:job.result:result"
# The lab board's top-right corner seen from the lab station (docs/scenes.md).
BOARD_CORNER = {"hz": 0.062419, "v": 1.524047}


def direction_to(truth: Dict[str, Any], x: float, y: float, z: float) -> Tuple[float, float]:
    """The true direction from the simulated station to a CAD point (a levelled station)."""
    station = truth["station"]
    heading = station["heading_rad"]
    rx, ry, rz = x - station["position"]["x"], y - station["position"]["y"], z - station["position"]["z"]
    east = rx * math.cos(heading) - ry * math.sin(heading)
    north = rx * math.sin(heading) + ry * math.cos(heading)
    return math.atan2(east, north) % (2 * math.pi), math.atan2(math.hypot(east, north), rz)


class JobResultShapes(unittest.TestCase):
    daemon: TachydProcess
    schema: ProtocolSchema
    results: Dict[str, Dict[str, Any]]

    @classmethod
    def setUpClass(cls) -> None:
        cls.schema = ProtocolSchema()
        cls.daemon = TachydProcess("--scene", "lab")
        cls.results = {}
        cad_dir = tempfile.TemporaryDirectory(prefix="tachy-job-results-")
        cls.addClassCleanup(cad_dir.cleanup)
        cad = Path(cad_dir.name) / "lab.obj"
        subprocess.run([tachy_lab_path(), "export-cad", "--scene", "lab", "--out", str(cad)], check=True,
                       stdout=subprocess.DEVNULL)
        t = tachy.connect(cls.daemon.address, timeout_s=60)
        try:
            t.acquire()
            cls._run_every_kind(t, str(cad))
        finally:
            t.close()

    @classmethod
    def tearDownClass(cls) -> None:
        cls.daemon.__exit__()

    @classmethod
    def _result(cls, t: tachy.Client, name: str, method: str, params: Dict[str, Any]) -> None:
        job = t.start_job(method, params)
        t.wait_for_job(job, timeout_s=600)
        cls.results[name] = t.call_object("job.result", {"job_id": job})

    @classmethod
    def _run_every_kind(cls, t: tachy.Client, cad: str) -> None:
        run = cls._result
        run(t, "scan.circle", "scan.circle", {"radius_rad": 0.05, "points": 5, "center_hz": 0.5, "center_v": 1.4})
        run(t, "scan.points", "scan.points",
            {"targets": [{"hz": 0.5, "v": 1.4}, {"hz": 0.6, "v": 1.4}, {"hz": 0.55, "v": 1.45}], "order": "tsp"})
        run(t, "scan.grid", "scan.grid", {"hz_min": 0.3, "hz_max": 0.34, "v_min": 1.4, "v_max": 1.44, "step_rad": 0.02})
        run(t, "corner.measure", "corner.measure", {"method": "robust_line", "target": BOARD_CORNER, "face": "lower_left"})
        # The direct shot at the very corner meets the wall behind the board: refused (mixed_target).
        run(t, "corner.measure failed", "corner.measure",
            {"method": "direct", "target": BOARD_CORNER, "face": "lower_left"})
        # Queued behind a grid and cancelled before it started: the error and nothing else.
        grid = t.start_job("scan.grid", {"hz_min": 0.3, "hz_max": 0.7, "v_min": 1.2, "v_max": 1.6, "step_rad": 0.005})
        queued = t.start_job("scan.circle", {"radius_rad": 0.05, "points": 4, "center_hz": 0.5, "center_v": 1.4})
        t.call("job.cancel", {"job_id": queued})
        t.call("job.cancel", {"job_id": grid})
        for name, job in (("scan.circle cancelled queued", queued), ("scan.grid cancelled", grid)):
            t.wait_for_job(job, timeout_s=600)
            cls.results[name] = t.call_object("job.result", {"job_id": job})
        run(t, "calibrate.dh", "calibrate.dh", {})
        t.cad_load(cad)
        truth = t.call_object("sim.truth")
        pairs: List[Dict[str, Any]] = []
        for x, y, z in ((6.0, 0.8, 2.2), (1.5, 5.0, 2.5), (3.0, 1.0, 3.0), (4.0, 0.0, 2.4)):
            hz, v = direction_to(truth, x, y, z)
            pairs.append({"hz": hz, "v": v, "cad": {"x": x, "y": y, "z": z}})
        run(t, "register.points", "register.points", {"pairs": pairs, "dof": "4dof"})
        wrong = [dict(p) for p in pairs]
        wrong[3] = dict(wrong[3], cad={"x": 6.0, "y": 4.0, "z": 0.5})  # not the point aimed at
        run(t, "register.points failed", "register.points", {"pairs": wrong, "dof": "4dof"})
        hz, v = direction_to(truth, 6.0, 5.0, 3.0)
        run(t, "register.corner", "register.corner",
            {"target": {"hz": hz + math.radians(1), "v": v - math.radians(1)},
             "cad_corner": {"vertex": {"x": 6, "y": 5, "z": 3}}, "dof": "4dof"})
        run(t, "register.refine", "register.refine", {"samples": 12, "dof": "4dof"})

    def test_every_kind_and_end_matches_its_shape(self) -> None:
        expected = {"scan.circle": "done", "scan.points": "done", "scan.grid": "done", "corner.measure": "done",
                    "corner.measure failed": "failed", "scan.circle cancelled queued": "cancelled",
                    "scan.grid cancelled": "cancelled", "calibrate.dh": "done", "register.points": "done",
                    "register.points failed": "failed", "register.corner": "done", "register.refine": "done"}
        self.assertEqual(sorted(self.results), sorted(expected))
        for name, result in self.results.items():
            with self.subTest(name):
                self.assertEqual(result["state"], expected[name])
                self.assertEqual(self.schema.errors(RESULT, result), [])

    def test_a_done_result_lacking_a_member_of_its_kind_is_refused(self) -> None:
        for name, member in (("corner.measure", "integrity"), ("register.refine", "uncertainty"),
                             ("calibrate.dh", "refinement"), ("scan.circle", "radius_rad"),
                             ("register.points", "pose")):
            with self.subTest(name):
                broken = {k: v for k, v in self.results[name].items() if k != member}
                self.assertNotEqual(self.schema.errors(RESULT, broken), [])

    def test_a_member_of_no_kind_or_of_the_wrong_type_is_refused(self) -> None:
        extra = dict(self.results["register.corner"], surprise=1)
        self.assertNotEqual(self.schema.errors(RESULT, extra), [])
        mistyped = dict(self.results["corner.measure"], sigma_m="0.5 mm")
        self.assertNotEqual(self.schema.errors(RESULT, mistyped), [])

    def test_another_kinds_name_is_refused(self) -> None:
        renamed = dict(self.results["scan.circle"], kind="register.refine")
        self.assertNotEqual(self.schema.errors(RESULT, renamed), [])

    def test_a_failed_result_needs_its_error(self) -> None:
        failed = self.results["corner.measure failed"]
        self.assertEqual(failed["error"]["code"], "mixed_target")
        self.assertIn("integrity", failed["error_data"])
        without_error = {k: v for k, v in failed.items() if k != "error"}
        self.assertNotEqual(self.schema.errors(RESULT, without_error), [])


if __name__ == "__main__":
    unittest.main()
