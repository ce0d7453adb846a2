#!/usr/bin/env python3
"""One Markdown table of the benchmark figures a reader wants, from what deploy/bench.sh wrote.

Usage: deploy/bench_table.py DIR

DIR holds NAME.json (Google Benchmark's --benchmark_out, format json) for each benchmark
executable that ran, and bench_wire.txt (bench_wire prints its figures, it is no Google
Benchmark). Each row below names its executable, the benchmark (a regular expression over
the JSON names), the figure (real_time or cpu_time in the given unit, or a counter), the
unit, the goal (the issues' bar; "baseline" for a comparison run in the same process; "-"
for none) and how several matching benchmarks are combined. Executables without output are
left out; a benchmark that was skipped says why. Exit status 0, or 2 for a usage error.
"""

import json
import math
import os
import re
import sys

# (executable, what, benchmark name regex, figure, unit, goal, combine)
# goal: (op, value) checked against the figure, "baseline" or "-"; combine: first, mean, max.
ROWS = [
    ("bench_core", "adaptive tick, kd-tree, 65k points (median)",
     r"^BM_AdaptiveTick<adit::core::KdTreeCloud>/.*_median$", "real_time", "us", ("<=", 200)),
    ("bench_core", "adaptive tick, brute force (median)",
     r"^BM_AdaptiveTick<adit::core::BruteForceCloud>/.*_median$", "real_time", "us", "baseline"),
    ("bench_core", "global view plan, 20 m x 5 m ROI (median)", r"^BM_GlobalViewPlan20x5/.*_median$",
     "real_time", "us", ("<=", 100)),
    ("bench_core", "Frechet 1000 x 1000 (median)", r"^BM_Frechet1000x1000/.*_median$", "real_time",
     "ms", ("<=", 10)),
    ("bench_core", "checksum of a 20 MB map", r"^BM_Checksum20MB$", "real_time", "ms", "-"),
    ("bench_core", "memcpy of 20 MB", r"^BM_Memcpy20MB$", "real_time", "ms", "baseline"),
    ("bench_tour_allocation", "tour (SA-TSP), mean gap to the optimum over TSPLIB",
     r"^BM_TspAnnealing/", "gap_mean_pct", "%", ("<=", 1.5), "mean"),
    ("bench_tour_allocation", "tour, worst gap of an instance", r"^BM_TspAnnealing/",
     "gap_worst_pct", "%", ("<=", 3), "max"),
    ("bench_tour_allocation", "tour, slowest instance", r"^BM_TspAnnealing/", "real_time", "ms",
     ("<=", 200), "max"),
    ("bench_tour_allocation", "tour, nearest neighbour, mean gap", r"^BM_TspNearestNeighbour/",
     "gap_mean_pct", "%", "baseline", "mean"),
    ("bench_tour_allocation", "allocate 50 x 2,000, long tasks",
     r"^BM_Allocate50x2000/long_tasks/default/", "real_time", "ms", ("<=", 1000)),
    ("bench_tour_allocation", "allocate 50 x 2,000, long tasks: makespan / lower bound",
     r"^BM_Allocate50x2000/long_tasks/default/", "ratio_to_bound", "x", "-"),
    ("bench_tour_allocation", "allocate 50 x 2,000, long tasks, before issue 16",
     r"^BM_Allocate50x2000/long_tasks/before_issue16/", "ratio_to_bound", "x", "baseline"),
    ("bench_tour_allocation", "allocate 50 x 2,000, short tasks",
     r"^BM_Allocate50x2000/short_tasks/default/", "real_time", "ms", ("<=", 1000)),
    ("bench_tour_allocation", "allocate 50 x 2,000, short tasks: makespan / lower bound",
     r"^BM_Allocate50x2000/short_tasks/default/", "ratio_to_bound", "x", "-"),
    ("bench_tour_allocation", "allocate 50 x 2,000, short tasks, before issue 16",
     r"^BM_Allocate50x2000/short_tasks/before_issue16/", "ratio_to_bound", "x", "baseline"),
    ("bench_tour_allocation", "allocate 4 x 12, per call", r"^BM_AllocateSmall/4x12/default/",
     "ms_per_call", "ms", ("<=", 10)),
    ("bench_tour_allocation", "allocate 4 x 12, worst gap to the exact optimum",
     r"^BM_AllocateSmall/4x12/default/", "gap_worst_pct", "%", ("<=", 0)),
    ("bench_tour_allocation", "allocate 6 x 30, mean gap to the best of 20 long runs",
     r"^BM_AllocateMedium/6x30/default/", "gap_mean_pct", "%", "-"),
    ("bench_mapping", "pathway graph, Jinchuan ground (real data)",
     r"^BM_GraphBuildJinchuanGround/", "real_time", "ms", "-"),
    ("bench_mapping", "pathway graph, 1 km network, ground", r"^BM_GraphBuildNetwork1km/0/",
     "real_time", "ms", "-"),
    ("bench_mapping", "ranking 20 x 2,000 over the graph", r"^BM_Ranking20x2000/", "graph_ms",
     "ms", ("<=", 100)),
    ("bench_mapping", "ranking: naive OMPL per pair / graph", r"^BM_Ranking20x2000/", "ratio",
     "x", "baseline"),
    ("bench_mapping", "OMPL across the tunnel door (median)", r"^BM_OmplTunnel/", "median_ms",
     "ms", "-"),
    ("bench_mapping", "OMPL path length / grid optimum (median)", r"^BM_OmplTunnel/",
     "length_ratio", "x", "-"),
    ("bench_storage", "progress ingest, batches of 1,000", r"^BM_ProgressIngest/1000/",
     "items_per_second", "rows/s", (">=", 50000)),
    ("bench_storage", "progress ingest, one row per transaction", r"^BM_ProgressIngest/1/",
     "items_per_second", "rows/s", "baseline"),
    ("bench_storage", "runs of a task, page of 100 (p99)", r"^BM_TaskRuns/", "p99_ms", "ms",
     ("<=", 10)),
    ("bench_storage", "series of a task, page of 1,000 (p99)", r"^BM_TaskSeriesPage/", "p99_ms",
     "ms", ("<=", 10)),
    ("bench_storage", "series of a task, one week (p99)", r"^BM_TaskSeriesWeek/", "p99_ms", "ms",
     ("<=", 10)),
    ("bench_storage", "views near a point, page of 100 (p99)", r"^BM_ViewsNearPoint/", "p99_ms",
     "ms", "-"),
    ("bench_storage", "runs of a task, 20 clients (p99)", r"^BM_ConcurrentTaskRuns/20/", "p99_ms",
     "ms", "-"),
    ("bench_storage", "views near a point, 20 clients, page of 100 (p99)",
     r"^BM_ConcurrentViewsNearPoint/20/100/", "p99_ms", "ms", "-"),
    ("bench_storage", "history database (2 M progress rows)", r"^BM_TaskRuns/", "db_MiB", "MiB",
     "-"),
    ("bench_wire", "20 MB map to 1 agent process", "map 1 udp", None, "s", ("<=", 1)),
    ("bench_wire", "20 MB map to 5 agent processes", "map 5 udp", None, "s", ("<=", 1)),
    ("bench_wire", "20 MB map to 5 agents, UDP + SHM", "map 5 shm", None, "s", "baseline"),
    ("bench_wire", "20 MB map over InMemoryBus", "map memory", None, "s", "baseline"),
    ("bench_wire", "assignment round trip (p99)", "assignment p99", None, "ms", ("<=", 20)),
    ("bench_wire", "server CPU, 50 robots' states at 10 Hz", "state cpu", None, "% of a core",
     "-"),
    ("bench_sim", "simulator, nominal, 1 robot (LiDAR + camera)", r"^BM_SimNominalOneRobot/",
     "sim_s_per_wall_s", "sim_x", "-"),
    ("bench_sim", "simulator, mine, 3 robots", r"^BM_SimMineThreeRobots/", "sim_s_per_wall_s",
     "sim_x", "-"),
    ("bench_sim", "Embree rays, LiDAR sweep", r"^BM_RaysLidarSweep$", "items_per_second",
     "rays/s", "-"),
    ("bench_sim", "OctoMap castRay", r"^BM_RaysOctomapCastRay$", "items_per_second", "rays/s",
     "baseline"),
    ("bench_agent", "agent + simulator, nominal, 1 agent", r"^BM_NominalOneAgent/", "sim_x",
     "sim_x", (">=", 10)),
    ("bench_agent", "agent tick, nominal (p99)", r"^BM_NominalOneAgent/", "tick_p99_ms", "ms", "-"),
    ("bench_agent", "3 agents on mine, a thread each", r"^BM_MineThreeAgents/1/", "sim_x", "sim_x",
     (">=", 10)),
    ("bench_agent", "3 agents on mine, one thread", r"^BM_MineThreeAgents/0/", "sim_x", "sim_x",
     "baseline"),
    ("bench_agent", "simulator alone, nominal", r"^BM_SimulatorOnly/", "sim_x", "sim_x",
     "baseline"),
    ("bench_server", "ranking 20 x 2,000, task anchors kept (CPU)", r"^Ranking/graph/0/",
     "cpu_time", "ms", ("<=", 100)),
    ("bench_server", "ranking 20 x 2,000, tasks anchored too (CPU)", r"^Ranking/graph/1/",
     "cpu_time", "ms", "-"),
    ("bench_server", "ranking 20 x 2,000, straight line (CPU)", r"^Ranking/euclidean", "cpu_time",
     "ms", "baseline"),
    ("bench_server", "mission start 50 x 2,000 to the first dispatch",
     r"^MissionStart/first_dispatch/1/", "real_time", "ms", ("<=", 1000)),
    ("bench_server", "mission start 50 x 2,000, whole plan (default search)",
     r"^MissionStart/1/2/", "real_time", "ms", "-"),
    ("bench_server", "progress 50 agents x 10 Hz, period (p99)",
     r"^ProgressIngest/coordinator/0/1/", "p99_period_ms", "ms", ("<", 100)),
    ("bench_server", "progress 50 agents x 10 Hz, rows per server CPU second",
     r"^ProgressIngest/coordinator/0/1/", "rows_per_server_cpu_s", "rows/s", "-"),
    ("bench_server", "the same rows straight into SQLite, one batch",
     r"^ProgressIngest/store/50/", "rows_per_process_cpu_s", "rows/s", "baseline"),
    ("bench_api", "GET runs of a task, 20 clients (p99)", r"^BM_TaskRuns_Http/clients:20/",
     "p99_ms", "ms", ("<=", 10)),
    ("bench_api", "GET runs of a task, 20 clients", r"^BM_TaskRuns_Http/clients:20/",
     "requests_per_s", "requests/s", "-"),
    ("bench_api", "runs of a task, 20 clients, no HTTP (p99)", r"^BM_TaskRuns_Direct/clients:20/",
     "p99_ms", "ms", "baseline"),
    ("bench_api", "GET views near a point, 20 clients (p99)", r"^BM_ViewsNear_Http/clients:20/",
     "p99_ms", "ms", ("<=", 10)),
    ("bench_api", "GET views near a point, 20 clients", r"^BM_ViewsNear_Http/clients:20/",
     "requests_per_s", "requests/s", "-"),
    ("bench_api", "views near a point, 20 clients, no HTTP (p99)",
     r"^BM_ViewsNear_Direct/clients:20/", "p99_ms", "ms", "baseline"),
    ("bench_api", "server CPU per request, views near, 20 clients",
     r"^BM_ViewsNear_Http/clients:20/", "server_cpu_ms", "ms", "-"),
]

