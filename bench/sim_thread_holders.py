#!/usr/bin/env python3
"""What held the daemon's sim thread when it ran late: reads `perf script` text of a system-wide
`perf record -e sched:sched_switch,sched:sched_waking` (and, optionally, a second per-process
`perf record -e raw_syscalls:sys_enter,raw_syscalls:sys_exit,exceptions:page_fault_user -p PID`)
and, for every delay longer than --threshold-ms between the sim thread becoming runnable (a
wake-up, or being preempted while running) and it running again, names the tasks that ran on
that CPU meanwhile, and for the daemon's own threads whether they were inside a system call
(which one) when the sim thread became runnable. The kernel of the team machine runs with
`Dynamic Preempt: none`, so a thread inside a system call is switched out only when it returns
to user space or reaches a cond_resched(): its scheduling class (SCHED_IDLE) does not help there.

Usage: sim_thread_holders.py --sim-tid TID --sched SCHED.txt [--syscalls SYS.txt] [--json]
Prints causes per second (by holder and by syscall) over the recorded span.
"""
import argparse
import collections
import json
import re
import sys

SYSCALLS = {0: "read", 1: "write", 3: "close", 7: "poll", 9: "mmap", 10: "mprotect", 11: "munmap", 12: "brk",
            14: "rt_sigprocmask", 23: "select", 24: "sched_yield", 25: "mremap", 28: "madvise", 35: "nanosleep",
            44: "sendto", 45: "recvfrom", 46: "sendmsg", 47: "recvmsg", 202: "futex", 228: "clock_gettime",
            230: "clock_nanosleep", 232: "epoll_wait", 270: "pselect6", 271: "ppoll", 281: "epoll_pwait",
            299: "recvmmsg", 307: "sendmmsg", 334: "rseq", 435: "clone3", 56: "clone", 60: "exit", 231: "exit_group"}

LINE = re.compile(r"^\s*(?P<comm>.+?)\s+(?P<tid>-?\d+)\s+\[(?P<cpu>\d+)\]\s+(?P<t>\d+\.\d+):\s+(?P<ev>[\w:]+):\s*(?P<rest>.*)$")
SWITCH = re.compile(r"prev_comm=(?P<pc>.*?) prev_pid=(?P<pp>\d+) prev_prio=\d+ prev_state=(?P<ps>\S+) ==> "
                    r"next_comm=(?P<nc>.*?) next_pid=(?P<np>\d+)")
WAKING = re.compile(r"comm=(?P<c>.*?) pid=(?P<p>\d+) prio=\d+ target_cpu=(?P<tc>\d+)")
SYS_ENTER = re.compile(r"NR (?P<nr>-?\d+)")


