#!/usr/bin/env python3
"""Soak benchmark of long runs (docs/benchmarks.md, "Long runs").

  bench/learn/soak.py demo     --bin BUILD --flaps 1000000 --out DIR
  bench/learn/soak.py lockstep --bin BUILD --flaps 86400   --out DIR

demo: `heave demo` in one process. lockstep: heave-sim, heave-rig (lockstep clock, --raw) and
heave learn over LCM in a private network namespace (ttl=0, multicast routed over lo only).

Every second it reads how many flaps flaps.csv holds, each process's resident set (VmRSS), the
checkpoint's size and the run directory's files; it prints one row per --block flaps: flaps per
wall second over the block, RSS of each process, checkpoint and log sizes. At the end it checks
trials.csv and flaps.csv for lost or doubled rows and writes DIR/soak.csv.
"""
import argparse
import csv
import os
import signal
import subprocess
import sys
import time

URL = "udpm://239.255.76.67:7667?ttl=0"
POLL_S = 1.0


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


class LineCounter:
    """Counts the rows of a growing CSV without rereading it (reads only the new bytes)."""

    def __init__(self, path):
        self.path, self.offset, self.lines = path, 0, 0

    def count(self):
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except OSError:
            return 0
        self.offset += len(chunk)
        self.lines += chunk.count(b"\n")
        return max(self.lines - 1, 0)  # the header


def cpu_s(pid):
    """User + system CPU seconds of a process (robust to a shared, loaded machine)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def size(path):
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def in_namespace(argv):
    """Re-runs this script in a private network namespace with multicast routed over lo."""
    if os.environ.get("HEAVE_SOAK_NETNS"):
        subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
        subprocess.run(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)
        return
    env = dict(os.environ, HEAVE_SOAK_NETNS="1")
    os.execvpe("unshare", ["unshare", "-n", sys.executable] + argv, env)


def write_key(path):
    """A fresh HMAC key (hex, mode 600): the soak runs signed, as a rig does (docs/hardening.md)."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(os.urandom(32).hex() + "\n")


def start_lockstep(args, run):
    bus = f"unix:@heave-soak-{os.getpid()}"
    key = os.path.join(args.out, "soak.key")
    write_key(key)
    logs = {n: open(os.path.join(args.out, n + ".log"), "w") for n in ("sim", "rig", "learn")}
    sim = subprocess.Popen([os.path.join(args.bin, "sim/heave-sim"), "--bus", bus, "--seed", "3"],
                           stdout=logs["sim"], stderr=subprocess.STDOUT)
    time.sleep(1.0)
    rig = subprocess.Popen([os.path.join(args.bin, "firmware/heave-rig"), "--config", args.rig_config,
                            "--bus", bus, "--lcm-url", URL, "--clock", "lockstep", "--wait-policy",
                            "--no-mlock", "--key-file", key] + ([] if args.no_raw else ["--raw"]), stdout=logs["rig"], stderr=subprocess.STDOUT)
    time.sleep(1.0)
    learn = subprocess.Popen([os.path.join(args.bin, "host/heave"), "learn", "--config", args.learn_config,
                              "--lcm-url", URL, "--out", run,
                              "--flaps", str(args.flaps), "--key-file", key], stdout=logs["learn"], stderr=subprocess.STDOUT)
    return {"learn": learn, "rig": rig, "sim": sim}


def start_demo(args, run):
    log = open(os.path.join(args.out, "demo.log"), "w")
    demo = subprocess.Popen([os.path.join(args.bin, "host/heave"), "demo", "--seed", "7", "--no-plot",
                             "--flaps", str(args.flaps), "--out", run], stdout=log, stderr=subprocess.STDOUT)
    return {"demo": demo}