TIME_UNITS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}

# bench_wire's lines (tests/bench/bench_wire.cpp), figure key -> (regex, group).
WIRE = [
    (re.compile(r"20 MB map to (\d) agent process\(es\) over UDP loopback( \+ SHM)?: "
                r"([\d.]+) s until all verified it( \(INCOMPLETE\))?"), None),
    (re.compile(r"baseline InMemoryBus: 20 MB map ([\d.]+) s"), "map memory"),
    (re.compile(r"assignment round trip .*p99 ([\d.]+) ms"), "assignment p99"),
    (re.compile(r"RobotState 50 robots x 10 Hz: server CPU ([\d.]+) %"), "state cpu"),
]


def wire_figures(path):
    """{key: float or None (incomplete)} from bench_wire's printed lines."""
    figures = {}
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            for regex, key in WIRE:
                m = regex.search(line)
                if not m:
                    continue
                if key is None:
                    k = "map %s %s" % (m.group(1), "shm" if m.group(2) else "udp")
                    figures[k] = None if m.group(4) else float(m.group(3))
                else:
                    figures[key] = float(m.group(1))
    return figures


def figure_of(bench, figure, unit):
    if figure in ("real_time", "cpu_time"):
        return bench[figure] * TIME_UNITS[bench.get("time_unit", "ns")] / TIME_UNITS[unit]
    value = bench.get(figure)
    return float(value) if value is not None else None


