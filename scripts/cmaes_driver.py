#!/usr/bin/python3
"""CMA-ES (Debian's python3-cmaes, the real library) over heave's evaluation interface.

    scripts/cmaes_driver.py [--seed S] [--sigma0 X] [--popsize P] -- heave evaluate --task rigid ...

Starts the evaluator given after "--", asks it for the task (info), then runs CMA-ES ask/tell:
every candidate is one noisy flap ({"op":"flap"}), the reward is maximised (CMA-ES minimises its
negative), and after each generation the distribution mean is reported ({"op":"mean"}) as the
policy CMA-ES would hand over. Stops when the flap budget is spent; restarts (same population
size, from the current mean) when CMA-ES' own stopping test fires. Protocol: docs/benchmarks.md.

Like pycma it prints a header, a line per generation (the first ten, then every --verb-disp-th) and
a summary: flaps spent, restarts, the best flap and the final mean (--quiet: the summary only).
"""
import argparse
import json
import shutil
import subprocess
import sys
import time

import numpy as np
from cmaes import CMA


class Evaluator:
    def __init__(self, command):
        if shutil.which(command[0]) is None:
            sys.exit("cmaes_driver: cannot run the evaluator '%s': no such program (heave is "
                     "<build dir>/host/heave, e.g. build/default/host/heave after "
                     "cmake --preset default && cmake --build build/default)" % command[0])
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)

    def call(self, request):
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            sys.exit("cmaes_driver: the evaluator closed its output (exit %s)" % self.proc.poll())
        reply = json.loads(line)
        if not reply.get("ok"):
            sys.exit("cmaes_driver: evaluator error: %s" % reply.get("error"))
        return reply

    def close(self):
        self.call({"op": "quit"})
        self.proc.stdin.close()
        return self.proc.wait()


def distribution_mean(opt):
    # The public property arrived in later cmaes releases; older ones keep it in _mean.
    return np.asarray(getattr(opt, "mean", None) if hasattr(opt, "mean") else opt._mean, dtype=float)


class Progress:
    """pycma-like lines: the first ten generations, then every `every`-th; a summary at the end."""

    def __init__(self, info, args):
        self.quiet, self.every, self.t0 = args.quiet, args.verb_disp, time.monotonic()
        self.generation, self.best, self.best_x, self.flaps = 0, -np.inf, None, 0
        if not self.quiet:
            print("cmaes_driver: CMA-ES (python3-cmaes) on task %s, dimension %d, budget %d flaps, seed %d, sigma0 %g"
                  % (info.get("task", "?"), int(info["dim"]), int(info["budget"]), args.seed, args.sigma0))
            print("%6s %7s %8s %13s %13s %9s %7s" % ("Iterat", "#Fevals", "restart", "gen. mean r", "best r",
                                                   "sigma", "t[m:s]"))
        sys.stdout.flush()

    def flap(self, x, reward, flaps_used):
        self.flaps = flaps_used
        if reward > self.best:
            self.best, self.best_x = reward, x

    def generation_done(self, rewards, sigma, restart):
        self.generation += 1
        if self.quiet or (self.generation > 10 and self.generation % self.every != 0):
            return
        t = time.monotonic() - self.t0
        print("%6d %7d %8d %13.6g %13.6g %9.3g %4d:%04.1f" % (self.generation, self.flaps, restart,
                                                             float(np.mean(rewards)), self.best, sigma,
                                                             t // 60, t % 60))
        sys.stdout.flush()

    def summary(self, mean, restarts, why):
        print("cmaes_driver: %s after %d flaps, %d generations, %d restart(s), %.1f s"
              % (why, self.flaps, self.generation, restarts, time.monotonic() - self.t0))
        if self.best_x is not None:
            print("best flap reward %.6g at [%s]" % (self.best, ", ".join("%.4f" % v for v in self.best_x)))
        print("final mean (the reported policy) [%s]" % ", ".join("%.4f" % v for v in mean))
        sys.stdout.flush()


def run(args):
    ev = Evaluator(args.command)
    info = ev.call({"op": "info"})
    lower, upper = np.array(info["lower"]), np.array(info["upper"])
    mean = np.array(info["x0"], dtype=float)
    left = int(info["budget"]) - int(info["flaps_used"])
    progress = Progress(info, args)
    restart = 0
    while left > 0:
        opt = CMA(mean=mean, sigma=args.sigma0, bounds=np.stack([lower, upper], axis=1),
                  seed=args.seed + 1000 * restart, population_size=args.popsize)
        while left > 0 and not opt.should_stop():
            told = []
            for _ in range(opt.population_size):
                if left == 0:
                    break
                x = np.clip(opt.ask(), lower, upper)
                reply = ev.call({"op": "flap", "x": x.tolist()})
                left = int(reply["flaps_left"])
                progress.flap(x, float(reply["reward"]), int(reply["flaps_used"]))
                told.append((x, -float(reply["reward"])))
            if len(told) < opt.population_size:
                break  # the budget ended inside a generation: no update from a partial one
            opt.tell(told)
            mean = np.clip(distribution_mean(opt), lower, upper)
            ev.call({"op": "mean", "x": mean.tolist()})
            progress.generation_done([-f for _, f in told], float(getattr(opt, "_sigma", float("nan"))), restart)
        restart += 1
    progress.summary(mean, max(0, restart - 1), "flap budget spent")
    return ev.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--sigma0", type=float, default=0.05, help="initial step size (per parameter)")
    parser.add_argument("--popsize", type=int, default=None, help="population (default: CMA-ES' 4 + 3 ln N)")
    parser.add_argument("--verb-disp", type=int, default=100, help="a progress line every N generations after "
                        "the first ten (pycma's verb_disp)")
    parser.add_argument("--quiet", action="store_true", help="the summary only, no progress lines")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- the evaluator to run (heave evaluate ...)")
    args = parser.parse_args()
    if args.command and args.command[0] == "--":
        args.command = args.command[1:]
    if not args.command:
        parser.error("give the evaluator after --, e.g. -- heave evaluate --task rigid --budget 1000")
    if args.sigma0 <= 0:
        parser.error("--sigma0 must be > 0")
    if args.popsize is not None and args.popsize < 2:
        parser.error("--popsize must be at least 2")
    if args.verb_disp < 1:
        parser.error("--verb-disp must be at least 1")
    sys.exit(run(args))


if __name__ == "__main__":
    main()
