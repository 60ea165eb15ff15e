"""The paper's example from Python, step by step, with its figures.

Zhou & Tan (2015) detect actuator and sensor faults of a sandwich system with
backlash. This walk-through loads the example, looks at the residual of a
conventional observer, identifies the disturbance frequencies from its
spectrum, designs the dynamic observer, and compares the residuals and alarm
rates of the paper's gains, the conventional observer and the new design —
the equivalents of the paper's Fig. 4–6, saved as PNG.

    python examples/python/paper.py [OUTPUT_FOLDER]      (default sfd-out/python)
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt
import numpy as np

import sfd

here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else "sfd-out/python"
os.makedirs(out, exist_ok=True)

# 1. The example: a plant, two fault scenarios, the paper's gains and a conventional observer.
c = sfd.load_config(os.path.join(here, "..", "paper.json"))
print(f"plant: n = {c.plant.n} states, dt = {c.dt} s; scenarios {c.scenarios}; observers {c.observers}")

# 2. Identification: the conventional observer's residual without faults shows the
#    disturbances; its spectral peaks outside the fault band [0, 1] rad/s are the
#    frequencies that K1 will block.
with open(c.source) as f:
    description = json.load(f)
description["scenarios"].append({"name": "none", "threshold": 0.025, "faults": {}})
quiet = sfd.config_from_dict(description, c.source)
r0 = sfd.simulate(quiet, "none").observers["conventional"].r[0, c.transient:]
peaks = sfd.dominant_frequencies(r0, c.dt, 2, exclude=(0.0, 1.0))
frequencies = sorted(w for w, _ in peaks)
print("identified frequencies: " + ", ".join(f"{w:.4f}" for w in frequencies) + " rad/s")

# 3. The design: zeros at those frequencies, then the remaining gains for the least J.
d = sfd.design_observer(c.nominal_model(), c.dt, frequencies, fault_band=(0.0, 1.0))
print(f"design: {d.status}, J = {d.index.J:.6f}, J* = {d.limit.value:.6f}, J/J* = {d.ratio:.7f}, "
      f"rho = {d.spectral_radius:.6f}")
designed = c.with_observer("designed", d.gains)

# 4. Both fault scenarios with every observer, at the paper's thresholds. The design
#    minimises J, a ratio: it says nothing about the residual's scale against a fixed
#    threshold, so at the paper's r_t it alarms often (sfd-design --objective
#    detection designs for the alarm rates themselves).
runs = {s: sfd.simulate(designed, s) for s in c.scenarios}
for s, run in runs.items():
    for name, o in run.observers.items():
        a = o.evaluation.rates
        print(f"{s}: {name:>12}: missed {100 * a.missed_rate:6.2f} %, false {100 * a.false_rate:6.2f} %")

# Fig. 4 equivalent: the spectrum identification used.
spectrum = np.abs(np.fft.rfft(r0 * np.hanning(len(r0)))) * 2 / np.sum(np.hanning(len(r0)))
omega = 2 * np.pi * np.fft.rfftfreq(len(r0), c.dt)
fig, ax = plt.subplots(figsize=(7, 3.2))
ax.semilogy(omega, spectrum, lw=0.8)
for w in frequencies:
    ax.axvline(w, color="C3", ls="--", lw=0.8)
ax.set(xlabel="ω [rad/s]", ylabel="amplitude", title="Residual spectrum of the conventional observer, no fault",
       xlim=(0, 60))
fig.tight_layout()
fig.savefig(os.path.join(out, "fig4_spectrum.png"), dpi=120)

# Fig. 5 and 6 equivalents: the residual norms against the threshold, per scenario.
for number, s in ((5, "type1"), (6, "type2")):
    run = runs[s]
    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for ax, name in zip(axes, ("paper", "designed", "conventional")):
        o = run.observers[name]
        ax.plot(run.t, o.r_norm, lw=0.7, label=f"‖r‖, {name}")
        ax.axhline(o.threshold, color="k", lw=0.8, ls=":", label=f"r_t = {o.threshold}")
        ax.fill_between(run.t, 0, o.r_norm.max(), where=run.fault_active, color="C3", alpha=0.12, lw=0,
                        label="fault active")
        ax.set_ylabel("‖r(k)‖")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Residuals, fault scenario {s}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"fig{number}_{s}.png"), dpi=120)

print(f"figures: {out}/fig4_spectrum.png, {out}/fig5_type1.png, {out}/fig6_type2.png")
