#!/usr/bin/env bash
# What DDS Security costs the running system (docs/benchmarks.md, "DDS Security"): the demo
# (sim, five synthetic captures at 15 Hz, physics modeller, the demo's own subscriber: separate
# processes on loopback DDS) without and with --secure, alternately, ROUNDS times:
#  1. a clean run of SECONDS: end-to-end Paper3D latency (the demo's own measurement), CPU per
#     service (the demo's summary) and of the whole system (the demo and everything it started,
#     getrusage of its reaped children), and the start-up: services' start to each camera's first
#     Paper2D and the first Paper3D at the demo;
#  2. a handshake run of 24 s: a papertrack-monitor started at 10 s (its process start to its
#     first Paper3D: a late joiner's discovery, authentication and key exchange), and the modeller
#     SIGKILLed at 14 s (the supervisor restarts it after 0.5 s): the new modeller's process
#     start (its incarnation's started_ns) to its first Paper3D at that monitor.
# Prints markdown tables.
#
#   bench/run_security_cost.sh [-B BUILD_DIR] [SECONDS] [ROUNDS] [PRELOAD]
#
# Defaults: 30 s, 2 rounds, PRELOAD 0 (the cameras render every frame; N: they replay their
# first N frames, --preload N, frames that cost this host nothing); DDS domain 149.
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$src/build"
if [[ "${1:-}" == "-B" ]]; then
  build="$2"
  shift 2
fi
seconds="${1:-30}"
rounds="${2:-2}"
preload="${3:-0}"
cmake --build "$build" -j2 --target papertrack papertrack-monitor >&2

python3 - "$build" "$src" "$seconds" "$rounds" "$preload" <<'PY'
import json, os, re, resource, signal, statistics, subprocess, sys, tempfile, threading, time

