#!/usr/bin/env python3
"""deploy/docker-compose.yml flown under a real container engine (podman and podman-compose from
Debian's archive), on the compose file's own internal bridge network.

    compose_flight_test.py images SOURCE_DIR BIN_DIR              # the runtime image from BIN_DIR (CTest fixture)
    compose_flight_test.py fly SOURCE_DIR BIN_DIR CASE [--seed S]  # one flight; CASE: cyclonedds | fastdds | mixed | killed-nmpc

A flight: `podman-compose up -d`, the recorder ends by itself once the plant's last state is
recorded (`fgctl record --until-flight-ends`), `podman-compose down`; then `fgctl report` on the
recorded file and the independent checks: 0 violations, every target reached within the report's
tolerance, every step with a command. cyclonedds and fastdds fly with DDS Security (a keystore made
for the test); mixed flies without it (the vendors' secure handshakes do not interoperate:
docs/SECURITY.md). killed-nmpc: the nmpc container's process is killed with SIGKILL at a random time
2-12 s into the flight (the seed is printed; --seed repeats it); the flight must go on (fallback, degraded
mode), the engine must start the container again by the compose file's restart policy, and the
record must show the NMPC's answers after the steps flown without it.

Exit 77 (CTest: skipped) when no container engine can run here, with the reason.
"""
import argparse
import datetime
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

IMAGE = "localhost/fgnmpc-ci:latest"
FLIGHT_TIMEOUT_S = 240  # compose up to the recorder's end; the flight itself is 25 s
SKIP = 77


def fail(message):
    print(f"compose_flight_test: FAILED: {message}", file=sys.stderr)
    sys.exit(1)


def run(cmd, env=None, check=True, capture=True, timeout=None):
    result = subprocess.run(cmd, env=env, text=True, capture_output=capture, timeout=timeout)
    if check and result.returncode != 0:
        fail(f"{' '.join(cmd)} exited {result.returncode}:\n{(result.stderr or '')[-3000:]}")
    return result


def engine_or_skip(env):
    for tool in ("podman", "podman-compose"):
        if shutil.which(tool) is None:
            print(f"compose_flight_test: skipped: {tool} is not installed (bash scripts/setup.sh installs it)")
            sys.exit(SKIP)
    info = run(["podman", "info", "--format", "{{.Host.OCIRuntime.Name}}"], env=env, check=False)
    if info.returncode != 0:
        print(f"compose_flight_test: skipped: podman cannot run here: {info.stderr.strip()[-500:]}")
        sys.exit(SKIP)
    probe = run(["podman", "run", "--rm", "--network", "none", IMAGE, "true"], env=env, check=False)
    if probe.returncode != 0:
        print(f"compose_flight_test: skipped: podman cannot start a container here: {probe.stderr.strip()[-500:]}")
        sys.exit(SKIP)


def images(source, bin_dir):
    env = dict(os.environ, CONTAINERS_CONF=os.path.join(source, "deploy/podman/containers.conf"), FG_BIN_DIR=bin_dir)
    started = time.monotonic()
    result = run(["bash", os.path.join(source, "scripts/container_images.sh"), "runtime", IMAGE], env=env, check=False)
    sys.stderr.write(result.stderr)
    if result.returncode != 0:
        fail("the runtime image could not be made")
    print(f"compose_flight_test: {IMAGE} ready in {time.monotonic() - started:.1f} s")


CASES = {
    # case: (vendors of plant, perception, governor, nmpc, fgctl's recorder and mission; secure)
    "cyclonedds": (["cyclonedds"] * 5, True),
    "fastdds": (["fastdds"] * 5, True),
    "mixed": (["cyclonedds", "fastdds", "cyclonedds", "fastdds", "fastdds"], False),
    "killed-nmpc": (["cyclonedds"] * 5, True),
}
DOMAINS = {"cyclonedds": 161, "fastdds": 162, "mixed": 163, "killed-nmpc": 164}


def first_step_after(plant_log, up_started_wall):
    """When the plant began its steps (its "realtime, N steps" line, UTC time of day), in seconds
    after up began; None before that line."""
    for line in plant_log.splitlines():
        if " steps of " in line and "realtime" in line:
            try:
                hours, minutes, seconds = line.split()[0].split(":")
            except ValueError:
                continue
            day = up_started_wall - up_started_wall % 86400
            at = day + int(hours) * 3600 + int(minutes) * 60 + float(seconds)
            if at < up_started_wall - 43200:
                at += 86400  # past midnight
            return at - up_started_wall
    return None


def container(project, service):
    return f"{project}_{service}_1"


FIRST_STEP_TIMEOUT_S = 60


def seconds_after(podman_time, wall):
    """podman's "2026-12-24 02:10:42.430193317 +0000 UTC" as "X.Y s" after the epoch time `wall`."""
    try:
        day, clock, offset = podman_time.split()[:3]
        whole, _, fraction = clock.partition(".")
        at = datetime.datetime.strptime(f"{day} {whole} {offset}", "%Y-%m-%d %H:%M:%S %z").timestamp()
        return f"{at + float('0.' + (fraction or '0')) - wall:.1f} s"
    except ValueError:
        return f"(unknown: '{podman_time}')"


