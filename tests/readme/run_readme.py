#!/usr/bin/env python3
"""Runs every ```sh command block of README.md, so the README cannot drift from the code.

Each block runs line by line in a scratch directory that looks like the repository root to
the commands (build/ and scripts/ link to the real ones; assets/ is a fresh folder, so a
command that rewrites a shipped asset writes a scratch copy). A real throwmap-server runs on a
free loopback port with a scratch data directory: the README's 127.0.0.1:8080 is rewritten to
it, and the placeholders JOB_ID, SRM_ID, PLAN_ID and SIM_ID are filled from the answers of the
lines that created them. A line passes when it exits 0 (curl runs with --fail-with-body, so
an HTTP error fails it), prints valid JSON when it prints JSON, and leaves a non-empty file
(or a directory holding one) for every --out / --csv / -o it names.

A block preceded by `<!-- readme-test: skip: REASON -->` is not run (the reason is printed);
`<!-- readme-test: env NAME=VALUE ... -->` runs it with those environment variables.

Usage: run_readme.py --readme README.md --source-dir DIR --build-dir DIR [--keep]
"""
import argparse
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

PLACEHOLDERS = ("JOB_ID", "SRM_ID", "PLAN_ID", "SIM_ID")
README_ADDRESS = "127.0.0.1:8080"


def blocks(readme_text):
    """(line number, directive, lines) of every ```sh block."""
    lines = readme_text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        if lines[i].strip() == "```sh":
            directive = ""
            j = i - 1
            while j >= 0 and not lines[j].strip():
                j -= 1
            m = re.match(r"<!--\s*readme-test:\s*(.*?)\s*-->", lines[j].strip()) if j >= 0 else None
            if m:
                directive = m.group(1)
            body = []
            k = i + 1
            while k < len(lines) and lines[k].strip() != "```":
                body.append((k + 1, lines[k]))
                k += 1
            if k == len(lines):
                raise SystemExit(f"README line {i + 1}: unterminated code block")
            out.append((i + 1, directive, body))
            i = k
        i += 1
    return out


def commands(body):
    """Join continuation lines; drop blank and comment-only lines."""
    cmds, buf, start = [], "", None
    for n, line in body:
        if start is None:
            start = n
        if line.rstrip().endswith("\\"):
            buf += line.rstrip()[:-1] + " "
            continue
        buf += line
        if buf.strip() and not buf.strip().startswith("#"):
            cmds.append((start, buf.strip()))
        buf, start = "", None
    return cmds


def http_json(base, path, timeout=30):
    with urllib.request.urlopen(f"http://{base}{path}", timeout=timeout) as r:
        return json.loads(r.read())


def wait_job(base, job_id, limit_s):
    deadline = time.monotonic() + limit_s
    while True:
        job = http_json(base, f"/api/jobs/{job_id}")
        if job.get("state") in ("done", "failed", "cancelled"):
            return job
        if time.monotonic() > deadline:
            raise RuntimeError(f"job {job_id} still {job.get('state')} after {limit_s} s")
        time.sleep(0.5)


