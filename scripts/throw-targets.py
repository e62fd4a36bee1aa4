#!/usr/bin/env python3
"""Random floor targets, planned and simulated by both methods (issue 12's table).

    scripts/throw-targets.py [--n 100] [--seed 1] [--samples 100000] [--budget-ms 100] [--max-candidates K]
                             [--root LINK --chain-base LINK]   # e.g. Hip, Hip: the torso yaw in the chain

For target i, x ~ U(1.5, 4) m ahead and y ~ U(-1.5, 1.5) m aside on the Hubo's floor (the
ball's centre one radius up), drawn from Python's random.Random(seed). Each is planned
with `throwmap plan` by the paper method and by the executable one (same map, cached in
a temporary SRM cache), every plan with a trajectory is simulated with `throwmap simulate`
(physical actuator model), and the table reports, per method: plans with a trajectory,
executable plans, targets the velocity capability says are reachable (some SRM sample
tried reaches |V_e| along V_e within the speed limits), targets the line's reach bound
says are reachable (`throwmap srm reach --target` on the same map: some line held for
t_e toward the target within the speed limits passes a release point of the request's
style, any point with the torso yaw in the chain, from which its speed reaches the
target), and how many of those got an executable plan, median and p90
landing error of the simulated throws, and the median plan time. Prints a Markdown
table; --json for rows.

The bound is as tight as the map is dense: on the planning map its cover lends every
sample's capability 2 cells of 2 cm around it, which lengthens a held line by up to
6 cm at either end (about 1 m/s at t_e = 0.1 s). The "dense bound" columns repeat it on
a map of --bound-samples samples (another seed) with a finer cover (--bound-cell,
--bound-cover; by default 1 cm cells and 1 of them, lending at most 2 cm), and record its
premise: the fraction of the planning map's samples at the bound's speed that the dense
cover contains (`srm reach --probe`; 1 means no gap).
--add-bounds ROWS adds those columns to the rows of an earlier --json run.
"""
import math
import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile

FLOOR = -1.074453
BALL_RADIUS = 0.0285


def run(cmd, stdin=None):
    p = subprocess.run(cmd, input=stdin, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def p90(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.9 * (len(xs) - 1))))] if xs else float("nan")


def line_bound(a, glob, map_path, request, speed_share=1.0, cover=(), probe=None):
    """`srm reach --target` toward the request's target (the yaw aimed from its release
    point), within speed_share of the joint speed limits: its JSON. cover: the
    --cell/--cover flags (default: srm reach's own); probe: a map for the premise."""
    p, t = request["release_point"], request["target"]
    # The request's style judges the release point by the shoulder, which a torso yaw in
    # the chain moves: then any release point counts.
    style = "free" if a.chain_base else request["style"]
    yaw = math.degrees(math.atan2(t[1] - p[1], t[0] - p[0]))
    rc, out, err = run([a.bin, *glob, "srm", "reach", map_path, f"--pitch={request['pitch_deg']}", f"--yaw={yaw}",
                        f"--line-time={request['t_e']}", f"--gravity={request['gravity']}",
                        f"--target={t[0]},{t[1]},{t[2]}", f"--style={style}", f"--speed-share={speed_share}",
                        *cover, *(["--probe", probe] if probe else []), "--json"])
    if rc != 0:
        sys.exit(f"throw-targets: srm reach failed ({rc}): {err}")
    return json.loads(out)


def line_bound_reaches(a, glob, map_path, request, speed_share=1.0):
    """Whether some line the map holds toward the target within the joint speed limits
    (scaled by speed_share) passes a release point from which its speed reaches the target."""
    return line_bound(a, glob, map_path, request, speed_share)["target_reached"]


def dense_bounds(a, glob, maps, request, share):
    """The dense bound's columns for one target: reached within the speed limits, reached
    within the lines' share, and the premise at the share's line speed."""
    cover = [f"--cell={a.bound_cell}", f"--cover={a.bound_cover}"]
    full = line_bound(a, glob, maps["dense"], request, 1.0, cover)
    at_share = line_bound(a, glob, maps["dense"], request, share, cover, probe=maps["plan"])
    return {"dense_bound_reached": full["target_reached"],
            "dense_bound_share_reached": full["target_reached"] and at_share["target_reached"],
            "dense_bound_share_line_speed": at_share["line_speed"],
            "dense_bound_premise": at_share["probe_covered"]}


