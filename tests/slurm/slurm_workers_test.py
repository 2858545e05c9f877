"""deploy/slurm/siloflow-workers.sbatch on a real single-node Slurm (Debian's slurm-wlm and munge,
started here): an array of two workers drains a small sweep from a siloflowd; one array task is
sent SIGTERM mid-job (`scancel --signal=TERM`), gives its job back with a last checkpoint, and the
other task resumes it from there, with bitwise the result an uninterrupted run gives.

Everything runs in a network namespace of its own (`unshare --net`) with only a loopback device:
slurmctld and slurmd listen on every address they have, and here those are loopback only. Slurm
resolves names with AI_ADDRCONFIG, which needs some address that is not 127.0.0.1, so the
namespace's loopback also gets 10.254.0.1/32 (reachable from nowhere else).

Skips (exit 77, with the reason) where it cannot run: not root, no unshare, or Slurm or munge
missing. Run by ctest with SILOFLOWD, SILOFLOW_WORKER, SILOFLOW_CLI and SILOFLOW_SBATCH set.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from waiting import wait_for  # noqa: E402  (tests/waiting.py)

# Tiny runs a worker measures for half a minute, so a checkpoint (every second) precedes the TERM.
JOB = ["--width", "3cm", "--beads", "500", "--reinject", "--blocks", "24", "--block-size", "20",
       "--settle-time", "0.05s", "--seed", "11"]
RADII = ["0.4cm", "0.45cm", "0.5cm"]


def skip(reason):
    print(f"slurm test skipped: {reason}")
    sys.exit(77)


def slurm_conf(d):
    return f"""ClusterName=siloflowtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={d}/munge.sock
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
"""


class Cluster:
    """munged, slurmctld, slurmd and siloflowd in the namespace; stopped in reverse order."""

    def __init__(self, d):
        self.d = d
        self.env = dict(os.environ, SLURM_CONF=f"{d}/slurm.conf")
        self.processes = []

    def run(self, *args, **kw):
        return subprocess.run(args, env=self.env, check=True, capture_output=True, text=True, **kw)

    def start(self):
        d = self.d
        subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
        subprocess.run(["ip", "addr", "add", "10.254.0.1/32", "dev", "lo"], check=True)
        for sub in ("state", "spool"):
            os.makedirs(f"{d}/{sub}")
        with open(f"{d}/slurm.conf", "w") as f:
            f.write(slurm_conf(d))
        self.run("mungekey", "-c", "-k", f"{d}/munge.key", "-f")
        self.run("munged", "-f", f"--key-file={d}/munge.key", f"--socket={d}/munge.sock",
                 f"--pid-file={d}/munged.pid", f"--log-file={d}/munged.log",
                 f"--seed-file={d}/munged.seed")
        self.run("slurmctld", "-i")
        self.run("slurmd", "-N", "localhost")
        wait_for(lambda: "idle" in self.run("sinfo", "-h", "-o", "%T").stdout, 30,
                 "the Slurm node to be idle")
        with open(f"{d}/tokens.txt", "w") as f:
            f.write("tok-ana ana user\ntok-w slurm-workers worker\n")
        os.chmod(f"{d}/tokens.txt", 0o600)
        with open(f"{d}/worker.token", "w") as f:
            f.write("tok-w\n")
        self.log = open(f"{d}/server.log", "w+")
        self.server = subprocess.Popen(
            [os.environ["SILOFLOWD"], "--listen", "127.0.0.1:0", "--db", f"{d}/runs.sqlite",
             "--tokens", f"{d}/tokens.txt"], stdout=self.log, stderr=subprocess.STDOUT)

        def address():
            m = re.search(r"listening on (127\.0\.0\.1:\d+)", self.server_log())
            return m and m.group(1)

        self.address = wait_for(address, 10, "siloflowd to listen")

    def server_log(self):
        self.log.seek(0)
        return self.log.read()

    def stop(self):
        subprocess.run(["scancel", "--full", "--user=root"], env=self.env, capture_output=True)
        if getattr(self, "server", None) is not None and self.server.poll() is None:
            self.server.send_signal(signal.SIGTERM)
            self.server.wait(timeout=15)
        for pid_file in ("slurmd.pid", "slurmctld.pid", "munged.pid"):
            try:
                with open(f"{self.d}/{pid_file}") as f:
                    os.kill(int(f.read().strip()), signal.SIGTERM)
            except (OSError, ValueError):
                pass

    def cli(self, *args):
        env = dict(os.environ, SILOFLOW_SERVER=self.address, SILOFLOW_TOKEN="tok-ana")
        out = subprocess.run([os.environ["SILOFLOW_CLI"], *args], env=env, capture_output=True,
                             text=True, timeout=120)
        if out.returncode != 0:
            raise AssertionError(f"siloflow {' '.join(args)}: {out.stderr}")
        return out.stdout

    def jobs(self):
        return {j["job_id"]: j for j in json.loads(self.cli("jobs", "--json"))}


def inside(d):
    c = Cluster(d)
    try:
        c.start()
        c.cli("sweep", *JOB, "--radius", ",".join(RADII))
        worker_dir = os.path.dirname(os.environ["SILOFLOW_WORKER"])
        env = dict(c.env, PATH=f"{worker_dir}:{os.environ['PATH']}", SILOFLOW_SERVER=c.address,
                   SILOFLOW_TOKEN_FILE=f"{d}/worker.token", SILOFLOW_CHECKPOINT_S="1")
        out = subprocess.run(["sbatch", "--parsable", "--array=0-1", "--cpus-per-task=1",
                              f"--output={d}/worker-%A_%a.log", os.environ["SILOFLOW_SBATCH"]],
                             env=env, check=True, capture_output=True, text=True, cwd=d)
        array = out.stdout.strip().split(";")[0]
        print(f"sbatch: array job {array}")

        # Both tasks run a job and have checkpointed it: stop task 0 as Slurm's time limit would.
        def both_checkpointed():
            running = [j for j in c.jobs().values() if j["state"] == "running"]
            return len(running) == 2 and all(j["checkpoint_sim_time_s"] > 0 for j in running)

        wait_for(both_checkpointed, 120, "two running jobs with checkpoints")
        # --full: the batch shell is the worker (the script execs it); there is no job step.
        subprocess.run(["scancel", "--signal=TERM", "--full", f"{array}_0"], env=c.env, check=True)
        given_back = wait_for(lambda: re.search(r"job (\d+) queued \(.*requeued",
                                                c.server_log()), 30, "the job given back")
        job = given_back.group(1)
        print(f"job {job} given back by the stopped task")
        resumed = wait_for(lambda: re.search(rf"job {job}: resumes on \S+ from its checkpoint at "
                                             r"step (\d+)", c.server_log()), 180,
                           "the other task to resume it")
        print(f"job {job} resumed from step {resumed.group(1)}")
        wait_for(lambda: all(j["state"] == "succeeded" for j in c.jobs().values()),
                 300, "the sweep to finish")
        jobs = c.jobs()
        assert len(jobs) == 3, jobs
        assert jobs[job]["attempts"] == 1, f"the given-back lease cost an attempt: {jobs[job]}"
        # The task told to stop said so in its log (this cluster keeps no accounting to ask).
        with open(f"{d}/worker-{array}_0.log") as f:
            log0 = f.read()
        assert "giving its lease back" in log0, log0[-2000:]

        # The resumed run against an uninterrupted twin, bitwise.
        run_id = jobs[job]["run_id"]
        resumed_run = json.loads(c.cli("show", str(run_id), "--json"))
        radius = resumed_run["summary"]["orifice_radius_cm"]
        twin = json.loads(subprocess.run(
            [os.environ["SILOFLOW_CLI"], "run", *JOB, "--radius", f"{radius}cm", "--threads", "1",
             "--no-store", "--json"], capture_output=True, text=True, check=True,
            timeout=600).stdout)
        mine = resumed_run["report"]["flow_rate"]
        theirs = twin["report"]["flow_rate"]
        assert mine["blocks"] == theirs["blocks"], "the resumed run's blocks differ from its twin's"
        assert mine["mean_beads_per_s"] == theirs["mean_beads_per_s"]
        print(f"resumed job {job}: Q = {mine['mean_beads_per_s']!r} beads/s, bitwise its twin's")
    finally:
        c.stop()


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "--inside":
        inside(sys.argv[2])
        return
    if os.geteuid() != 0:
        skip("slurmd must run as root, and this test is not root")
    for tool in ("unshare", "ip", "slurmctld", "slurmd", "sbatch", "scancel", "munged", "mungekey"):
        if shutil.which(tool) is None:
            skip(f"{tool} is not installed (Debian: slurm-wlm, munge, util-linux, iproute2)")
    probe = subprocess.run(["unshare", "--net", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        skip(f"cannot make a network namespace here: {probe.stderr.strip()}")
    d = tempfile.mkdtemp(prefix="siloflow_slurm_")
    try:
        r = subprocess.run(["unshare", "--net", sys.executable, os.path.abspath(__file__),
                            "--inside", d], timeout=900)
        if r.returncode != 0:
            for name in ("server.log", "slurmctld.log", "slurmd.log"):
                path = os.path.join(d, name)
                if os.path.exists(path):
                    with open(path) as f:
                        print(f"--- {name} (last lines)\n" + "".join(f.readlines()[-30:]))
        sys.exit(r.returncode)
    finally:
        if not os.environ.get("SILOFLOW_KEEP_TEST_DIRS"):
            shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    main()