build, src, seconds, rounds = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
preload = sys.argv[5]
papertrack = f"{build}/services/papertrack/papertrack"
monitor = f"{build}/services/monitor/papertrack-monitor"
domain = "149"


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def demo(mode, duration, out, handshake=False):
    """Runs the demo; with handshake, also the late monitor and the modeller's kill."""
    args = [papertrack, "demo", "--duration", str(duration), "--domain", domain, "--out", out,
            "--quiet", "--preload", preload]
    if mode == "secure":
        args.append("--secure")
    cpu0 = children_cpu_s()
    wall0 = time.monotonic()
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    facts = {}
    if handshake:
        time.sleep(10)
        config = (f"{out}/security/monitor.xml" if mode == "secure"
                  else f"{src}/deploy/dds/loopback.xml")
        started_ns = time.time_ns()
        m = subprocess.Popen([monitor, "echo", "Paper3D", "--json", "--duration",
                              str(duration - 11), "--domain", domain, "--config", config],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        lines = []
        reader = threading.Thread(target=lambda: lines.extend(m.stdout))
        reader.start()
        time.sleep(4)
        modeller = None
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                stat = open(f"/proc/{pid}/stat").read()
                cmd = open(f"/proc/{pid}/cmdline").read()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid == p.pid and "papertrack-modeller" in cmd:
                modeller = int(pid)
        killed_ns = time.time_ns()
        if modeller:
            os.kill(modeller, signal.SIGKILL)
        m.wait()
        reader.join()
        samples = [json.loads(l) for l in lines if l.startswith("{")]
        if samples:
            facts["late_join_s"] = (samples[0]["arrival_ns"] - started_ns) * 1e-9
            first_id = samples[0]["data"]["incarnation"]["random_id"]
            new = [s for s in samples if s["data"]["incarnation"]["random_id"] != first_id]
            old = [s for s in samples if s["data"]["incarnation"]["random_id"] == first_id]
            if new:
                inc = new[0]["data"]["incarnation"]
                facts["restart_s"] = (new[0]["arrival_ns"] - inc["started_ns"]) * 1e-9
                facts["gap_s"] = (new[0]["arrival_ns"] - old[-1]["arrival_ns"]) * 1e-9
        facts["killed"] = modeller is not None
    text = p.communicate()[0]
    facts["wall_s"] = time.monotonic() - wall0
    facts["cpu_s"] = children_cpu_s() - cpu0
    facts["exit"] = p.returncode
    facts["text"] = text
    return facts


def parse(text):
    f = {}
    m = re.search(r"model: (\d+) updates, first after ([\d.]+) s; end-to-end latency capture -> "
                  r"Paper3D p50 ([\d.]+) ms, p90 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms",
                  text)
    if m:
        f.update(updates=int(m[1]), first_model_s=float(m[2]), p50=m[3], p90=m[4], p99=m[5],
                 max=m[6])
    legs = re.search(r"capture -> Paper2D \(detection, transport\) p50 ([\d.]+) ms, p99 ([\d.]+) "
                     r"ms; Paper2D -> Paper3D \(fusion, model, transport\) p50 ([\d.]+) ms, p99 "
                     r"([\d.]+) ms", text)
    if legs:
        f["legs"] = f"{legs[1]} / {legs[2]} | {legs[3]} / {legs[4]}"
    firsts = [float(x) for x in re.findall(r"from its first frame at ([\d.]+) s", text)]
    if firsts:
        f["first_frame"] = f"{min(firsts):.1f}-{max(firsts):.1f}"
    cpu = re.search(r"CPU per service \(% of one core\): (.*)", text)
    if cpu:
        parts = dict(re.findall(r"([\w-]+) (\d+) %", cpu[1]))
        f["cpu_modeller"] = parts.get("modeller", "?")
        f["cpu_captures"] = sum(int(v) for k, v in parts.items() if k.startswith("capture"))
        f["cpu_sim"] = parts.get("sim", "?")
    acc = re.search(r"last update\): surface ([\d.]+) mm RMS", text)
    f["surface_mm"] = acc[1] if acc else "?"
    return f


print(f"Clean runs, {seconds:g} s each, preload {preload} (load average at start "
      f"{os.getloadavg()[0]:.1f}):\n")
print("| run | mode | exit | updates | Paper3D latency p50 / p90 / p99 / max ms | capture -> "
      "Paper2D p50 / p99 | Paper2D -> Paper3D p50 / p99 | CPU modeller / 5 captures / sim "
      "(% of a core) | whole system CPU (% of a core) | first Paper2D per camera (s) | first "
      "Paper3D (s) | surface RMS (mm) |")
print("|---|---|---:|---:|---|---|---|---|---:|---|---:|---:|")
for r in range(rounds):
    for mode in ("plain", "secure"):
        with tempfile.TemporaryDirectory() as out:
            d = demo(mode, seconds, out)
        f = parse(d["text"])
        if "p50" not in f:
            print(f"| {r + 1} | {mode} | {d['exit']} | no model output |")
            sys.stderr.write(d["text"])
            continue
        print(f"| {r + 1} | {mode} | {d['exit']} | {f['updates']} | {f['p50']} / {f['p90']} / "
              f"{f['p99']} / {f['max']} | {f.get('legs', ' | ')} | {f['cpu_modeller']} / "
              f"{f['cpu_captures']} / {f['cpu_sim']} | {100 * d['cpu_s'] / d['wall_s']:.0f} | "
              f"{f.get('first_frame', '?')} | {f['first_model_s']} | {f['surface_mm']} |",
              flush=True)

print("\nHandshakes, 24 s runs (a monitor joins at 10 s; the modeller is killed at 14 s):\n")
print("| run | mode | late monitor: start to first Paper3D (s) | restarted modeller: start to "
      "first Paper3D at the monitor (s) | Paper3D silence at the monitor (s) |")
print("|---|---|---:|---:|---:|")
for r in range(rounds):
    for mode in ("plain", "secure"):
        with tempfile.TemporaryDirectory() as out:
            d = demo(mode, 24, out, handshake=True)
        fmt = lambda k: f"{d[k]:.2f}" if k in d else "none"
        print(f"| {r + 1} | {mode} | {fmt('late_join_s')} | {fmt('restart_s')} | "
              f"{fmt('gap_s')} |", flush=True)
PY
