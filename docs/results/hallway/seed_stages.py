"""Pre-seeds an experiment folder with the stages an earlier hallway plan's folder recorded on the same
seeds, config and reward recipe (demonstrations, DAgger's rounds, the reward, the forest, the
cross-validations and the baselines' evaluations), so that `twin experiment run PLAN --out NEW --resume`
trains and evaluates only the runs. Only for plans that differ from the earlier one in their runs alone.

    python docs/results/hallway/seed_stages.py PLAN OLD NEW
"""

import json
import shutil
import sys
from pathlib import Path

from policies.experiments import plan as plans

plan = plans.load(sys.argv[1])
old, new = Path(sys.argv[2]), Path(sys.argv[3])
if new.exists():
    sys.exit(f"{new} exists; give a new folder")
(new / "runs").mkdir(parents=True)
(new / "plan.toml").write_text(plan.source)
record = {"plan": plan.name, "fingerprint": plan.fingerprint(), "runs": {}}
(new / "experiment.json").write_text(json.dumps(record, indent=2) + "\n")
for stage in ("demonstrations", "dagger", "reward", "bc", "irl"):
    shutil.copytree(old / stage, new / stage)
(new / "evaluations").mkdir()
for f in (old / "evaluations").glob("*.json"):
    if not f.name.startswith("dqn-seed"):  # the runs' own evaluations are what NEW plays again
        shutil.copy(f, new / "evaluations" / f.name)
print("seeded", new, sorted(p.name for p in (new / "evaluations").iterdir()))
