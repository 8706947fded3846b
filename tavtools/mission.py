"""The default mission: an Earth boost that cuts off to a glide, run through TAV.fmu with fmpy."""
import csv
from pathlib import Path

import numpy as np

#: Earth, equilibrium flight with theta fed back (dynamics 2): boost at eta = 0.6 from
#: 2 km/s for 300 s, then an unpowered glide at L/D = 4 until the ground.
DEFAULT_MISSION = {
    "start_values": {"planet": 1, "dynamics": 2, "V_0": 2000.0, "ballistic_coefficient": 400.0,
                     "I_sp": 400.0},
    "Lambda": 4.0,
    "schedule": [(0.0, 0.6), (300.0, 0.0)],  # (t [s], eta) steps
    "stop_time": 4000.0,
    "output_interval": 1.0,
}


def input_signal(schedule, stop_time, Lambda):
    """fmpy input signal: piecewise-constant eta (a repeated time stamp is a step), Lambda."""
    rows = []
    for i, (t, eta) in enumerate(schedule):
        if i > 0:
            rows.append((t, schedule[i - 1][1], Lambda))
        rows.append((t, eta, Lambda))
    rows.append((stop_time, schedule[-1][1], Lambda))
    return np.array(rows, dtype=[("time", np.float64), ("eta", np.float64),
                                 ("Lambda", np.float64)])


def simulate(fmu, mission=DEFAULT_MISSION, logger=None):
    """Run a mission; returns fmpy's structured result array and the logged lines."""
    from fmpy import simulate_fmu

    lines = []

    def log(component, instance, status, category, message):
        lines.append(message.decode() if isinstance(message, bytes) else str(message))

    result = simulate_fmu(
        str(fmu), start_values=dict(mission["start_values"]),
        input=input_signal(mission["schedule"], mission["stop_time"], mission["Lambda"]),
        stop_time=mission["stop_time"], output_interval=mission["output_interval"],
        logger=logger or log, debug_logging=True)
    return result, lines


def write_csv(result, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(result.dtype.names)
        for row in result:
            w.writerow([repr(float(x)) for x in row])
    return path


def plot(result, path, title="TAV mission"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (name, label) in zip(axes.flat, [("V", "V [m/s]"), ("h", "h [km]"),
                                             ("theta", "theta [deg]"), ("mass_ratio", "m/m0")]):
        y = result[name]
        y = y / 1000.0 if name == "h" else np.degrees(y) if name == "theta" else y
        ax.plot(t, y)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return fig
