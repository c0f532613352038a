#!/usr/bin/python3
"""Plots of a pick-and-place run from its recorded log (docs/recording.md), with matplotlib.

  plot_pick_and_place.py RUN_DIR|LOG.mcap [--sweep SWEEP_DIR] [--runs K]

RUN_DIR is an `osprey run --out` folder with a CSV log (RUN_DIR/log/) or an MCAP log
(RUN_DIR/log.mcap, `record: {format: mcap}`); a .mcap file may be given itself. An MCAP log is read
through `osprey log convert` into a temporary CSV folder: its chunks are zstd- or lz4-compressed,
and Python's standard library reads neither (the osprey binary: $OSPREY, else `osprey` on PATH,
else build/bin/osprey of this checkout).

RUN_DIR/trajectory.png   the paper's Fig. 3: desired (the reference in force at each instant) vs
                         actual base position, attitude and joint angles over time, mission phases
                         shaded.
SWEEP_DIR/tip_paths.png  the paper's Fig. 5: gripper tip paths from several starting positions,
                         one colour per start, NMPC solid and the manual baseline dashed (from an
                         `osprey scenario` output folder: runs/<variant>/<i>/log/mission.status.csv).
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PHASES = ["wait", "take_off", "approach", "grasp", "retrieve", "place", "release", "land", "done", "abort"]


def topics(log_dir):
    """{topic: (type, file)} from topics.csv."""
    out = {}
    with open(os.path.join(log_dir, "topics.csv")) as f:
        for row in csv.DictReader(f):
            out[row["topic"]] = (row["type"], os.path.join(log_dir, row["file"]))
    return out


def find_topic(tps, type_name, prefer=()):
    names = [t for t, (ty, _) in tps.items() if ty == type_name]
    for p in prefer:
        for n in names:
            if n.startswith(p + "."):
                return n
    return names[0] if names else None


def read_columns(path):
    """Header names and rows of floats (fixed-size messages)."""
    with open(path) as f:
        r = csv.reader(f)
        header = next(r)
        rows = [[float(v) if v not in ("", "nan") else math.nan for v in row] for row in r if row]
    return header, rows


def read_references(path):
    """ReferenceTrajectory rows: (stamp, start, dt, nx, nu, states [N+1][nx], controls)."""
    refs = []
    with open(path) as f:
        r = csv.reader(f)
        next(r)
        for row in r:
            if not row:
                continue
            v = [float(x) for x in row]
            stamp, start, dt, nx, nu = v[0], v[1], v[2], int(v[3]), int(v[4])
            body = v[6:]
            n = (len(body) - nx) // (nx + nu)
            states = [body[k * nx:(k + 1) * nx] for k in range(n + 1)]
            refs.append((stamp, start, dt, nx, nu, states))
    return refs


def sample_reference(ref, t):
    stamp, start, dt, nx, nu, states = ref
    f = (t - start) * 1e-9 / dt
    n = len(states) - 1
    if f <= 0:
        return states[0]
    if f >= n:
        return states[n]
    k = int(f)
    w = f - k
    return [(1 - w) * a + w * b for a, b in zip(states[k], states[k + 1])]


def euler_deg(q):
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return [math.degrees(a) for a in (roll, pitch, yaw)]


def shade_phases(ax, status_rows):
    if not status_rows:
        return
    colors = plt.cm.Pastel1.colors
    start, phase = status_rows[0][0], int(status_rows[0][1])
    for row in status_rows[1:] + [None]:
        if row is None or int(row[1]) != phase:
            end = (row[0] if row else status_rows[-1][0])
            ax.axvspan(start * 1e-9, end * 1e-9, color=colors[phase % len(colors)], alpha=0.35, lw=0)
            if row is not None:
                start, phase = row[0], int(row[1])


def osprey_binary():
    """The osprey CLI that converts MCAP logs."""
    if os.environ.get("OSPREY"):
        return os.environ["OSPREY"]
    on_path = shutil.which("osprey")
    if on_path:
        return on_path
    built = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "bin", "osprey")
    if os.access(built, os.X_OK):
        return built
    sys.exit("reading an MCAP log needs the osprey CLI: set $OSPREY or put osprey on PATH")


def mcap_to_csv(mcap_file, tmp):
    """`osprey log convert FILE TMP/log`: the CSV log folder of an MCAP log."""
    out = os.path.join(tmp, "log")
    r = subprocess.run([osprey_binary(), "log", "convert", mcap_file, out], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{mcap_file}: osprey log convert failed: {(r.stderr or r.stdout).strip()}")
    return out


def plot_trajectory(run_dir, log):
    tps = topics(log)
    actual = find_topic(tps, "osprey.msg.MultibodyState", prefer=("plant", "truth", "estimator"))
    reference = find_topic(tps, "osprey.msg.ReferenceTrajectory", prefer=("nmpc", "planner"))
    status = find_topic(tps, "osprey.msg.MissionStatus")
    if not actual or not reference:
        sys.exit(f"{run_dir}: the log needs a MultibodyState and a ReferenceTrajectory topic")
    _, rows = read_columns(tps[actual][1])
    refs = read_references(tps[reference][1])
    status_rows = read_columns(tps[status][1])[1] if status else []
    nx = len(rows[0]) - 2  # stamp, x..., valid
    n = (nx - 13) // 2
    t, act, des = [], [], []
    ri = -1
    for row in rows[:: max(1, len(rows) // 3000)]:
        stamp = row[0]
        while ri + 1 < len(refs) and refs[ri + 1][0] <= stamp:
            ri += 1
        if ri < 0:
            continue
        x = row[1:1 + nx]
        t.append(stamp * 1e-9)
        act.append(x)
        des.append(sample_reference(refs[ri], stamp))
    fig, axes = plt.subplots(3 if n else 2, 1, figsize=(10, 9 if n else 6.5), sharex=True)
    labels = ["x", "y", "z"]
    colors = ["tab:red", "tab:green", "tab:blue"]
    for i in range(3):
        axes[0].plot(t, [d[i] for d in des], "--", color=colors[i], label=f"{labels[i]} desired")
        axes[0].plot(t, [a[i] for a in act], "-", color=colors[i], label=f"{labels[i]} actual")
    axes[0].set_ylabel("base position [m]")
    axes[0].legend(ncol=3, fontsize=8)
    ea = [euler_deg(a[3:7]) for a in act]
    ed = [euler_deg(d[3:7]) for d in des]
    for i, name in enumerate(["roll", "pitch", "yaw"]):
        axes[1].plot(t, [e[i] for e in ed], "--", color=colors[i], label=f"{name} desired")
        axes[1].plot(t, [e[i] for e in ea], "-", color=colors[i], label=f"{name} actual")
    axes[1].set_ylabel("attitude [deg]")
    axes[1].legend(ncol=3, fontsize=8)
    if n:
        for j in range(n):
            c = plt.cm.tab10(j + 3)
            axes[2].plot(t, [math.degrees(d[7 + j]) for d in des], "--", color=c, label=f"joint {j + 1} desired")
            axes[2].plot(t, [math.degrees(a[7 + j]) for a in act], "-", color=c, label=f"joint {j + 1} actual")
        axes[2].set_ylabel("joint angle [deg]")
        axes[2].legend(ncol=2, fontsize=8)
    for ax in axes:
        shade_phases(ax, status_rows)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{os.path.basename(os.path.normpath(run_dir))}: desired vs actual (phases shaded)")
    fig.tight_layout()
    out = os.path.join(run_dir, "trajectory.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_tip_paths(sweep_dir, runs):
    runs_dir = os.path.join(sweep_dir, "runs")
    variants = sorted(os.listdir(runs_dir)) if os.path.isdir(runs_dir) else []
    if not variants:
        sys.exit(f"{sweep_dir}: no runs/<variant>/ folders")
    fig, (side, top) = plt.subplots(1, 2, figsize=(13, 5.5))
    styles = {v: ("-" if "nmpc" in v else "--" if "manual" in v else ":") for v in variants}
    for v in variants:
        for i in range(runs):
            path = os.path.join(runs_dir, v, str(i), "log", "mission.status.csv")
            if not os.path.exists(path):
                continue
            header, rows = read_columns(path)
            ix, ip = header.index("tip.0"), header.index("phase")
            # From the approach start to the grasp (the paper's Fig. 5).
            seg = [r for r in rows if int(r[ip]) in (2, 3)]
            if not seg:
                continue
            c = plt.cm.tab10(i % 10)
            side.plot([r[ix] for r in seg], [r[ix + 2] for r in seg], styles[v], color=c,
                      label=f"{v} start {i}")
            top.plot([r[ix] for r in seg], [r[ix + 1] for r in seg], styles[v], color=c)
            side.plot(seg[0][ix], seg[0][ix + 2], "o", color=c, ms=4)
            io = header.index("object.0")
            side.plot(seg[-1][io], seg[-1][io + 2], "k*", ms=9)
            top.plot(seg[-1][io], seg[-1][io + 1], "k*", ms=9)
    side.set_xlabel("x [m]")
    side.set_ylabel("z [m]")
    side.set_title("tip paths, side view (solid: NMPC, dashed: manual; * object)")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view")
    for ax in (side, top):
        ax.grid(alpha=0.3)
        ax.set_aspect("equal", adjustable="datalim")
    side.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    out = os.path.join(sweep_dir, "tip_paths.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", nargs="?", help="an `osprey run --out` folder")
    p.add_argument("--sweep", help="an `osprey scenario` output folder for the tip-path figure")
    p.add_argument("--runs", type=int, default=5, help="starts per variant in the tip-path figure")
    a = p.parse_args()
    if not a.run_dir and not a.sweep:
        p.error("give RUN_DIR and/or --sweep SWEEP_DIR")
    if a.run_dir:
        run_dir, mcap_file = a.run_dir, None
        if os.path.isfile(a.run_dir) and a.run_dir.endswith(".mcap"):
            run_dir, mcap_file = os.path.dirname(os.path.abspath(a.run_dir)), a.run_dir
        elif not os.path.isdir(os.path.join(a.run_dir, "log")) and os.path.isfile(os.path.join(a.run_dir, "log.mcap")):
            mcap_file = os.path.join(a.run_dir, "log.mcap")
        elif not os.path.isdir(os.path.join(a.run_dir, "log")):
            sys.exit(f"{a.run_dir}: not a run folder (no log/ nor log.mcap); expected the --out folder of osprey run")
        if mcap_file:
            with tempfile.TemporaryDirectory(prefix="osprey_plot_") as tmp:
                print("wrote", plot_trajectory(run_dir, mcap_to_csv(mcap_file, tmp)))
        else:
            print("wrote", plot_trajectory(run_dir, os.path.join(run_dir, "log")))
    if a.sweep:
        print("wrote", plot_tip_paths(a.sweep, a.runs))


if __name__ == "__main__":
    main()