def build_maps(a, glob, chain, tmp):
    """The planning map (--samples, the default seed) and the dense bound's map
    (--bound-samples, seed 2: independent of the planning map, which probes it)."""
    maps = {"plan": os.path.join(tmp, "map.srm"), "dense": os.path.join(tmp, "dense.srm")}
    for key, samples, seed in (("plan", a.samples, None), ("dense", a.bound_samples, 2)):
        rc, out, err = run([a.bin, *glob, "srm", "build", *chain, "--samples", str(samples),
                            *(["--seed", str(seed)] if seed is not None else []), "--out", maps[key]])
        if rc != 0:
            sys.exit(f"throw-targets: srm build failed ({rc}): {err}")
    return maps


def plan(a, cmd, req, plan_path):
    """`throwmap ... plan` (cmd: its arguments before --request) of one request: the plan's JSON."""
    rc, out, err = run([a.bin, *cmd, "--request", "-", "--out", plan_path], json.dumps(req))
    if rc not in (0, 1):
        sys.exit(f"throw-targets: plan failed ({rc}): {err}")
    with open(plan_path) as f:
        return json.load(f)


def read_rows(ap, path):
    """The rows of a --json run; a missing, empty or malformed file is a usage error (exit 2)."""
    try:
        with open(path) as f:
            rows = [json.loads(line) for line in f if line.strip()]
    except OSError as e:
        ap.error(f"{path}: {e.strerror}")
    except json.JSONDecodeError as e:
        ap.error(f"{path}: not one JSON row per line ({e})")
    if not rows:
        ap.error(f"{path}: no rows")
    for n, row in enumerate(rows, 1):
        if not isinstance(row, dict) or not all(k in row for k in ("i", "x", "y", "method", "executable")):
            ap.error(f"{path}: row {n} is not a row of a --json run (needs i, x, y, method, executable)")
    return rows


