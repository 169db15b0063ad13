"""The C example's answers equal the CLI's: `python3 examples/c/compare_with_cli.py MAP QUERY_C COMPLY`.

Makes wrenches around block_tracking's line contact (the README's wrench), near it and far from
every state, asks the C example for all of them at once (`QUERY_C MAP --wrenches FILE`) and
`COMPLY query MAP --wrench ... --json` for each, and fails on the first difference: the same
keys, the same states and commands, the same numbers to the last bit (C prints 17 significant
digits, which read back as the same double).
"""

import json
import random
import subprocess
import sys
import tempfile


def main(map_path, query_c, comply_bin, n=120):
    rng = random.Random(5)
    base = [0.0, 0.0, 9.32, 0.0, 0.126, 0.0]
    wrenches = []
    for i in range(n):
        spread = 0.5 if i % 4 else 40.0
        wrenches.append([b + rng.uniform(-spread, spread) * (1.0 if k < 3 else 0.02) for k, b in enumerate(base)])
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        for w in wrenches:
            f.write(" ".join(repr(x) for x in w) + "\n")
        name = f.name
    out = subprocess.run([query_c, map_path, "--wrenches", name], capture_output=True, text=True, check=True)
    c_answers = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(c_answers) == len(wrenches), f"{len(c_answers)} answers to {len(wrenches)} wrenches"
    found = 0
    for w, c in zip(wrenches, c_answers):
        cli = subprocess.run(
            [comply_bin, "query", map_path, "--wrench", ",".join(repr(x) for x in w), "--json"],
            capture_output=True, text=True, check=True,
        )
        want = json.loads(cli.stdout)
        if c != want:
            print(f"wrench {w}:\n  C   {c}\n  CLI {want}", file=sys.stderr)
            print(f"0 passed, 1 failed")
            return 1
        found += want["state"] is not None
    assert 0 < found < len(wrenches), f"{found} of {len(wrenches)} found: the wrenches should hit and miss"
    print(f"C example = CLI on {len(wrenches)} wrenches ({found} with a state)")
    print(f"{len(wrenches)} passed, 0 failed")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
