#!/usr/bin/python3
"""heave evaluate's JSON-lines protocol: info, flap (with repeat), mean, quit, the budget, and a
clear error (naming what was wrong) for every bad request, after which the service keeps serving."""
import json
import subprocess
import sys
import tempfile

heave = sys.argv[1]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


with tempfile.NamedTemporaryFile(suffix=".csv") as trace:
    p = subprocess.Popen([heave, "evaluate", "--task", "bowl", "--budget", "5", "--seed", "3",
                          "--trace", trace.name, "--trace-every", "1"],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)

    def call(line):
        p.stdin.write(line + "\n")
        p.stdin.flush()
        return json.loads(p.stdout.readline())

    info = call('{"op":"info"}')
    check(info["ok"] and info["dim"] == 5 and info["budget"] == 5 and info["maximise"], "info: %s" % info)
    x0 = info["x0"]
    r = call(json.dumps({"op": "flap", "x": x0}))
    check(r["ok"] and r["flaps_used"] == 1 and r["flaps_left"] == 4, "flap: %s" % r)
    check(abs(r["reward"]) < 0.2, "bowl reward at the start is 0 + noise: %s" % r)
    r = call(json.dumps({"op": "flap", "x": x0, "repeat": 2}))
    check(r["ok"] and len(r["rewards"]) == 2 and r["flaps_used"] == 3, "repeat: %s" % r)
    check(r["rewards"][0] != r["rewards"][1], "two flaps draw fresh noise: %s" % r)
    check(abs(r["reward"] - sum(r["rewards"]) / 2) < 1e-12, "reward is the mean of repeats: %s" % r)
    bad = [
        ("not json", "not a JSON object"),
        ('[1,2]', "expected an object with \"op\""),
        ('{"op":"jump"}', "unknown op \"jump\""),
        ('{"op":"flap"}', "missing \"x\""),
        ('{"op":"flap","x":[1,2]}', "array of 5 numbers"),
        ('{"op":"flap","x":[1,"a",0,0,0]}', "\"x\"[1] is not a number"),
        ('{"op":"flap","x":[1,0,0,0,9]}', "\"x\"[4] = 9.000000 is outside [-1.500000, 1.500000]"),
        (json.dumps({"op": "flap", "x": x0, "repeat": 0}), "\"repeat\" must be an integer >= 1"),
        (json.dumps({"op": "flap", "x": x0, "repeat": 3}), "budget exhausted: 2 of 5 flaps left, 3 asked"),
    ]
    for line, message in bad:
        r = call(line)
        check(not r["ok"] and message in r.get("error", ""), "%s -> %s (want %r)" % (line, r, message))
    check(call(json.dumps({"op": "mean", "x": x0}))["ok"], "mean")
    r = call(json.dumps({"op": "flap", "x": x0, "repeat": 2}))
    check(r["ok"] and r["flaps_left"] == 0, "the last two flaps of the budget: %s" % r)
    r = call(json.dumps({"op": "flap", "x": x0}))
    check(not r["ok"] and "budget exhausted" in r["error"], "over budget: %s" % r)
    r = call('{"op":"quit"}')
    check(r["ok"] and r["flaps_used"] == 5, "quit: %s" % r)
    check(p.wait(timeout=10) == 0, "exit 0 after quit")
    rows = open(trace.name).read().split()
    check(rows[0] == "flaps,fraction" and rows[1].startswith("0,") and rows[-1].startswith("5,"),
          "trace from 0 to 5 flaps: %s" % rows)

# Usage errors exit 2 and name the flag.
u = subprocess.run([heave, "evaluate", "--task", "wobbly"], capture_output=True, text=True, stdin=subprocess.DEVNULL)
check(u.returncode == 2 and "--task: unknown task 'wobbly'" in u.stderr, "bad task: %s %s" % (u.returncode, u.stderr))
u = subprocess.run([heave, "evaluate", "--budget", "0"], capture_output=True, text=True, stdin=subprocess.DEVNULL)
check(u.returncode == 2 and "--budget" in u.stderr, "bad budget: %s" % u.stderr)
sys.exit(1 if failures else 0)