def add_bounds(a, glob, rows):
    """rows (of an earlier --json run) with the dense bound's columns, on stdout. The
    request of each target comes from a paper plan (a few ms: the same release point,
    pitch, t_e and gravity as the run's plans)."""
    chain = ["--chain-base", a.chain_base] if a.chain_base else []
    done = {}
    with tempfile.TemporaryDirectory() as tmp:
        maps = build_maps(a, glob, chain, tmp)
        for row in rows:
            if row["i"] not in done:
                req = {"method": "paper", "target": [row["x"], row["y"], FLOOR + BALL_RADIUS], "entry": "step",
                       "retarget": False}
                p = plan(a, [*glob, "plan", "--srm", maps["plan"]], req, os.path.join(tmp, "plan.json"))
                done[row["i"]] = dense_bounds(a, glob, maps, p["request"], p["capability"]["line_speed_share"])
            row.update(done[row["i"]])
            print(json.dumps(row), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--samples", type=int, default=100000, help="SRM samples of the right-arm map")
    ap.add_argument("--budget-ms", type=float, default=100.0)
    ap.add_argument("--max-candidates", type=int, default=0,
                    help="the executable method's max_candidates (default: the request's own)")
    ap.add_argument("--root", default="", help="hold the robot at this link (throwmap --root), e.g. Hip")
    ap.add_argument("--chain-base", default="", help="the planned chain's base link (plan --chain-base), e.g. Hip")
    ap.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "build", "cli", "throwmap"))
    ap.add_argument("--json", action="store_true", help="print one JSON row per target and method instead")
    ap.add_argument("--from-jsonl", default="", help="print the table of rows a --json run saved, running nothing")
    ap.add_argument("--bound-samples", type=int, default=1000000, help="samples of the dense bound's map")
    ap.add_argument("--bound-cell", type=float, default=0.01, help="the dense bound's cover cell [m]")
    ap.add_argument("--bound-cover", type=int, default=1,
                    help="the dense bound's cover, in cells (1 at 1 cm: the tightest whose bound no longer "
                         "changes from 1M to 3M samples, BENCHMARKS.md)")
    ap.add_argument("--add-bounds", default="", help="add the dense bound's columns to the rows of a --json run")
    a = ap.parse_args()
    if a.bound_samples < 1 or not a.bound_cell > 0 or a.bound_cover < 0:
        ap.error("--bound-samples must be >= 1, --bound-cell > 0, --bound-cover >= 0")
    glob = ["--root", a.root] if a.root else []
    chain = ["--chain-base", a.chain_base] if a.chain_base else []
    if a.add_bounds:
        add_bounds(a, glob, read_rows(ap, a.add_bounds))
        return
    if a.from_jsonl:
        rows = read_rows(ap, a.from_jsonl)
        print_table(rows, f"{len(rows) // 2} targets from {a.from_jsonl}")
        return
    if a.n < 1:
        ap.error("--n must be >= 1")
    if a.max_candidates < 0:
        ap.error("--max-candidates must be >= 0")
    rng = random.Random(a.seed)
    targets = [(rng.uniform(1.5, 4.0), rng.uniform(-1.5, 1.5)) for _ in range(a.n)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        cache = os.path.join(tmp, "srm")
        maps = build_maps(a, glob, chain, tmp)
        map_path = maps["plan"]
        for i, (x, y) in enumerate(targets):
            line_capable = None
            for method in ("paper", "executable"):
                req = {"method": method, "target": [x, y, FLOOR + BALL_RADIUS], "budget_ms": a.budget_ms}
                if method == "executable" and a.max_candidates > 0:
                    req["max_candidates"] = a.max_candidates
                if method == "paper":
                    req.update({"entry": "step", "retarget": False})
                plan_path = os.path.join(tmp, "plan.json")
                p = plan(a, [*glob, "plan", *chain, "--srm-cache", cache, "--srm-samples", str(a.samples)], req,
                         plan_path)
                if line_capable is None:
                    line_capable = line_bound_reaches(a, glob, map_path, p["request"])
                    # The same bound within the share of the speeds the executable lines use.
                    share = p["capability"]["line_speed_share"]
                    share_capable = line_capable and line_bound_reaches(a, glob, map_path, p["request"], share)
                    dense = dense_bounds(a, glob, maps, p["request"], share)
                row = {"i": i, "x": x, "y": y, "method": method, "status": p["status"],
                       "executable": bool(p.get("feasible", False)), "plan_ms": p["plan_ms"],
                       "speed": p["release"]["speed"],
                       "capability_reached": p.get("capability", {}).get("reached", 0) > 0,
                       "line_bound_reached": line_capable, "line_bound_share_reached": share_capable,
                       "landing_error": None, **dense}
                if p["status"] == "ok":
                    sim_path = os.path.join(tmp, "sim.json")
                    rc, out, err = run([a.bin, *glob, "simulate", "--plan", plan_path, "--out", sim_path])
                    if rc not in (0, 1):
                        sys.exit(f"throw-targets: simulate failed ({rc}): {err}")
                    sim = json.load(open(sim_path))
                    if sim.get("landing", {}).get("landed"):
                        row["landing_error"] = sim["landing"]["error"]
                    row["shutdowns"] = len(sim.get("shutdowns", []))
                    row["torque_events"] = len(sim.get("torque_events", []))
                rows.append(row)
                if a.json:
                    print(json.dumps(row), flush=True)
    if a.json:
        return
    print_table(rows, f"{a.n} targets, seed {a.seed}, x in [1.5, 4] m, y in [-1.5, 1.5] m, {a.samples}-sample map, "
                      f"budget {a.budget_ms} ms" + (f", max_candidates {a.max_candidates}" if a.max_candidates else ""))


def print_table(rows, title):
    print(title + "\n")
    print("| method | with a trajectory | executable | capability reached (pointwise) | line bound reached "
          "(executable of those) | line bound at the lines' speed share (executable of those) | "
          "dense bound reached (executable of those) | dense bound at the share (executable of those) | "
          "median landing error [m] | p90 [m] | median plan [ms] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")

    def count(r, key):
        """"n (executable of those)" of the rows where key holds; "-" for rows saved before it."""
        if not all(key in x for x in r):
            return "-"
        hit = [x for x in r if x[key]]
        return f"{len(hit)} ({sum(x['executable'] for x in hit)})"
    for method in ("paper", "executable"):
        r = [x for x in rows if x["method"] == method]
        errs = [x["landing_error"] for x in r if x["landing_error"] is not None]
        ex = [x for x in r if x["executable"]]
        ex_errs = [x["landing_error"] for x in ex if x["landing_error"] is not None]
        cap = sum(x["capability_reached"] for x in r) if method == "executable" else None
        line = [x for x in r if x["line_bound_reached"]]
        line_ex = sum(x["executable"] for x in line)
        med = statistics.median(errs) if errs else float("nan")
        print(f"| {method} | {sum(x['status'] == 'ok' for x in r)} | {len(ex)} | {cap if cap is not None else '-'} | "
              f"{len(line)} ({line_ex}) | {count(r, 'line_bound_share_reached')} | {count(r, 'dense_bound_reached')} | "
              f"{count(r, 'dense_bound_share_reached')} | "
              f"{med:.3f} (executable only: {statistics.median(ex_errs) if ex_errs else float('nan'):.3f}) | {p90(errs):.3f} | "
              f"{statistics.median(x['plan_ms'] for x in r):.1f} |")
    premise = [x["dense_bound_premise"] for x in rows if "dense_bound_premise" in x]
    if premise:
        print(f"\nDense bound's premise (planning-map samples at its speed inside its cover): "
              f"min {min(premise):.4f}, median {statistics.median(premise):.4f}")


if __name__ == "__main__":
    main()
