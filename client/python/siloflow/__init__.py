"""siloflow from Python: submit discharge runs and sweeps to a siloflowd server, watch them, and
read the run store as rows that ``pandas.DataFrame`` takes directly.

    import pandas as pd
    import siloflow

    with siloflow.Client() as lab:            # $SILOFLOW_SERVER, $SILOFLOW_TOKEN, or the config file
        job = lab.submit(radius="1cm", beta=30, gap="1.10d", wall_friction=0.23, beads=8000)
        for event in lab.watch(job):
            if event["kind"] == "block":
                print(event["block"]["rate_beads_per_s"], "beads/s")
        runs = pd.DataFrame(lab.runs(beta=30, radius=("0.5cm", "2.5cm")))

Plain numbers are CGS (cm, s) and degrees; strings take the CLI's units ("10mm", "1.10d", "50ms").
"""

from .client import Client, SiloflowError
from .units import UnitError

__all__ = ["Client", "SiloflowError", "UnitError"]