def fmt(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    a = abs(v)
    if a >= 1000:
        return "{:,.0f}".format(v)
    if a >= 100:
        return "{:.0f}".format(v)
    if a >= 10:
        return "{:.1f}".format(v)
    if a >= 0.1 or a == 0:
        return "{:.2f}".format(v)
    return "{:.3g}".format(v)


def met(goal, value):
    if not isinstance(goal, tuple) or value is None:
        return ""
    op, bar = goal
    ok = {"<=": value <= bar, "<": value < bar, ">=": value >= bar}[op]
    return "yes" if ok else "**no**"


def goal_text(goal, unit):
    if isinstance(goal, tuple):
        bar = goal[1]
        text = "{:,}".format(int(bar)) if float(bar).is_integer() else str(bar)
        return "%s %s %s" % (goal[0], text, unit)
    return goal


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        sys.stderr.write("usage: bench_table.py DIR (the folder with bench.sh's JSON)\n")
        return 2
    folder = argv[1]
    out = ["| benchmark | goal | figure | unit | met |", "|---|---|---:|---|---|"]
    for row in ROWS:
        exe, what, pattern, figure, unit, goal = row[:6]
        combine = row[6] if len(row) > 6 else "first"
        name = "`%s` %s" % (exe, what)
        if exe == "bench_wire":
            path = os.path.join(folder, "bench_wire.txt")
            if not os.path.exists(path):
                continue
            figures = wire_figures(path)
            if pattern not in figures:
                cell, value = "not reported", None
            elif figures[pattern] is None:
                cell, value = "incomplete", None
            else:
                value = figures[pattern]
                cell = fmt(value)
            out.append("| %s | %s | %s | %s | %s |" % (name, goal_text(goal, unit), cell, unit,
                                                       met(goal, value)))
            continue
        path = os.path.join(folder, exe + ".json")
        if not os.path.exists(path):
            continue
        with open(path, encoding="utf-8") as f:
            try:
                benchmarks = json.load(f).get("benchmarks", [])
            except json.JSONDecodeError as e:
                out.append("| %s | %s | unreadable JSON (%s) | %s | |" % (
                    name, goal_text(goal, unit), e, unit))
                continue
        regex = re.compile(pattern)
        matching = [b for b in benchmarks if regex.search(b.get("name", ""))]
        failed = [b for b in matching if b.get("error_occurred")]
        values = [v for v in (figure_of(b, figure, unit) for b in matching
                              if not b.get("error_occurred")) if v is not None]
        if failed and not values:
            cell, value = "skipped: " + failed[0].get("error_message", "error"), None
        elif not values:
            cell, value = "not run", None
        else:
            value = {"first": values[0], "mean": sum(values) / len(values),
                     "max": max(values)}[combine]
            cell = fmt(value)
        out.append("| %s | %s | %s | %s | %s |" % (name, goal_text(goal, unit),
                                                   cell.replace("|", "\\|"), unit,
                                                   met(goal, value)))
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