def parse(path):
    with open(path, errors="replace") as f:
        for line in f:
            m = LINE.match(line)
            if m:
                yield m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim-tid", type=int, required=True)
    ap.add_argument("--sched", required=True)
    ap.add_argument("--syscalls")
    ap.add_argument("--threshold-ms", type=float, default=0.5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    thr = a.threshold_ms / 1e3

    # Per daemon thread: intervals inside a system call, and page faults.
    in_syscall = collections.defaultdict(list)  # tid -> [(start, end, name)]
    faults = collections.Counter()
    sys_time = collections.defaultdict(float)  # (tid, name) -> seconds
    names = {}
    if a.syscalls:
        open_sys = {}
        for m in parse(a.syscalls):
            tid, t, ev = int(m["tid"]), float(m["t"]), m["ev"]
            names[tid] = m["comm"]
            if ev.endswith("sys_enter"):
                s = SYS_ENTER.search(m["rest"])
                open_sys[tid] = (t, int(s["nr"]) if s else -1)
            elif ev.endswith("sys_exit") and tid in open_sys:
                t0, nr = open_sys.pop(tid)
                name = SYSCALLS.get(nr, f"nr{nr}")
                in_syscall[tid].append((t0, t, name))
                sys_time[(tid, name)] += t - t0
            elif ev.endswith("page_fault_user"):
                faults[tid] += 1
    for v in in_syscall.values():
        v.sort()

    def syscall_at(tid, t):
        v = in_syscall.get(tid)
        if not v:
            return None
        lo, hi = 0, len(v)
        while lo < hi:  # last interval starting at or before t
            mid = (lo + hi) // 2
            if v[mid][0] <= t:
                lo = mid + 1
            else:
                hi = mid
        if lo and v[lo - 1][1] >= t:
            return v[lo - 1][2]
        return None

    current = {}          # cpu -> (tid, comm, since)
    runnable_since = None  # time the sim thread became runnable
    runnable_cpu = None
    ran_on = collections.defaultdict(float)  # (cpu, tid, comm) -> seconds, during the current wait
    first_t = last_t = None
    delays = []
    by_holder = collections.Counter()
    by_syscall = collections.Counter()
    held_ms = collections.Counter()

    def account(cpu, t):
        if cpu in current:
            tid, comm, since = current[cpu]
            if runnable_since is not None:
                ran_on[(cpu, tid, comm)] += t - max(since, runnable_since)

    for m in parse(a.sched):
        t, cpu, ev = float(m["t"]), int(m["cpu"]), m["ev"]
        first_t = t if first_t is None else first_t
        last_t = t
        if ev == "sched:sched_waking":
            w = WAKING.search(m["rest"])
            if w and int(w["p"]) == a.sim_tid and runnable_since is None:
                runnable_since, runnable_cpu = t, int(w["tc"])
                ran_on.clear()
                # Who runs on the target CPU right now, and was it in a system call?
                holder = current.get(runnable_cpu)
                holder_at_wake = (holder[0], holder[1], syscall_at(holder[0], t)) if holder else None
                current_wake_holder[0] = holder_at_wake
            continue
        if ev != "sched:sched_switch":
            continue
        s = SWITCH.search(m["rest"])
        if not s:
            continue
        pp, np_ = int(s["pp"]), int(s["np"])
        account(cpu, t)
        if pp == a.sim_tid and s["ps"].startswith("R") and runnable_since is None:
            runnable_since, runnable_cpu = t, cpu  # preempted while running
            ran_on.clear()
            current_wake_holder[0] = (np_, s["nc"], syscall_at(np_, t))
        if np_ == a.sim_tid and runnable_since is not None:
            d = t - runnable_since
            if d > thr:
                others = sorted(((v, k) for k, v in ran_on.items() if k[1] != a.sim_tid and k[1] != 0), reverse=True)
                top = others[0][1] if others else (cpu, 0, "idle")
                h = current_wake_holder[0]
                holder = f"{h[1]}:{h[0]}" if h else "?"
                sc = h[2] if h and h[2] else ("user" if h and h[0] in in_syscall else "-")
                delays.append({"t": runnable_since, "delay_ms": d * 1e3, "cpu": cpu,
                               "holder_at_wake": holder, "holder_syscall": sc,
                               "ran_most": f"{top[2]}:{top[1]}",
                               "ran": [(k[2], k[1], round(v * 1e3, 3)) for v, k in others[:4]]})
                by_holder[re.sub(r"\d+$", "N", h[1]) if h else "?"] += 1
                by_syscall[sc] += 1
                held_ms[re.sub(r"\d+$", "N", top[2])] += d * 1e3
            runnable_since = None
            ran_on.clear()
        current[cpu] = (np_, s["nc"], t)

    span = (last_t - first_t) if first_t is not None and last_t > first_t else 1.0
    out = {"span_s": span, "delays_over_threshold": len(delays), "per_s": len(delays) / span,
           "by_holder_at_wake_per_s": {k: v / span for k, v in by_holder.most_common()},
           "by_holder_syscall_per_s": {k: v / span for k, v in by_syscall.most_common()},
           "delay_ms_by_task_that_ran_most_per_s": {k: v / span for k, v in held_ms.most_common()},
           "page_faults_per_s": {f"{names.get(k, '?')}:{k}": v / span for k, v in faults.most_common(8)},
           "syscall_ms_per_s": {f"{names.get(k[0], '?')}:{k[0]} {k[1]}": v * 1e3 / span
                                for k, v in sorted(sys_time.items(), key=lambda kv: -kv[1])[:12]},
           "worst": sorted(delays, key=lambda d: -d["delay_ms"])[:10]}
    if a.json:
        print(json.dumps(out, indent=2))
        return
    print(f"span {span:.1f} s: {len(delays)} delays > {a.threshold_ms} ms ({len(delays) / span:.1f}/s)")
    for key in ("by_holder_at_wake_per_s", "by_holder_syscall_per_s", "delay_ms_by_task_that_ran_most_per_s",
                "page_faults_per_s", "syscall_ms_per_s"):
        print(" ", key + ":", ", ".join(f"{k} {v:.2f}" for k, v in out[key].items()) or "none")
    for d in out["worst"]:
        print(f"  {d['delay_ms']:7.3f} ms cpu {d['cpu']} holder {d['holder_at_wake']} ({d['holder_syscall']}) ran {d['ran']}")


current_wake_holder = [None]

if __name__ == "__main__":
    sys.exit(main())
