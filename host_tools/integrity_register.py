#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Integrity of the registration study (docs/results.md, "Registration (Table 6.3)").

Runs `tachy-lab register-mcs --json --seed S` for S = 1..8, prints per set the
tests, the tests reported good, refused and reported good but wrong (> 1 cm or
> 1 mrad from the truth, eqn. 6.12 per test), the false-alarm rate (refused
although the pose was right, over the tests whose pose was right), the
initialisation's own reported-good rate and the RMS errors after ICP over the
tests reported good, then the pass/fail of each acceptance criterion:

  1. no registration reported good is wrong;
  2. false-alarm rate <= 1 % in every set (over all seeds; "worst seed" is the
     largest rate of one seed's 130 tests, for information);
  3. n1 sets: e_t after ICP <= 1 mm and e_r <= 2e-4 rad (RMS over reported good);
  4. c sets: the corner initialisation reported good in >= 99 % of the tests.

Usage: host_tools/integrity_register.py [--lab build/release/bin/tachy-lab] [--seeds 1-8]
Exit status 0 when every criterion holds. Python 3 standard library only.
"""
import argparse
import json
import math
import subprocess
import sys


def parse_seeds(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lab", default="build/release/bin/tachy-lab")
    ap.add_argument("--seeds", default="1-8")
    ap.add_argument("--threads", default="2")
    args = ap.parse_args()

    sets = {}
    order = []
    for seed in parse_seeds(args.seeds):
        out = subprocess.run([args.lab, "register-mcs", "--json", "--seed", str(seed), "--threads", args.threads],
                             check=True, capture_output=True, text=True).stdout
        for s in json.loads(out)["sets"]:
            label = s["label"]
            if label not in sets:
                order.append(label)
                sets[label] = {"tests": 0, "good": 0, "refused": 0, "wrong": 0, "right": 0, "false_alarms": 0,
                               "init_good": 0, "ss_t": 0.0, "ss_r": 0.0, "max_t": 0.0, "seeds": []}
            a = sets[label]
            a["tests"] += s["tests"]
            a["good"] += s["reported_good"]
            a["refused"] += s["refused"]
            a["wrong"] += s["wrong_but_good"]
            a["right"] += s["right_tests"]
            a["false_alarms"] += round(s["false_alarm_rate"] * s["right_tests"])
            a["init_good"] += round(s["init_reported_good_rate"] * s["tests"])
            a["ss_t"] += s["e_t_icp_m"] ** 2 * s["reported_good"]
            a["ss_r"] += s["e_r_icp_rad"] ** 2 * s["reported_good"]
            a["max_t"] = max(a["max_t"], s["max_e_t_icp_m"])
            a["seeds"].append((seed, s["false_alarm_rate"]))

    print(f"seeds {args.seeds}; e_t, e_r: RMS after ICP over the tests reported good")
    print(f"{'set':10} {'tests':>6} {'good':>6} {'refused':>7} {'wrong':>5} {'f.alarm':>8} {'worst seed':>10} "
          f"{'init good':>9} {'e_t ICP m':>10} {'e_r ICP rad':>11} {'max e_t m':>10}")
    ok = {"no wrong registration reported good": True,
          "false-alarm rate <= 1 % in every set": True,
          "n1: e_t ICP <= 1 mm and e_r ICP <= 2e-4 rad": True,
          "c: corner initialisation reported good >= 99 %": True}
    for label in order:
        a = sets[label]
        fa = a["false_alarms"] / a["right"] if a["right"] else 0.0
        worst = max(r for _, r in a["seeds"])
        init_rate = a["init_good"] / a["tests"]
        et = math.sqrt(a["ss_t"] / a["good"]) if a["good"] else float("nan")
        er = math.sqrt(a["ss_r"] / a["good"]) if a["good"] else float("nan")
        print(f"{label:10} {a['tests']:6d} {a['good']:6d} {a['refused']:7d} {a['wrong']:5d} {100 * fa:7.2f}% "
              f"{100 * worst:9.2f}% {100 * init_rate:8.1f}% {et:10.3e} {er:11.3e} {a['max_t']:10.3e}")
        if a["wrong"]:
            ok["no wrong registration reported good"] = False
        if fa > 0.01:
            ok["false-alarm rate <= 1 % in every set"] = False
        if label.endswith("_n1") and not (et <= 1e-3 and er <= 2e-4):
            ok["n1: e_t ICP <= 1 mm and e_r ICP <= 2e-4 rad"] = False
        if label.startswith("c_") and init_rate < 0.99:
            ok["c: corner initialisation reported good >= 99 %"] = False
    for name, passed in ok.items():
        print(f"{'PASS' if passed else 'FAIL'}  {name}")
    return 0 if all(ok.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
