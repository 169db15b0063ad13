#!/usr/bin/env python3
"""Rebuilds fuzz/corpus/report_reader and fuzz/corpus/merge_reports after a change of the report
format (comply-report/N).

    cargo build --release && python3 fuzz/regenerate_report_corpus.py

Small reports of block_tracking (300 samples, keep = 2): a whole run's sample report, a build
report (with signatures and the map's summary) and three shards of one run; for merging, shard
sets joined by the separator that fuzz/fuzz_targets/report_common.rs splits at: two shards, all
three (a whole run), and one shard twice (an overlap). tests/report_corpus.rs replays them.
"""
import os, subprocess, tempfile

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
binary = os.path.join(root, "target", "release", "comply")
reader = os.path.join(root, "fuzz", "corpus", "report_reader")
merging = os.path.join(root, "fuzz", "corpus", "merge_reports")
SEPARATOR = b"\n#next-report#\n"
task = open(os.path.join(root, "tasks", "block_tracking.toml")).read()
task = task.replace("keep = 64", "keep = 2", 1)
assert "keep = 2" in task


def run(*args):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "block_tracking.toml")
        open(path, "w").write(task)
        out = os.path.join(d, "report.json")
        subprocess.run([binary, *args[:1], path, "--samples", "300", "--backend", "cpu",
                        *args[1:], "--report", out], check=True, capture_output=True)
        return open(out, "rb").read()


def write(folder, name, data):
    os.makedirs(folder, exist_ok=True)
    open(os.path.join(folder, name), "wb").write(data)


shards = [run("sample", "--shard", f"{k}/3") for k in range(3)]
write(reader, "whole_run.json", run("sample"))
write(reader, "build.json", run("build", "--out", "/dev/null"))
write(reader, "shard_1_of_3.json", shards[1])
write(merging, "two_shards.txt", SEPARATOR.join(shards[:2]))
write(merging, "three_shards.txt", SEPARATOR.join(shards))
write(merging, "a_shard_twice.txt", SEPARATOR.join([shards[0], shards[0]]))
