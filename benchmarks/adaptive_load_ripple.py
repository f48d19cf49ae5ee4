"""The wheel loads' ripple within the sample intervals of a [VAMPIRE-Turnout] pass (1:9 R190
diverging, loaded container wagon, 481 table points): per region of the front position, the
rms over the samples of ``Q(instant) - Q(interval mean)`` [kN] for every wheel (the record's
wheel channels 1 and 4), an aliased trace of a vertical oscillation faster than the samples;
then the run's steps and headline metrics.

    nice -n 10 .venv/bin/python benchmarks/adaptive_load_ripple.py SPEED_KMH FROM TO \
        '{"step_control": "adaptive"}'

``FROM`` 0 / ``TO`` >= 119 take the whole route; the JSON is merged into ``numerics``.  Used
for benchmarks/README.md, "Adaptive step: where its steps go" (the regions are the approach,
the turnout, and two stretches of plain track after the crossing).  Tables are cached in
/tmp/adapt12c-tables.
"""
import copy
import json
import sys

import numpy as np

import simcore.analyses.turnout_pass as tp
from simcore.analyses.turnout_pass import EXAMPLE, TurnoutPassCase, simulate

keep = {}
orig = tp._integrate


def k(*a, **kw):
    keep["rec"] = orig(*a, **kw)
    return keep["rec"]


tp._integrate = k


def case(numerics, **ch):
    d = copy.deepcopy(EXAMPLE)
    d["output"] = {"figures": False}
    d["numerics"] = {"table_points": 481, **numerics}
    d.update({"turnout": {"catalogue": "vampire_1_9_r190", "route": "diverging"},
              "vehicle": {"catalogue": "container_wagon_92t", "load_state": "loaded"}})
    d.update(ch)
    return TurnoutPassCase.model_validate(d)


spd = float(sys.argv[1])
a = float(sys.argv[2])
b = float(sys.argv[3])
num = json.loads(sys.argv[4])
r = simulate(case(num, speed_kmh=spd, run_from=a if a > 0 else None,
                  run_to=b if b < 119 else None), cache_dir="/tmp/adapt12c-tables")
rec = keep["rec"]
s = rec.ws[:, 0, 5]
for lo, hi in ((a, 30), (30, 72), (72, 95), (95, b)):
    m = (s >= lo) & (s < hi)
    if m.sum() < 3:
        continue
    dQ = rec.wheel[m][..., 1] - rec.wheel[m][..., 4]
    print(f"{spd} {num} s {lo}-{hi}: rms of Q(instant) - Q(interval mean) per wheel [kN]",
          np.round(np.sqrt((dQ ** 2).mean(axis=0)).ravel() / 1e3, 2).tolist(), flush=True)
sc = r.summary["run"].get("step_control") or {}
print(spd, num, "steps", r.summary["run"]["steps"],
      {k: sc.get(k) for k in ("rejected_steps", "step_calls")}, "metrics",
      {k: r.metrics.get(k) for k in ("max_vertical_force", "max_lateral_force", "energy_J",
                                     "archard_wheel_volume_m3")}, flush=True)
