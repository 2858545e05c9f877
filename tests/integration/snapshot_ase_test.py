"""Snapshots read by an independent reader: ASE's LAMMPS text-dump reader (Debian python3-ase)
opens a frame that `siloflow run --snapshot-every` wrote, with every bead where the file says.

Exit 77 (skipped) when ASE is not installed; deploy/install-deps.sh installs it."""

import glob
import os
import subprocess
import sys
import tempfile

try:
    import ase.io
except ImportError:
    print("python3-ase is not installed: skipped")
    sys.exit(77)

BEADS = 400

with tempfile.TemporaryDirectory() as folder:
    subprocess.run([os.environ["SILOFLOW_CLI"], "run", "--width", "3cm", "--radius", "0.4cm",
                    "--beads", str(BEADS), "--reinject", "--blocks", "1", "--settle-time", "0.05s",
                    "--snapshot-every", "0.02s", "--snapshot-dir", folder, "--no-store",
                    "--quiet", "--threads", "1"], check=True, stdout=subprocess.DEVNULL)
    frames = sorted(glob.glob(os.path.join(folder, "frame_*.dump")))
    assert frames, "no frame written"
    atoms = ase.io.read(frames[0], format="lammps-dump-text")
    with open(frames[0]) as f:
        lines = f.read().splitlines()
    header = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
    columns = lines[header - 1].split()[2:]
    rows = [dict(zip(columns, map(float, l.split()))) for l in lines[header:]]
    # At the opening every bead is in the silo (reinjection keeps the count).
    assert len(atoms) == BEADS == len(rows), (len(atoms), len(rows))
    # ASE orders the atoms by id, and keeps positions as written (it converts velocities only).
    rows.sort(key=lambda r: r["id"])
    for r, position in zip(rows, atoms.get_positions()):
        for got, want in zip(position, (r["x"], r["y"], r["z"])):
            assert abs(got - want) <= 1e-8 * max(1.0, abs(want)), (r["id"], got, want)
    assert set(atoms.get_atomic_numbers()) == {1}, "type 1 for every bead"
    print(f"ASE read {len(atoms)} beads from {os.path.basename(frames[0])} "
          f"({len(frames)} frames): 1 passed, 0 failed")