def wait_for_first_step(project, env, up_started_wall):
    """Polls the plant's log until its first step; when that was, in seconds after up began, or None."""
    for _ in range(int(FIRST_STEP_TIMEOUT_S / 0.2)):
        out = run(["podman", "logs", container(project, "plant")], env=env, check=False)
        first_step = first_step_after(out.stdout + out.stderr, up_started_wall)
        if first_step is not None:
            return first_step
        time.sleep(0.2)
    return None


def fly(source, bin_dir, case, seed):
    vendors, secure = CASES[case]
    compose_file = os.path.join(source, "deploy/docker-compose.yml")
    work = tempfile.mkdtemp(prefix=f"fg-compose-{case}-")
    record_dir = os.path.join(work, "record")
    os.makedirs(record_dir)
    keystore = os.path.join(work, "keystore")
    project = f"fgct{os.getpid()}"
    env = dict(os.environ,
               CONTAINERS_CONF=os.path.join(source, "deploy/podman/containers.conf"),
               FG_IMAGE=IMAGE, FG_DOMAIN=str(DOMAINS[case]), FG_RECORD_DIR=record_dir, FG_KEYSTORE_DIR=keystore,
               FG_PLANT_VENDOR=vendors[0], FG_PERCEPTION_VENDOR=vendors[1], FG_GOVERNOR_VENDOR=vendors[2],
               FG_NMPC_VENDOR=vendors[3], FG_CTL_VENDOR=vendors[4])
    engine_or_skip(env)
    if secure:
        run([os.path.join(bin_dir, "fgctl"), "security", "create-keystore", keystore], env=env)
    else:
        os.makedirs(keystore)
        env["FG_CONTAINER_KEYSTORE"] = ""
    compose = ["podman-compose", "-p", project, "-f", compose_file]
    print(f"compose_flight_test: {case}: vendors {vendors}, DDS Security {'on' if secure else 'off'}, "
          f"domain {DOMAINS[case]}, project {project}", flush=True)
    up_started = time.monotonic()
    up_started_wall = time.time()
    try:
        run(compose + ["up", "-d", "--no-build"], env=env, timeout=120)
        up_s = time.monotonic() - up_started
        killed_at = None
        if case == "killed-nmpc":
            # The kill comes 2-12 s into the 25 s flight, so that the engine's restart and the
            # new process's DDS Security handshakes (some seconds under load) end before it does.
            first_step = wait_for_first_step(project, env, up_started_wall)
            if first_step is None:
                fail(f"the plant did not begin its steps within {FIRST_STEP_TIMEOUT_S} s of up")
            delay = random.Random(seed).uniform(2.0, 12.0)
            time.sleep(max(0.0, up_started + first_step + delay - time.monotonic()))
            pid = run(["podman", "inspect", "-f", "{{.State.Pid}}", container(project, "nmpc")], env=env).stdout.strip()
            if not pid.isdigit() or pid == "0":
                fail(f"the nmpc container is not running {delay:.1f} s after up (pid '{pid}')")
            os.kill(int(pid), 9)  # SIGKILL of the container's process: a crash, which the restart policy answers
            killed_at = time.monotonic() - up_started
            killed_wall = time.time()
            print(f"compose_flight_test: SIGKILL to the nmpc container's process (pid {pid}) {killed_at:.1f} s after "
                  f"up began, {killed_at - first_step:.1f} s into the flight (seed {seed}; --seed {seed} repeats it)", flush=True)
        waited = run(["timeout", str(FLIGHT_TIMEOUT_S), "podman", "wait", container(project, "recorder")], env=env,
                     check=False)
        flight_s = time.monotonic() - up_started
        if waited.returncode != 0:
            fail(f"the recorder did not end within {FLIGHT_TIMEOUT_S} s of up")
        recorder_exit = waited.stdout.strip()
        logs = {}
        for service in ("plant", "perception", "governor", "nmpc", "recorder", "mission"):
            out = run(["podman", "logs", container(project, service)], env=env, check=False)
            logs[service] = out.stdout + out.stderr
        restarts = run(["podman", "inspect", "-f", "{{.RestartCount}}", container(project, "nmpc")], env=env,
                       check=False).stdout.strip()
        nmpc_started = run(["podman", "inspect", "-f", "{{.State.StartedAt}}", container(project, "nmpc")], env=env,
                           check=False).stdout.strip()
    finally:
        down_started = time.monotonic()
        run(compose + ["down", "-v"], env=env, check=False, timeout=120)
        # podman-compose 1.0.3's down leaves the project's network; each run's would pile up and,
        # after some 250, leave netavark no subnet to give.
        run(["podman", "network", "rm", "-f", f"{project}_fgnet"], env=env, check=False, timeout=60)
        down_s = time.monotonic() - down_started
    if recorder_exit != "0":
        fail(f"the recorder exited {recorder_exit}; its log ends:\n{logs['recorder'][-2000:]}")
    first_step = first_step_after(logs["plant"], up_started_wall)
    first_step = "unknown" if first_step is None else f"{first_step:.1f} s"
    print(f"compose_flight_test: {case}: up {up_s:.1f} s, first step {first_step} after up began, up to the recorder's "
          f"end {flight_s:.1f} s, down {down_s:.1f} s", flush=True)

    record = os.path.join(record_dir, "record.fgrec")
    report_dir = os.path.join(work, "report")
    report = run([os.path.join(bin_dir, "fgctl"), "report", record, "--out", report_dir, "--no-figures", "--json",
                  "--quiet"], env=env, check=False)
    if report.returncode not in (0, 4):
        fail(f"fgctl report exited {report.returncode}: {report.stderr[-2000:]}")
    summary = json.loads(report.stdout)
    problems = []
    violations = int(summary["safety"]["violations"])
    if violations != 0:
        problems.append(f"{violations} constraint violations")
    steps = int(summary["steps"])
    expected_steps = 501
    if steps != expected_steps:
        problems.append(f"{steps} steps in the record, not the flight's {expected_steps}")
    tolerance = float(summary["reach_tolerance_m"])
    for target in summary["targets"]:
        if target.get("reached_at_s") is None or float(target["final_error_m"]) > tolerance:
            problems.append(f"target {target['r']} not reached (final error {target['final_error_m']} m)")
    with open(os.path.join(report_dir, "trajectory.csv")) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    source_column = header.index("source")
    sources = [row[source_column] for row in rows]
    without = sum(1 for s in sources if s not in ("nmpc", "fallback", "psc"))
    if without:
        problems.append(f"{without} steps without a governor command")
    counts = {s: sources.count(s) for s in sorted(set(sources))}
    print(f"compose_flight_test: {case}: {steps} steps, sources {counts}, violations {violations}, "
          f"targets {len(summary['targets'])}, fallback reasons {summary.get('fallback_reasons', {})}", flush=True)
    if case == "killed-nmpc":
        if not restarts.isdigit() or int(restarts) < 1:
            problems.append(f"the engine did not start the nmpc container again (RestartCount '{restarts}')")
        starts = logs["nmpc"].count("OCP for N = ")
        if starts < 2:
            problems.append(f"the nmpc log shows {starts} start(s), not 2")
        # The steps flown without the NMPC: its answer missing (fallback) or degraded mode (psc);
        # then the NMPC's answers again, from the container started again.
        reasons = summary.get("fallback_reasons", {})
        missing = sum(int(n) for reason, n in reasons.items() if "no NMPC solution" in reason)
        first_without = next((i for i, row in enumerate(rows) if row[source_column] == "psc"), None)
        if first_without is None and missing == 0:
            problems.append("no step was flown without the NMPC: the kill did not show in the record")
        last_nmpc = max((i for i, s in enumerate(sources) if s == "nmpc"), default=-1)
        last_without = max((i for i, s in enumerate(sources) if s == "psc"), default=-1)
        if last_nmpc < last_without:
            problems.append("the NMPC's answers did not come back after degraded mode")
        print(f"compose_flight_test: killed-nmpc: nmpc restarted {restarts} time(s), the last start "
              f"{seconds_after(nmpc_started, killed_wall)} after the kill, "
              f"{starts} starts in its log, {missing} steps without an NMPC answer in time, "
              f"{sources.count('psc')} in degraded mode", flush=True)
    if problems:
        for service in ("plant", "governor", "nmpc"):
            print(f"--- {service} log ends:\n{logs[service][-(4000 if service == 'nmpc' else 1500):]}", file=sys.stderr)
        fail(f"{case}: " + "; ".join(problems))
    shutil.rmtree(work, ignore_errors=True)
    print(f"compose_flight_test: {case}: passed")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["images", "fly"])
    parser.add_argument("source")
    parser.add_argument("bin_dir")
    parser.add_argument("case", nargs="?", choices=sorted(CASES))
    parser.add_argument("--seed", type=int, default=None)
    args = parser.parse_args()
    if args.what == "images":
        env = dict(os.environ, CONTAINERS_CONF=os.path.join(args.source, "deploy/podman/containers.conf"))
        for tool in ("podman", "debootstrap"):
            if shutil.which(tool) is None:
                print(f"compose_flight_test: skipped: {tool} is not installed (bash scripts/setup.sh installs it)")
                sys.exit(SKIP)
        if run(["podman", "info"], env=env, check=False).returncode != 0:
            print("compose_flight_test: skipped: podman cannot run here")
            sys.exit(SKIP)
        images(args.source, args.bin_dir)
        return
    if args.case is None:
        parser.error("fly needs a CASE")
    seed = args.seed if args.seed is not None else random.SystemRandom().randrange(1 << 31)
    fly(args.source, args.bin_dir, args.case, seed)


if __name__ == "__main__":
    main()