class Server:
    def __init__(self, binary, work):
        self.data = os.path.join(work, "server-data")
        port_file = os.path.join(work, "server.port")
        self.log = open(os.path.join(work, "server.log"), "w")
        self.proc = subprocess.Popen(
            [binary, "--host", "127.0.0.1", "--port", "0", "--port-file", port_file, "--data-dir", self.data],
            stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + 180
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            if self.proc.poll() is not None:
                raise RuntimeError(f"throwmap-server exited {self.proc.returncode}: see {self.log.name}")
            if time.monotonic() > deadline:
                raise RuntimeError("throwmap-server did not listen within 180 s")
            time.sleep(0.1)
        self.address = f"127.0.0.1:{int(open(port_file).read())}"

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def output_files(cmd):
    try:
        words = shlex.split(cmd, comments=True)
    except ValueError:
        return []
    files = []
    for flag, value in zip(words, words[1:]):
        if flag in ("--out", "--csv", "-o") and value not in ("-", "/dev/stdout"):
            files.append(value)
    return files


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--readme", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--line-timeout", type=int, default=900)
    ap.add_argument("--keep", action="store_true", help="keep the scratch directory")
    a = ap.parse_args()

    server_bin = os.path.join(a.build_dir, "server", "throwmap-server")
    work = tempfile.mkdtemp(prefix="throwmap_readme_")
    os.symlink(os.path.abspath(a.build_dir), os.path.join(work, "build"))
    os.symlink(os.path.join(os.path.abspath(a.source_dir), "scripts"), os.path.join(work, "scripts"))
    os.makedirs(os.path.join(work, "assets", "hubo_khr4"))
    server = Server(server_bin, work)
    print(f"readme: scratch {work}, server {server.address}", flush=True)
    ids = {}
    assigned = []  # VAR=value lines seen so far, replayed before every command
    passed = failed = skipped = 0
    try:
        for fence_line, directive, body in blocks(open(a.readme).read()):
            if directive.startswith("skip"):
                print(f"readme: block at line {fence_line} not run ({directive})", flush=True)
                skipped += 1
                continue
            env = dict(os.environ)
            if directive.startswith("env "):
                for kv in shlex.split(directive[4:]):
                    k, _, v = kv.partition("=")
                    env[k] = v
            elif directive:
                raise SystemExit(f"README line {fence_line}: unknown readme-test directive '{directive}'")
            for line_no, cmd in commands(body):
                cmd = cmd.replace(README_ADDRESS, server.address)
                missing = [p for p in PLACEHOLDERS if p in cmd and p not in ids]
                if missing:
                    print(f"FAIL README line {line_no}: {cmd}\n  {', '.join(missing)} not known from an earlier line")
                    failed += 1
                    continue
                for p in PLACEHOLDERS:
                    if p in ids:
                        cmd = re.sub(rf"\b{p}\b", ids[p], cmd)
                if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*=\S+", cmd):
                    assigned.append(cmd)
                    continue
                script = "\n".join([
                    "set -o pipefail",
                    # An HTTP error status fails the line (the body is still printed).
                    'curl() { command curl --fail-with-body --max-time 900 "$@"; }',
                    *assigned, cmd])
                t0 = time.monotonic()
                try:
                    r = subprocess.run(["bash", "-c", script], cwd=work, env=env, capture_output=True, text=True,
                                       timeout=a.line_timeout)
                    rc, out, err = r.returncode, r.stdout, r.stderr
                except subprocess.TimeoutExpired:
                    rc, out, err = "timeout", "", f"ran past {a.line_timeout} s"
                dt = time.monotonic() - t0
                problems = []
                if rc != 0:
                    problems.append(f"exit {rc}")
                data = None
                if out.lstrip().startswith(("{", "[")):
                    try:
                        data = json.loads(out)
                    except ValueError as e:
                        problems.append(f"stdout is not valid JSON ({e})")
                for f in output_files(cmd):
                    p = os.path.join(work, f)
                    # A directory output (throwmap sweep --out DIR) passes when it holds a non-empty file.
                    if os.path.isdir(p):
                        if not any(e.is_file() and e.stat().st_size > 0 for e in os.scandir(p)):
                            problems.append(f"empty output directory {f}")
                    elif not os.path.isfile(p) or os.path.getsize(p) == 0:
                        problems.append(f"no output file {f}")
                # Ids from the answers, for the placeholders of the lines below.
                if rc == 0 and isinstance(data, dict) and "id" in data:
                    m = re.search(r"/api/(srm|plans|simulations)\b(?![/\w])", cmd)
                    if m and "-d" in shlex.split(cmd):
                        kind = m.group(1)
                        if kind == "srm":
                            ids["JOB_ID"] = ids["SRM_ID"] = data["id"]
                            job = wait_job(server.address, data["id"], a.line_timeout)
                            if job["state"] != "done":
                                problems.append(f"the map job ended {job['state']}: {job.get('error')}")
                        elif kind == "plans":
                            ids["PLAN_ID"] = data["id"]
                        else:
                            ids["SIM_ID"] = data["id"]
                            if data.get("state") not in (None, "done"):
                                job = wait_job(server.address, data["id"], a.line_timeout)
                                if job["state"] != "done":
                                    problems.append(f"the simulation job ended {job['state']}: {job.get('error')}")
                if problems:
                    failed += 1
                    print(f"FAIL README line {line_no} ({dt:.1f} s): {cmd}\n  {'; '.join(problems)}\n"
                          f"  stdout: {out[:1500]}\n  stderr: {err[-1500:]}", flush=True)
                else:
                    passed += 1
                    print(f"ok   README line {line_no} ({dt:.1f} s): {cmd}", flush=True)
    finally:
        server.stop()
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    print(f"readme: {skipped} blocks not run")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