def check_rows(run):
    """Lost or doubled trials: trials.csv numbers its rows 1..n, flaps.csv its flaps 1..n."""
    problems = []
    for name, col in (("trials.csv", "trial"), ("flaps.csv", "flap")):
        with open(os.path.join(run, name)) as f:
            rows = csv.DictReader(f)
            prev = 0
            for row in rows:
                if row.get("use") == "priming":
                    continue
                n = int(row[col])
                if n != prev + 1:
                    problems.append(f"{name}: {col} {n} after {prev}")
                    if len(problems) > 5:
                        return problems
                prev = n
    return problems


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=["demo", "lockstep"])
    p.add_argument("--bin", required=True, help="build directory (e.g. build/release)")
    p.add_argument("--flaps", type=int, required=True)
    p.add_argument("--block", type=int, default=10000, help="flaps per reported block")
    p.add_argument("--out", required=True, help="work directory (created; the run is DIR/run)")
    here = os.path.dirname(os.path.abspath(__file__))
    p.add_argument("--rig-config", default=os.path.join(here, "../../firmware/config/rig.toml"))
    p.add_argument("--learn-config", default=os.path.join(here, "../../host/config/learn.toml"))
    p.add_argument("--no-raw", action="store_true", help="lockstep: the rig publishes no HEAVE_RAW")
    p.add_argument("--max-wall-s", type=float, default=0.0,
                   help="stop the run (SIGINT, a clean stop) after this long and report the blocks done")
    args = p.parse_args()
    if args.flaps < 1 or args.block < 1:
        p.error(f"--flaps {args.flaps} and --block {args.block}: expected positive counts")
    args.out = os.path.abspath(args.out)
    args.bin = os.path.abspath(args.bin)
    args.rig_config = os.path.abspath(args.rig_config)
    args.learn_config = os.path.abspath(args.learn_config)
    if args.mode == "lockstep":
        in_namespace(sys.argv)
    os.makedirs(args.out, exist_ok=False if not os.environ.get("HEAVE_SOAK_NETNS") else True)
    run = os.path.join(args.out, "run")
    procs = start_lockstep(args, run) if args.mode == "lockstep" else start_demo(args, run)
    main_proc = procs.get("learn") or procs["demo"]
    flaps = LineCounter(os.path.join(run, "flaps.csv"))
    t0 = time.monotonic()
    rows, next_block, block_t, block_f, block_cpu = [], args.block, t0, 0, {}
    stopped_early = False
    print("| flaps | wall s | flaps/s in block | " + " | ".join(f"CPU {n} ms/flap" for n in procs) + " | " +
          " | ".join(f"RSS {n} MiB" for n in procs) + " | checkpoint B | events.lcmlog MiB | flaps.csv MiB | session.log KiB |",
          flush=True)
    print("|" + "---|" * (7 + 2 * len(procs)), flush=True)
    while True:
        done = main_proc.poll() is not None
        n = flaps.count()
        now = time.monotonic()
        while n >= next_block or (done and n > block_f + args.block // 10):
            at = min(n, next_block)
            row = {"flaps": at, "wall_s": round(now - t0, 1),
                   "flaps_per_s": round((at - block_f) / max(now - block_t, 1e-9), 1)}
            for name, proc in procs.items():
                cpu = cpu_s(proc.pid)  # 0 once the process has exited and was reaped
                used = cpu - block_cpu.get(name, 0.0)
                row[f"cpu_ms_per_flap_{name}"] = round(1000.0 * used / max(at - block_f, 1), 3) if cpu > 0 else ""
                block_cpu[name] = cpu
            for name, proc in procs.items():
                row[f"rss_{name}_mib"] = round(rss_kib(proc.pid) / 1024.0, 1)
            row["checkpoint_bytes"] = size(os.path.join(run, "checkpoint.toml"))
            row["events_mib"] = round(size(os.path.join(run, "events.lcmlog")) / 2**20, 1)
            row["flaps_csv_mib"] = round(size(os.path.join(run, "flaps.csv")) / 2**20, 1)
            row["session_log_kib"] = round(size(os.path.join(run, "session.log")) / 2**10, 1)
            rows.append(row)
            print("| " + " | ".join(str(v) for v in row.values()) + " |", flush=True)
            block_t, block_f, next_block = now, at, next_block + args.block
            if at == n:
                break
        if done:
            break
        if args.max_wall_s > 0 and now - t0 > args.max_wall_s and not stopped_early:
            print(f"soak: --max-wall-s {args.max_wall_s:.0f} reached at {n} flaps: stopping the run (SIGINT)",
                  flush=True)
            main_proc.send_signal(signal.SIGINT)
            stopped_early = True
        time.sleep(POLL_S)
    for name, proc in procs.items():
        if proc is not main_proc:
            proc.terminate()
    for proc in procs.values():
        proc.wait(timeout=60)
    with open(os.path.join(args.out, "soak.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["flaps"])
        w.writeheader()
        w.writerows(rows)
    problems = check_rows(run)
    code = main_proc.returncode
    if stopped_early:
        print(f"soak: stopped early by --max-wall-s; heave exited {code}", flush=True)
        code = 0
    print(f"soak: {args.mode}, {flaps.count()} flaps in {time.monotonic() - t0:.0f} s; exit {code}; "
          f"{'no lost or doubled rows' if not problems else 'ROWS: ' + '; '.join(problems)}", flush=True)
    sys.exit(0 if code == 0 and not problems else 1)


if __name__ == "__main__":
    main()
